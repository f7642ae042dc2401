"""Derived gaits: ``scale * base(t - shift) + offset``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swimoc.gaits.base import Gait, finite_float

__all__ = ["Transformed"]


@dataclass(frozen=True)
class Transformed(Gait):
    """The gait ``scale * base(t - shift) + offset``.

    Produced by ``-g``, :meth:`Gait.scaled`, :meth:`Gait.shifted` and
    :meth:`Gait.plus`; chained transforms are folded into one.

    Parameters
    ----------
    base : Gait
        The underlying gait.
    scale, shift, offset : float
        Finite reals (defaults give the identity transform).
    """

    base: Gait
    scale: float = 1.0
    shift: float = 0.0
    offset: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.base, Gait):
            raise ValueError(f"Transformed: base must be a Gait, got {type(self.base).__name__}")
        for name in ("scale", "shift", "offset"):
            object.__setattr__(self, name, finite_float(name, getattr(self, name)))

    def _eval(self, t: np.ndarray, derivative: int) -> np.ndarray:
        out = self.scale * self.base(t - self.shift, derivative)
        if derivative == 0:
            out = out + self.offset
        return out

    def _critical_points(self) -> np.ndarray:
        pts = self.base._critical_points() + self.shift
        return pts - np.floor(pts)

    def mean(self) -> float:
        """Cycle mean ``scale * base.mean() + offset``."""
        return self.scale * self.base.mean() + self.offset

    # folding keeps chains flat: scale*(s*b(t-d)+o) = (scale*s)*b(t-d) + scale*o
    def scaled(self, c) -> Gait:
        """The gait ``c * f(t)`` (folded into this transform)."""
        c = finite_float("c", c)
        return Transformed(self.base, self.scale * c, self.shift, self.offset * c)

    def shifted(self, dt) -> Gait:
        """The gait ``f(t - dt)`` (folded into this transform)."""
        dt = finite_float("dt", dt)
        return Transformed(self.base, self.scale, self.shift + dt, self.offset)

    def plus(self, c) -> Gait:
        """The gait ``f(t) + c`` (folded into this transform)."""
        c = finite_float("c", c)
        return Transformed(self.base, self.scale, self.shift, self.offset + c)

    def to_dict(self) -> dict:
        """JSON-serialisable dict (kind ``"transform"``) holding the base gait's dict."""
        return {
            "kind": "transform",
            "base": self.base.to_dict(),
            "scale": self.scale,
            "shift": self.shift,
            "offset": self.offset,
        }

    def spec(self) -> str:
        """``transform:scale=S,shift=D,offset=O|<base spec>``."""
        return (
            f"transform:scale={self.scale!r},shift={self.shift!r},offset={self.offset!r}|"
            f"{self.base.spec()}"
        )
