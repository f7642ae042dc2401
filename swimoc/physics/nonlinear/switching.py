"""Periodic orbits of the nonlinear swimmers under a piecewise-constant torque (switch-aligned collocation).

The optimal torques of the phase transcription are bang-bang-like: constant
on pieces between switch times.  Collocating them on a uniform mesh smears
each jump over one interval and loses the scheme's order (the error then
falls like 1/K).  Here the mesh is built *on* the switches: every piece
``[e_k, e_{k+1}]`` is split into ``per_piece`` intervals that grow
geometrically from ``first`` (the tail relaxes quickly right after a
switch: the grading resolves that layer), and the torque is sampled inside
each interval (:func:`swimoc.physics.nonlinear.orbit.mapped_collocation_orbit`
with ``mesh``), so the scheme keeps its full order on every piece.

The error estimate is that of :func:`~swimoc.physics.nonlinear.orbit.nonlinear_orbit`:
the same orbit with two modes fewer on the mesh of every second edge (which
still holds every switch when ``per_piece`` is even).  The actuation work
``E = int tau~ * rate dt`` is the Radau quadrature of the stage power.

This is the independent re-simulation of the nonlinear OCP's optima
(:mod:`swimoc.ocp.search`): more modes, another mesh and no NLP.
"""

from __future__ import annotations

import numpy as np

from swimoc.gaits import PeriodicSpline, PiecewiseConstant
from swimoc.physics.nonlinear.orbit import nonlinear_orbit

__all__ = ["switched_mesh", "switch_times", "piecewise_torque_orbit", "FIRST_FRACTION", "DEFAULT_PER_PIECE"]

#: First interval after a switch, in periods, is ``FIRST_FRACTION / per_piece`` (1e-3 at 16 per piece).
FIRST_FRACTION = 0.016
#: Default intervals per piece (even: the coarse mesh of the error estimate keeps every switch).
DEFAULT_PER_PIECE = 16


def _graded(a: float, b: float, m: int, first: float) -> np.ndarray:
    """``m`` intervals on ``[a, b]`` growing geometrically from ``first`` (uniform if ``first`` is too long)."""
    length = b - a
    if m == 1 or first * m >= length:
        return np.linspace(a, b, m + 1)
    lo, hi = 1.0 + 1e-12, 16.0
    for _ in range(100):  # ratio r with first (r^m - 1) / (r - 1) = length
        r = 0.5 * (lo + hi)
        if first * (r**m - 1.0) / (r - 1.0) > length:
            hi = r
        else:
            lo = r
    h = first * r ** np.arange(m)
    h *= length / h.sum()
    out = a + np.concatenate([[0.0], np.cumsum(h)])
    out[-1] = b
    return out


def switch_times(gait, rtol: float = 1e-9) -> np.ndarray:
    """Where a gait is not smooth, as switch times ``0 = e_0 < ... < e_n = 1`` for :func:`switched_mesh`.

    A :class:`~swimoc.gaits.PiecewiseConstant` switches at its ``edges``; a piecewise-linear
    :class:`~swimoc.gaits.PeriodicSpline` (``degree=1``: the angle formulation's servo angle, or a
    piecewise-linear torque) has kinks at the knots where its slope changes (by more than ``rtol`` of the
    largest slope; the period's seam at t = 0 is always kept).

    Raises
    ------
    ValueError
        For any other gait (smooth gaits need no switch-aligned mesh).
    """
    if isinstance(gait, PiecewiseConstant):
        return np.asarray(gait.edges, dtype=float)
    if isinstance(gait, PeriodicSpline) and gait.degree == 1:
        t, v = np.asarray(gait.t, dtype=float), np.asarray(gait.values, dtype=float)
        if t[-1] < 1.0:  # the period closes the set
            t, v = np.append(t, 1.0), np.append(v, v[0])
        slope = np.diff(v) / np.diff(t)
        top = max(float(np.max(np.abs(slope))), 1e-300)
        kink = np.abs(np.diff(slope)) > rtol * top  # at the inner knots t[1:-1]
        return np.concatenate([[0.0], t[1:-1][kink], [1.0]])
    raise ValueError(f"gait: switch times are defined for PiecewiseConstant and degree-1 PeriodicSpline gaits, "
                     f"got {type(gait).__name__}")


def switched_mesh(edges, per_piece: int = DEFAULT_PER_PIECE, first: float | None = None) -> np.ndarray:
    """Interval edges on ``[0, 1]`` holding every switch, graded inside every piece (see module docs).

    Parameters
    ----------
    edges : array
        Switch times ``0 = e_0 < ... < e_n = 1`` (the pieces' ends).
    per_piece : int
        Intervals per piece (>= 1; even keeps the switches on the coarse mesh).
    first : float, optional
        First interval of every piece (default ``FIRST_FRACTION / per_piece``).
    """
    e = np.asarray(edges, dtype=float).ravel()
    if e.size < 2 or e[0] != 0.0 or e[-1] != 1.0 or np.any(np.diff(e) <= 0):
        raise ValueError("edges must be increasing switch times from 0 to 1")
    if isinstance(per_piece, bool) or int(per_piece) != per_piece or per_piece < 1:
        raise ValueError(f"per_piece must be a positive integer, got {per_piece!r}")
    m = int(per_piece)
    f = FIRST_FRACTION / m if first is None else float(first)
    if not f > 0:
        raise ValueError(f"first must be > 0, got {first!r}")
    parts = [_graded(a, b, m, f)[:-1] for a, b in zip(e[:-1], e[1:])]
    return np.concatenate(parts + [[1.0]])


def piecewise_torque_orbit(model, edges, values, per_piece: int = DEFAULT_PER_PIECE, *, phi_mean: float = 0.0,
                           phi_start: float = 0.0, guess=None, estimate_error: bool = True):
    """Periodic orbit of a torque-driven nonlinear swimmer under a piecewise-constant torque.

    Parameters
    ----------
    model : NonlinearExternalSwimmer or NonlinearInternalSwimmer
        With ``drive='torque'``.
    edges, values : arrays
        Switch times (``0 .. 1``) and the torque ``tau~`` on each piece.
    per_piece : int
        Graded collocation intervals per piece (:func:`switched_mesh`).
    phi_mean, phi_start : float
        Anchors as in :func:`swimoc.solvers.periodic_orbit`.
    guess : OrbitResult, optional
        Warm start (variables matched by name).
    estimate_error : bool
        Also solve the coarse companion (two modes fewer, every second edge).

    Returns
    -------
    OrbitResult
        ``convergence['error_estimate']`` (relative, of dQ and dphi),
        ``convergence['work']`` (actuation work per cycle), Floquet
        multipliers and ``stable``.

    Raises
    ------
    SolverError
        If Newton fails even with continuation in the torque amplitude.
    """
    if getattr(model, "drive", None) != "torque":
        raise ValueError("model: piecewise_torque_orbit needs a torque-driven model (drive='torque')")
    e = np.asarray(edges, dtype=float)
    v = np.asarray(values, dtype=float)
    if v.size != e.size - 1:
        raise ValueError(f"values must have one torque per piece ({e.size - 1}), got {v.size}")
    mesh = switched_mesh(e, per_piece)
    return nonlinear_orbit(model, PiecewiseConstant(e, v), mesh=mesh, phi_mean=phi_mean, phi_start=phi_start,
                           guess=guess, estimate_error=estimate_error, floquet=True)
