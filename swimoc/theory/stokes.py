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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from swimoc.theory.curves import (_CHUNK, _check_interpolation, _check_n, _closed_curve, _eval_field,
                                  _polygon_chord, _SplineCurve)

__all__ = [
    "winding_number",
    "signed_area",
    "signed_chord",
    "area_integral",
    "area_integral_grid",
]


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
