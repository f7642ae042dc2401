"""Stokes-theorem area integrals over the domains bounded by gait curves.

The motility maps of the paper (eqs. ``stokes``, ``Dq``, ``Dphi1``, ``Dq1alpha``)
turn the displacement over one period, a line integral along the closed curve
``t -> (psi(t), y(t))``, ``t in [0, 1]``,

    int_{dOmega} A(y) psi dy + B(y) dpsi ,

into the area integral ``int_Omega (A - dB/dy) dpsi dy``.  Here ``psi`` (the
actuation *velocity*, ``phidot`` or ``alphadot``) is the horizontal coordinate
and ``y`` (the actuation angle ``phi`` or ``alpha``) the vertical one.  For a
curve that is not a simple loop, ``Omega`` is weighted by the winding number
of the curve, counter-clockwise positive in the ``(psi, y)`` plane; with this
convention Green's theorem reads

    oint P dpsi + Q dy = int int (dQ/dpsi - dP/dy) * wind(psi, y) dpsi dy ,

and the signed area ``oint psi dy = int_0^1 phidot^2 dt`` (eq. ``pos``) is
positive: gait curves ``(phidot, phi)`` always run counter-clockwise.

Curves are given as samples of one period (``curve_x[i], curve_y[i]``, the
endpoint *not* repeated; a repeated endpoint is dropped).  Everything here uses
the samples only, never the time parametrisation or derivatives, so the area
integrals are an independent check of the time line integrals.

Functions
---------
winding_number
    Winding number of the closed polygon around grid points.
signed_area
    Signed (counter-clockwise positive) area enclosed by the curve.
signed_chord
    ``L(y) = int wind(psi, y) dpsi``, the signed chord length at height ``y``.
area_integral
    Accurate ``int F(y) wind dpsi dy`` for fields depending on ``y`` only.
area_integral_grid
    Pixel quadrature ``sum F(psi, y) wind dA`` for general fields (plots).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "winding_number",
    "signed_area",
    "signed_chord",
    "area_integral",
    "area_integral_grid",
]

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
def winding_number(curve_x: ArrayLike, curve_y: ArrayLike, X: ArrayLike, Y: ArrayLike) -> NDArray[np.int64]:
    """Winding number of a closed polygon around points.

    Parameters
    ----------
    curve_x, curve_y : array_like, shape (N,)
        Vertices of one period of the closed curve (horizontal ``psi`` and
        vertical ``y`` coordinates); the endpoint is not repeated, the polygon
        closes from the last vertex back to the first.
    X, Y : array_like
        Coordinates of the query points (broadcast against each other), e.g. the
        output of ``numpy.meshgrid``.

    Returns
    -------
    ndarray of int, shape ``broadcast(X, Y).shape``
        Number of counter-clockwise turns of the curve around each point (a
        clockwise loop gives -1, a figure-eight +1 in one lobe and -1 in the
        other).  Points exactly on the curve get an arbitrary adjacent value.

    Notes
    -----
    Sunday's crossing rule: an edge crossing the horizontal ray to the right of
    the point upwards counts +1, downwards -1 (half-open in ``y``, so vertices
    are not counted twice).  For grid-like queries (few distinct heights) the
    crossings are computed once per height and sorted.  These are the weights of ``Omega`` in the paper's
    Stokes formula (eq. ``stokes``).
    """
    x, y = _closed_curve(curve_x, curve_y)
    Xb, Yb = np.broadcast_arrays(np.asarray(X, dtype=float), np.asarray(Y, dtype=float))
    px, py = Xb.ravel(), Yb.ravel()
    x0, y0 = x, y
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    w = np.zeros(px.size, dtype=np.int64)
    levels, inverse = np.unique(py, return_inverse=True)
    if levels.size * 8 <= px.size:
        # grid-like query (few distinct heights): crossings once per height,
        # then wind = sum of signs of the crossings right of the point
        order = np.argsort(inverse, kind="stable")
        bounds = np.searchsorted(inverse[order], np.arange(levels.size + 1))
        dy = np.where(y1 != y0, y1 - y0, 1.0)
        for k, level in enumerate(levels):
            upward = (y0 <= level) & (y1 > level)
            downward = (y1 <= level) & (y0 > level)
            hit = upward | downward
            idx = order[bounds[k] : bounds[k + 1]]
            if not np.any(hit):
                continue
            xc = (x0 + (level - y0) * (x1 - x0) / dy)[hit]
            sgn = np.where(upward[hit], 1, -1)
            srt = np.argsort(xc, kind="stable")
            xc, sgn = xc[srt], sgn[srt]
            suffix = np.concatenate([np.cumsum(sgn[::-1])[::-1], [0]])
            w[idx] = suffix[np.searchsorted(xc, px[idx], side="right")]
        return w.reshape(Xb.shape)
    step = max(1, _CHUNK // x.size)
    for start in range(0, px.size, step):
        PX = px[start : start + step, None]
        PY = py[start : start + step, None]
        is_left = (x1 - x0) * (PY - y0) - (PX - x0) * (y1 - y0)
        up = (y0 <= PY) & (y1 > PY) & (is_left > 0)
        down = (y0 > PY) & (y1 <= PY) & (is_left < 0)
        w[start : start + step] = up.sum(axis=1) - down.sum(axis=1)
    return w.reshape(Xb.shape)


def signed_area(curve_x: ArrayLike, curve_y: ArrayLike, *, interpolation: str = "spline") -> float:
    """Signed area ``int wind(psi, y) dpsi dy = oint psi dy`` enclosed by a closed curve.

    Parameters
    ----------
    curve_x, curve_y : array_like, shape (N,)
        One period of samples of the curve (endpoint not repeated).
    interpolation : {'spline', 'linear'}
        ``'spline'`` (default): exact area of the periodic cubic spline through
        the samples (error O(h^4) for smooth curves).  ``'linear'``: the
        shoelace formula, exact for the polygon.

    Returns
    -------
    float
        Positive for counter-clockwise curves.  For a gait curve
        ``(phidot, phi)`` it equals ``int_0^1 phidot^2 dt > 0`` (eq. ``pos``).
    """
    _check_interpolation(interpolation)
    x, y = _closed_curve(curve_x, curve_y)
    if interpolation == "linear":
        return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    n = x.size
    s = np.arange(n + 1, dtype=float)
    from scipy.interpolate import CubicSpline  # on use

    sx = CubicSpline(s, np.append(x, x[0]), bc_type="periodic")
    sy = CubicSpline(s, np.append(y, y[0]), bc_type="periodic")
    # x(s) y'(s) is a quintic on each knot interval: 3-point Gauss-Legendre is exact.
    g, wg = np.polynomial.legendre.leggauss(3)
    nodes = (np.arange(n)[:, None] + 0.5 * (g[None, :] + 1.0)).ravel()
    return float(0.5 * np.sum(np.tile(wg, n) * sx(nodes) * sy(nodes, 1)))


def signed_chord(
    curve_x: ArrayLike, curve_y: ArrayLike, y: ArrayLike, *, interpolation: str = "spline"
) -> NDArray[np.float64]:
    """Signed chord length ``L(y) = int wind(psi, y) dpsi`` of a closed curve at heights ``y``.

    Parameters
    ----------
    curve_x, curve_y : array_like, shape (N,)
        One period of samples of the curve (endpoint not repeated).
    y : array_like
        Heights of the horizontal lines.
    interpolation : {'spline', 'linear'}
        Curve through the samples: periodic cubic spline in the sample index
        (default) or the polygon.

    Returns
    -------
    ndarray, shape ``np.shape(y)``
        ``L(y) = sum_c s_c psi_c(y)`` over the crossings ``psi_c`` of the curve
        with the line, ``s_c = +1`` where the curve goes up, ``-1`` where it goes
        down (see :func:`area_integral` for the proof).  For a
        counter-clockwise circle of radius 1, ``L(y) = 2 sqrt(1 - y^2)``.
    """
    _check_interpolation(interpolation)
    x, yc = _closed_curve(curve_x, curve_y)
    yq = np.asarray(y, dtype=float)
    flat = yq.ravel()
    if interpolation == "linear":
        return _polygon_chord(x, yc, flat).reshape(yq.shape)
    return _SplineCurve.build(x, yc).chord(flat).reshape(yq.shape)


def area_integral(
    field: Callable[[NDArray[np.float64]], ArrayLike],
    curve_x: ArrayLike,
    curve_y: ArrayLike,
    *,
    n: int = 96,
    interpolation: str = "spline",
) -> NDArray[np.float64]:
    """Area integral ``int_R^2 F(y) wind(psi, y) dpsi dy`` for a field of the vertical coordinate only.

    This is the right-hand side of the paper's Stokes formulas (eqs. ``stokes``,
    ``Dq``, ``Dphi1``, ``Dq1alpha``) for ``V = C e_phi`` (externally actuated
    swimmer) and ``W(alpha), V(alpha)`` (internally actuated swimmer), which
    depend on the angle ``y`` only.

    Parameters
    ----------
    field : callable
        ``field(y)`` for a 1-D array ``y`` returns an array of shape ``y.shape``
        (scalar field) or ``(m,) + y.shape`` (vector field, e.g.
        ``lambda y: np.stack([np.cos(y), np.sin(y)])``).
    curve_x, curve_y : array_like, shape (N,)
        One period of samples of the boundary curve ``(psi(t), y(t))`` (endpoint
        not repeated), e.g. ``(phidot, phi)`` on a uniform time grid.  Only the
        geometry is used, not the time parametrisation.
    n : int, default 96
        Gauss-Legendre nodes per ``y``-interval between consecutive turning
        levels (``interpolation='spline'``) or per polygon edge (``'linear'``).
    interpolation : {'spline', 'linear'}
        ``'spline'`` (default): the curve is the periodic cubic spline through
        the samples (in the sample index), error O(h^4) for smooth curves
        (about 1e-10 relative for smooth gait curves with a few thousand
        samples).  ``'linear'``: the polygon through the samples, integrated
        exactly up to the quadrature of ``F`` along each edge (O(h^2) for smooth
        curves, but robust for curves with corners, e.g. bang-bang gaits).

    Returns
    -------
    ndarray
        Shape ``(m,)`` for a vector field, ``()`` for a scalar field.

    Notes
    -----
    **Exact reduction (spline).**  Fix a height ``y`` that is not the height of a
    turning point of the curve and let ``psi_c`` be its crossings with the line,
    ``s_c = +1`` (-1) if the curve crosses it upwards (downwards).  The winding
    number of a point ``(psi, y)`` counts the signed crossings of the horizontal
    ray to its right, ``wind(psi, y) = sum_{c: psi_c > psi} s_c`` (a
    counter-clockwise circle goes up on its right side).  A closed curve crosses
    the line upwards as often as downwards, ``sum_c s_c = 0``, so ``wind = 0``
    left of all crossings and, for ``R`` large,

        L(y) := int wind(psi, y) dpsi = sum_c s_c int_{-R}^{psi_c} dpsi
              = sum_c s_c psi_c + R sum_c s_c = sum_c s_c psi_c .

    Hence ``int int F(y) wind dpsi dy = int F(y) L(y) dy`` exactly.  Between two
    consecutive turning levels ``a < b`` the number of crossings is constant and
    each ``psi_c(y)`` is smooth; at a turning level two crossings merge like
    ``+-sqrt(|y - a|)``, so ``L`` has square-root end-point behaviour.  The
    substitution ``y = a + (b - a)(1 - cos theta)/2`` removes it (``sqrt(y - a)``
    becomes ``sqrt(b - a) sin(theta/2)``) and Gauss-Legendre in ``theta``
    converges spectrally.  The crossings are located on each ``y``-monotone
    branch of the spline by bisection.

    **Exact reduction (linear).**  Green's theorem with ``Q = psi F(y)``,
    ``P = 0`` gives ``int int F(y) wind dpsi dy = oint psi F(y) dy``; on the
    polygon this is a sum over edges, each integrated by Gauss-Legendre.

    Both differ from the paper's time line integral
    ``int_0^1 (A psi^2 + B psidot) dt``: they use positions only, no
    derivatives, no time and no integration by parts.
    """
    _check_interpolation(interpolation)
    n = _check_n(n)
    x, y = _closed_curve(curve_x, curve_y)
    y_probe = np.array([float(y[0])])
    probe = np.asarray(field(y_probe), dtype=float)
    scalar = probe.shape == y_probe.shape
    m = _eval_field(field, y_probe).shape[0]
    g, wg = np.polynomial.legendre.leggauss(n)
    if interpolation == "linear":
        x1, y1 = np.roll(x, -1), np.roll(y, -1)
        u = 0.5 * (g + 1.0)
        total = np.zeros(m)
        step = max(1, _CHUNK // (n * max(m, 1)))
        for start in range(0, x.size, step):
            sl = slice(start, start + step)
            xe = x[sl, None] + u[None, :] * (x1[sl] - x[sl])[:, None]
            ye = y[sl, None] + u[None, :] * (y1[sl] - y[sl])[:, None]
            vals = _eval_field(field, ye.ravel()).reshape(m, *ye.shape)
            total += np.einsum("mek,ek,k->m", vals, xe * (y1[sl] - y[sl])[:, None], 0.5 * wg)
        return np.asarray(total[0]) if scalar else total
    curve = _SplineCurve.build(x, y)
    levels = curve.turning_levels
    if levels.size < 2:
        return np.zeros(()) if scalar else np.zeros(m)
    span = levels[-1] - levels[0]
    if span <= 0.0:
        return np.zeros(()) if scalar else np.zeros(m)
    keep = np.ones(levels.size, dtype=bool)
    keep[1:] = np.diff(levels) > 1e-13 * span
    levels = levels[keep]
    a, b = levels[:-1], levels[1:]
    theta = 0.5 * np.pi * (g + 1.0)
    wt = 0.5 * np.pi * wg
    yq = a[:, None] + (b - a)[:, None] * 0.5 * (1.0 - np.cos(theta))[None, :]
    jac = (b - a)[:, None] * 0.5 * np.sin(theta)[None, :] * wt[None, :]
    L = curve.chord(yq.ravel())
    vals = _eval_field(field, yq.ravel())
    total = vals @ (L * jac.ravel())
    return np.asarray(total[0]) if scalar else total


def area_integral_grid(
    field2d: Callable[[NDArray[np.float64], NDArray[np.float64]], ArrayLike] | ArrayLike,
    curve_x: ArrayLike,
    curve_y: ArrayLike,
    X: ArrayLike,
    Y: ArrayLike,
) -> NDArray[np.float64]:
    """Pixel quadrature ``sum F(psi, y) wind(psi, y) dA`` on a uniform grid, for general fields.

    Parameters
    ----------
    field2d : callable or array_like
        ``field2d(X, Y)`` returning shape ``X.shape`` or ``(m,) + X.shape``, or
        those values directly.
    curve_x, curve_y : array_like, shape (N,)
        One period of samples of the closed curve (endpoint not repeated).
    X, Y : array_like, 2-D
        Uniform grid of cell centres (``numpy.meshgrid``, either indexing).

    Returns
    -------
    ndarray
        Shape ``()`` or ``(m,)``.  The error is dominated by the cells cut by the
        curve, O(cell size) in general; use :func:`area_integral` for accurate
        results when ``F`` depends on ``y`` only.  The grid must cover the curve.
    """
    Xa = np.asarray(X, dtype=float)
    Ya = np.asarray(Y, dtype=float)
    if Xa.ndim != 2 or Xa.shape != Ya.shape or min(Xa.shape) < 2:
        raise ValueError(f"X and Y must be 2-D grids of the same shape (at least 2x2), got {Xa.shape} and {Ya.shape}")
    e0 = np.array([Xa[1, 0] - Xa[0, 0], Ya[1, 0] - Ya[0, 0]])
    e1 = np.array([Xa[0, 1] - Xa[0, 0], Ya[0, 1] - Ya[0, 0]])
    d0x, d0y = np.diff(Xa, axis=0), np.diff(Ya, axis=0)
    d1x, d1y = np.diff(Xa, axis=1), np.diff(Ya, axis=1)
    scale = float(np.max(np.abs(np.concatenate([e0, e1]))))
    tol = 1e-9 * scale
    if not (
        np.allclose(d0x, e0[0], atol=tol, rtol=0)
        and np.allclose(d0y, e0[1], atol=tol, rtol=0)
        and np.allclose(d1x, e1[0], atol=tol, rtol=0)
        and np.allclose(d1y, e1[1], atol=tol, rtol=0)
    ):
        raise ValueError("X and Y must form a uniform grid (as from numpy.meshgrid of linspace vectors)")
    dA = abs(float(e0[0] * e1[1] - e0[1] * e1[0]))
    if dA == 0.0:
        raise ValueError("X and Y span a degenerate grid (zero cell area)")
    vals = np.asarray(field2d(Xa, Ya) if callable(field2d) else field2d, dtype=float)
    if vals.shape != Xa.shape and vals.shape[1:] != Xa.shape:
        raise ValueError(f"field2d values must have shape X.shape or (m,) + X.shape, got {vals.shape} for X of shape {Xa.shape}")
    w = winding_number(curve_x, curve_y, Xa, Ya)
    return np.asarray(np.sum(vals * w, axis=(-2, -1)) * dA)
