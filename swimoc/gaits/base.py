"""Abstract periodic gait (actuation signal) with exact derivatives.

A gait is a 1-periodic function ``f(t)`` (time in units of ``1/omega``): a
prescribed angle ``phi(t)`` / ``alpha(t)`` or a non-dimensional torque.
Concrete gaits implement :meth:`Gait._eval` on times already wrapped into
``[0, 1)``; everything else (wrapping, shape handling, argument checks,
derived gaits) lives here.
"""

from __future__ import annotations

import abc
import numbers
from dataclasses import dataclass

import numpy as np

from swimoc.params import finite_float

__all__ = ["Gait", "MAX_DERIVATIVE", "check_derivative", "finite_float", "readonly_array", "Transformed"]

#: Highest derivative order every gait provides exactly.
MAX_DERIVATIVE = 3

#: Number of uniform samples used by the default cycle-mean quadrature.
_MEAN_SAMPLES = 8192


def check_derivative(derivative: int) -> int:
    """Return ``derivative`` as an int if it is 0..3, else raise ``ValueError``."""
    if isinstance(derivative, bool) or not isinstance(derivative, numbers.Integral):
        raise ValueError(f"derivative must be an integer 0..{MAX_DERIVATIVE}, got {derivative!r}")
    k = int(derivative)
    if not 0 <= k <= MAX_DERIVATIVE:
        raise ValueError(f"derivative must be an integer 0..{MAX_DERIVATIVE}, got {derivative!r}")
    return k


def readonly_array(name: str, values) -> np.ndarray:
    """Return a read-only 1-D float64 copy of ``values``; reject NaN/inf naming the array."""
    try:
        arr = np.array(values, dtype=float, copy=True)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 1-D array of real numbers") from None
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    arr.setflags(write=False)
    return arr


def _positive_int(name: str, n) -> int:
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or int(n) < 1:
        raise ValueError(f"{name} must be a positive integer, got {n!r}")
    return int(n)


class Gait(abc.ABC):
    """A 1-periodic actuation ``f(t)`` with exact derivatives up to order 3.

    Subclasses implement ``_eval``, :meth:`to_dict` and :meth:`spec`.  Gaits
    are immutable; :meth:`scaled`, :meth:`shifted`, :meth:`plus` and unary
    minus return new (:class:`Transformed`) gaits.
    """

    period = 1.0

    # ------------------------------------------------------------------ core
    @abc.abstractmethod
    def _eval(self, t: np.ndarray, derivative: int) -> np.ndarray:
        """Evaluate ``d^k f / dt^k`` on a 1-D float array ``t`` in ``[0, 1]``."""

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """Return a JSON-serialisable dict that :func:`gait_from_dict` turns back into this gait."""

    @abc.abstractmethod
    def spec(self) -> str:
        """Return a CLI spec string that :func:`parse_gait_spec` turns back into an equal gait."""

    def _critical_points(self) -> np.ndarray:
        """Times in ``[0, 1)`` worth including when sampling extrema (e.g. spline knots)."""
        return np.empty(0)

    def __call__(self, t, derivative: int = 0) -> np.ndarray:
        """Evaluate the gait or its ``derivative``-th time derivative.

        Parameters
        ----------
        t : array_like
            Times (any shape); wrapped periodically into ``[0, 1)``.
        derivative : int
            Order ``k`` in 0..3 of ``d^k f / dt^k``.

        Returns
        -------
        numpy.ndarray
            Float array with the shape of ``t`` (0-d for a scalar ``t``).
        """
        k = check_derivative(derivative)
        tt = np.asarray(t, dtype=float)
        flat = tt.reshape(-1)
        wrapped = flat - np.floor(flat)
        out = np.asarray(self._eval(wrapped, k), dtype=float).reshape(tt.shape)
        return out

    # --------------------------------------------------------- cycle summaries
    def mean(self) -> float:
        """Cycle mean ``int_0^1 f dt``.

        The default is the periodic trapezoidal rule on 8192 points, which is
        spectrally accurate for smooth periodic gaits; subclasses override it
        with closed forms where available.
        """
        t = np.arange(_MEAN_SAMPLES) / _MEAN_SAMPLES
        return float(np.mean(self(t)))

    def max_abs(self, derivative: int = 0, n: int = 4096) -> float:
        """Max over one cycle of ``|f^(k)|`` from ``n`` uniform samples (plus any knots)."""
        k = check_derivative(derivative)
        n = _positive_int("n", n)
        t = np.concatenate([np.arange(n) / n, self._critical_points()])
        return float(np.max(np.abs(self(t, k))))

    def samples(self, n: int, derivative: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(t, f^(k)(t))`` on the uniform grid ``t_j = j / n``, ``j = 0..n-1``."""
        n = _positive_int("n", n)
        t = np.arange(n) / n
        return t, self(t, derivative)

    # ---------------------------------------------------------- derived gaits
    def __neg__(self) -> Gait:
        """The mirrored gait ``-f(t)``."""
        return self.scaled(-1.0)

    def scaled(self, c) -> Gait:
        """The gait ``c * f(t)``."""
        return Transformed(self, scale=finite_float("c", c))

    def shifted(self, dt) -> Gait:
        """The time-shifted gait ``f(t - dt)``."""
        return Transformed(self, shift=finite_float("dt", dt))

    def plus(self, c) -> Gait:
        """The offset gait ``f(t) + c``."""
        return Transformed(self, offset=finite_float("c", c))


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
