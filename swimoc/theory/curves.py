"""Closed sampled curves for the Stokes area integrals: closing, spline chords, polygon chords.

Private helpers of :mod:`swimoc.theory.stokes` (curves given as samples of one
period, endpoint not repeated).  ``_SplineCurve`` is the periodic cubic spline
through the samples, with its exact horizontal chords ``L(y)``;
``_polygon_chord`` the same for the polygon.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__: list[str] = []

_INTERPOLATIONS = ("spline", "linear")
# Work arrays of at most this many float64 entries in the vectorised loops.
_CHUNK = 2_000_000


# --------------------------------------------------------------------------- helpers
def _closed_curve(curve_x: ArrayLike, curve_y: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate one period of samples; drop a repeated endpoint."""
    x = np.asarray(curve_x, dtype=float)
    y = np.asarray(curve_y, dtype=float)
    if x.ndim != 1 or y.ndim != 1:
        raise ValueError(f"curve_x and curve_y must be 1-D arrays, got shapes {x.shape} and {y.shape}")
    if x.shape != y.shape:
        raise ValueError(f"curve_x and curve_y must have the same length, got {x.size} and {y.size}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("curve_x and curve_y must be finite")
    if x.size > 1 and x[-1] == x[0] and y[-1] == y[0]:
        x, y = x[:-1], y[:-1]
    if x.size < 3:
        raise ValueError(f"the curve needs at least 3 distinct samples of one period, got {x.size}")
    return x, y


def _check_interpolation(interpolation: str) -> None:
    if interpolation not in _INTERPOLATIONS:
        raise ValueError(f"interpolation must be one of {_INTERPOLATIONS}, got {interpolation!r}")


def _check_n(n: int) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise ValueError(f"n must be an integer >= 2, got {n!r}")
    return int(n)


def _eval_field(field: Callable[[NDArray[np.float64]], ArrayLike], y: NDArray[np.float64]) -> NDArray[np.float64]:
    """``field(y)`` for 1-D ``y`` as an array of shape ``(m, y.size)``; ``m = 0`` flags a scalar field."""
    vals = np.asarray(field(y), dtype=float)
    if vals.shape == y.shape:
        return vals[None, :]
    if vals.ndim == 2 and vals.shape[1:] == y.shape:
        return vals
    raise ValueError(f"field(y) must return an array of shape y.shape or (m,) + y.shape; got {vals.shape} for y of shape {y.shape}")


@dataclass(frozen=True)
class _SplineCurve:
    """Periodic cubic-spline interpolant of a sampled closed curve, split into y-monotone branches.

    The spline is parametrised by the sample index ``s in [0, N)``.  ``s_lo, s_hi``
    bound each branch (``s_hi`` may exceed ``N``: the spline is periodic),
    ``up`` is +1 where ``y`` increases along the branch and -1 where it decreases,
    ``y_lo, y_hi`` the branch's range.  Branch ends are the turning points of
    ``y(s)`` (sign changes of ``dy/ds``).
    """

    sx: "CubicSpline"  # noqa: F821 (scipy.interpolate imported on use)
    sy: "CubicSpline"  # noqa: F821
    n: int
    s_lo: NDArray[np.float64]
    s_hi: NDArray[np.float64]
    up: NDArray[np.float64]
    y_lo: NDArray[np.float64]
    y_hi: NDArray[np.float64]

    @classmethod
    def build(cls, x: NDArray[np.float64], y: NDArray[np.float64]) -> "_SplineCurve":
        n = x.size
        s = np.arange(n + 1, dtype=float)
        from scipy.interpolate import CubicSpline  # on use: keeps the CLI's start-up light

        sx = CubicSpline(s, np.append(x, x[0]), bc_type="periodic")
        sy = CubicSpline(s, np.append(y, y[0]), bc_type="periodic")
        dy = sy.derivative()
        roots = np.asarray(dy.roots(discontinuity=False, extrapolate=False), dtype=float)
        roots = np.sort(np.mod(roots[np.isfinite(roots)], n))
        if roots.size:
            keep = np.ones(roots.size, dtype=bool)
            keep[1:] = np.diff(roots) > 1e-9
            roots = roots[keep]
            if roots.size > 1 and roots[-1] - roots[0] > n - 1e-9:
                roots = roots[:-1]
        empty = np.empty(0)
        if roots.size < 2:
            return cls(sx, sy, n, empty, empty, empty, empty, empty)
        # sign of dy/ds on each arc between consecutive roots (circularly)
        nxt = np.append(roots[1:], roots[0] + n)
        sign = np.sign(dy(np.mod(0.5 * (roots + nxt), n)))
        # arcs where dy/ds vanishes identically inherit the previous sign
        if np.all(sign == 0):
            return cls(sx, sy, n, empty, empty, empty, empty, empty)
        first = int(np.flatnonzero(sign)[0])
        sign = np.roll(sign, -first)
        roots = np.roll(roots, -first)
        for i in range(1, sign.size):
            if sign[i] == 0:
                sign[i] = sign[i - 1]
        turning = sign != np.roll(sign, 1)
        t = roots[turning]
        if t.size < 2:
            return cls(sx, sy, n, empty, empty, empty, empty, empty)
        t = np.sort(np.mod(t, n))
        s_lo = t
        s_hi = np.append(t[1:], t[0] + n)
        ya = sy(s_lo)
        yb = sy(np.mod(s_hi, n))
        up = np.where(yb > ya, 1.0, -1.0)
        return cls(sx, sy, n, s_lo, s_hi, up, np.minimum(ya, yb), np.maximum(ya, yb))

    @property
    def turning_levels(self) -> NDArray[np.float64]:
        """Heights of all turning points (sorted, with duplicates)."""
        return np.sort(np.concatenate([self.y_lo, self.y_hi]))

    def chord(self, yq: NDArray[np.float64]) -> NDArray[np.float64]:
        """``L(yq) = sum over crossings of up * x_crossing`` on the spline curve."""
        out = np.zeros(yq.size)
        if self.s_lo.size == 0 or yq.size == 0:
            return out
        nb = self.s_lo.size
        step = max(1, _CHUNK // max(nb, 1))
        for start in range(0, yq.size, step):
            yc = yq[start : start + step]
            inside = (yc[:, None] > self.y_lo[None, :]) & (yc[:, None] < self.y_hi[None, :])
            iq, ib = np.nonzero(inside)
            if iq.size == 0:
                continue
            target = yc[iq]
            lo = self.s_lo[ib].copy()
            hi = self.s_hi[ib].copy()
            up = self.up[ib]
            # bisection on the monotone branch: up * (y(s) - target) < 0 at lo, > 0 at hi
            for _ in range(64):
                mid = 0.5 * (lo + hi)
                below = up * (self.sy(np.mod(mid, self.n)) - target) < 0.0
                lo = np.where(below, mid, lo)
                hi = np.where(below, hi, mid)
            xc = self.sx(np.mod(0.5 * (lo + hi), self.n))
            out[start : start + step] = np.bincount(iq, weights=up * xc, minlength=yc.size)
        return out


def _polygon_chord(x: NDArray[np.float64], y: NDArray[np.float64], yq: NDArray[np.float64]) -> NDArray[np.float64]:
    """Signed chord of the polygon: sum over edge crossings of (+1 up / -1 down) * x_crossing."""
    x0, y0 = x, y
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    out = np.zeros(yq.size)
    step = max(1, _CHUNK // x.size)
    for start in range(0, yq.size, step):
        Y = yq[start : start + step, None]
        upward = (y0 <= Y) & (y1 > Y)
        downward = (y1 <= Y) & (y0 > Y)
        dy = np.where(y1 != y0, y1 - y0, 1.0)
        xc = x0 + (Y - y0) * (x1 - x0) / dy
        out[start : start + step] = np.sum(np.where(upward, xc, 0.0) - np.where(downward, xc, 0.0), axis=1)
    return out


# --------------------------------------------------------------------------- public API
