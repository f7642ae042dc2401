"""Piecewise-constant periodic signals (bang-bang torques of the optimal gaits)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swimoc.gaits.base import Gait, readonly_array

__all__ = ["PiecewiseConstant"]


@dataclass(frozen=True, eq=False)
class PiecewiseConstant(Gait):
    """``f(t) = values[i]`` for ``edges[i] <= t < edges[i+1]`` on one period.

    Parameters
    ----------
    edges : array_like
        ``0 = e_0 < e_1 < ... < e_n = 1`` (n >= 1 pieces).
    values : array_like
        The n piece values.

    Derivatives of order >= 1 are 0 (almost everywhere); the jumps are not
    differentiable, so use this gait as a torque input (``drive='torque'``),
    not as an angle.  :meth:`mean` is exact.
    """

    edges: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        e = readonly_array("edges", self.edges)
        v = readonly_array("values", self.values)
        if e.size < 2 or v.size != e.size - 1:
            raise ValueError(f"PiecewiseConstant: need n+1 edges for n values, got {e.size} and {v.size}")
        if e[0] != 0.0 or e[-1] != 1.0 or np.any(np.diff(e) <= 0.0):
            raise ValueError("PiecewiseConstant: edges must increase strictly from 0 to 1")
        object.__setattr__(self, "edges", e)
        object.__setattr__(self, "values", v)

    def _eval(self, t: np.ndarray, derivative: int) -> np.ndarray:
        if derivative:
            return np.zeros_like(t)
        i = np.clip(np.searchsorted(self.edges, t, side="right") - 1, 0, self.values.size - 1)
        return self.values[i]

    def _critical_points(self) -> np.ndarray:
        return self.edges[:-1].copy()

    def mean(self) -> float:
        """Exact cycle mean."""
        return float(np.dot(np.diff(self.edges), self.values))

    def to_dict(self) -> dict:
        """JSON-serialisable dict (kind ``"steps"``)."""
        return {"kind": "steps", "edges": self.edges.tolist(), "values": self.values.tolist()}

    def spec(self) -> str:
        """``steps:edges=..;..,values=..;..``."""
        e = ";".join(repr(float(x)) for x in self.edges)
        v = ";".join(repr(float(x)) for x in self.values)
        return f"steps:edges={e},values={v}"
