"""Gait libraries: a few periodic gaits at the torque bound and their per-cycle rigid motion.

A feedback law on the cycle map (:mod:`swimoc.planning.feedback`) chooses,
every few cycles, one gait of a small library instead of re-solving the
planning NLP.  Each entry carries its periodic-orbit rigid motion per cycle
(``dQ`` in the body frame of the cycle start, ``dphi``) and its peak joint
torque; entries are scaled onto the torque bound (the angle-driven linear
model's torque is linear in the gait's amplitude, used as the secant step and
re-checked by the orbit).

Every gait of a library starts its cycle at ``alpha(0) = 0`` (the planning
family's convention), so switching gaits at a cycle boundary keeps the joint
angle continuous.  A gait whose ``alpha(0)`` differs from the previous one's
would need a jump of the joint angle, i.e. an impulsive torque: the time
stepper started from the old tail state does not see it and credits the
swimmer with a turn it cannot make (measured in ``problems/plan_closed_loop.py``:
a jump to ``0.4 + 0.7 sin 2 pi t`` changes the direction of travel by ~16 deg,
the same offset reached by a smooth one-period ramp by ~3 deg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swimoc.params import Params

__all__ = ["GaitLibrary", "library_from_gaits", "sine_library", "ocp_library", "zero_start_gait", "REST_SPEC"]

#: The actuation switched off (joint angle held at 0): the swimmer only diffuses.
REST_SPEC = "fourier:a0=0.0"


@dataclass(frozen=True)
class GaitLibrary:
    """Gaits a feedback law chooses from, with their periodic rigid motion per cycle.

    Attributes
    ----------
    swimmer : str
    names, specs : tuple of str
        Entry names and gait SPEC strings.
    dQ : (m, 2) array
        Body-frame displacement per cycle (frame of the heading at the cycle start).
    dphi, torque : (m,) arrays
        Rotation per cycle and peak |tau~| of each entry's periodic orbit.
    cruise : int
        Index of the entry used to finish the approach (the fastest straight gait).
    torque_max : float
        The bound every entry satisfies.
    """

    swimmer: str
    names: tuple
    specs: tuple
    dQ: np.ndarray
    dphi: np.ndarray
    torque: np.ndarray
    cruise: int
    torque_max: float

    def __len__(self) -> int:
        return len(self.specs)

    @property
    def speed(self) -> np.ndarray:
        """``|dQ|`` per cycle of each entry."""
        return np.hypot(self.dQ[:, 0], self.dQ[:, 1])

    @property
    def turn_rate(self) -> float:
        """Largest ``|dphi|`` per cycle over the entries."""
        return float(np.max(np.abs(self.dphi)))

    @property
    def cone(self) -> float:
        """Half-width [rad] of the body-frame directions of travel of the entries (about their mean)."""
        ang = np.arctan2(-self.dQ[:, 1], -self.dQ[:, 0])
        return float(0.5 * (np.max(ang) - np.min(ang)))

    def to_dict(self) -> dict:
        """JSON-ready description (one dict per entry)."""
        return {"swimmer": self.swimmer, "cruise": self.names[self.cruise], "torque_max": self.torque_max,
                "turn_rate": self.turn_rate, "cone": self.cone,
                "entries": [{"name": n, "gait": s, "dQ": q.tolist(), "dphi": float(d), "torque": float(t)}
                            for n, s, q, d, t in zip(self.names, self.specs, self.dQ, self.dphi, self.torque)]}


def _orbit(model, gait, rtol=None):
    from swimoc.solvers import periodic_orbit

    orb = periodic_orbit(model, gait, **({} if rtol is None else {"rtol": rtol}))
    if not getattr(orb, "success", True):
        raise RuntimeError(f"periodic orbit failed for {gait.spec()}: {orb.message}")
    return orb


def library_from_gaits(swimmer: str, params: Params, gaits: dict, cruise: str, torque_max: float | None = None,
                       scale: bool = True, rtol: float | None = None) -> GaitLibrary:
    """A :class:`GaitLibrary` of ``gaits`` (name -> Gait), each scaled onto ``torque_max``.

    Parameters
    ----------
    swimmer : str
        'internal' (angle drive).
    params : Params
    gaits : dict
        Name -> :class:`~swimoc.gaits.Gait` with ``alpha(0) = 0``.
    cruise : str
        Name of the entry that finishes approaches.
    torque_max : float, optional
        Joint-torque bound (default :func:`swimoc.planning.plan.default_torque_bound`).
    scale : bool
        Scale every gait so that its peak torque lies in ``[(1 - 1e-4) torque_max, torque_max]``
        (secant iteration on the scale factor, each step an orbit solve); otherwise only check.
    rtol : float, optional
        Relative tolerance of the periodic orbits' error estimate (default the
        solver's 1e-6; gaits with kinks, e.g. bang-bang torque optima, need ~1e-4).
    """
    from swimoc.planning.cyclemap import make_model
    from swimoc.planning.plan import default_torque_bound

    if cruise not in gaits:
        raise ValueError(f"cruise entry {cruise!r} is not one of the library's gaits {tuple(gaits)}")
    tb = default_torque_bound(swimmer, params) if torque_max is None else float(torque_max)
    if not (tb > 0 and math.isfinite(tb)):
        raise ValueError(f"torque_max must be a positive number, got {torque_max!r}")
    model = make_model(swimmer, params)
    names, specs, dQ, dphi, torque = [], [], [], [], []
    for name, g in gaits.items():
        if abs(float(g(0.0))) > 1e-9:
            raise ValueError(f"gait {name!r} must start its cycle at alpha(0) = 0, got {float(g(0.0)):.3g}")
        orb = _orbit(model, g, rtol)
        if scale:  # secant iteration on the scale factor (torque ~ linear in it, not exactly)
            g0, pts = g, [(1.0, orb.torque_max)]
            sc = tb / orb.torque_max * (1 - 5e-5)
            for _ in range(8):
                g = g0.scaled(sc)
                orb = _orbit(model, g, rtol)
                pts.append((sc, orb.torque_max))
                if tb * (1 - 1e-4) <= orb.torque_max <= tb:
                    break
                (s1, t1), (s2, t2) = pts[-2], pts[-1]
                sc = s2 + (tb * (1 - 5e-5) - t2) * (s2 - s1) / (t2 - t1)
            else:
                raise RuntimeError(f"gait {name!r} could not be scaled onto the torque bound {tb:.6g}")
        elif orb.torque_max > tb * (1 + 1e-9):
            raise ValueError(f"gait {name!r} exceeds the torque bound: {orb.torque_max:.6g} > {tb:.6g}")
        names.append(name)
        specs.append(g.spec())
        dQ.append(np.asarray(orb.dQ[:2], dtype=float))
        dphi.append(float(orb.dphi))
        torque.append(float(orb.torque_max))
    return GaitLibrary(swimmer=swimmer, names=tuple(names), specs=tuple(specs), dQ=np.array(dQ),
                       dphi=np.array(dphi), torque=np.array(torque), cruise=names.index(cruise), torque_max=tb)


def sine_library(params: Params, skew: float = 0.9, torque_max: float | None = None) -> GaitLibrary:
    """The planning family's extremes at the torque bound: straight ``A sin 2 pi t`` and skewed turns.

    Entries ``straight`` (s = 0), ``ccw`` (s = -skew: beating about a negative
    mean angle turns counter-clockwise) and ``cw`` (s = +skew) of
    :class:`~swimoc.planning.family.InternalSineFamily`, each at the largest
    amplitude within the bound.
    """
    from swimoc.planning.family import InternalSineFamily

    fam = InternalSineFamily()
    s = float(skew)
    if not 0 < s < 1:
        raise ValueError(f"skew must lie in (0, 1), got {skew!r}")
    gaits = {"straight": fam.gait((0.5, 0.0)), "ccw": fam.gait((0.5, -s)), "cw": fam.gait((0.5, s))}
    return library_from_gaits("internal", params, gaits, "straight", torque_max)


def ocp_library(params: Params, thrust_npz, turn_npz, torque_max: float | None = None) -> GaitLibrary:
    """The internal OCP optima (``problems/internal_{thrust,turn}.py``) as a library: thrust, ccw, cw.

    Their joint angles (``opt_t``, ``opt_angle`` of each ``optimal_gait.npz``),
    restarted at alpha = 0 (:func:`zero_start_gait`), the turn optimum also
    mirrored, each scaled onto the torque bound; their orbits are solved to 2e-3
    relative (the bang-bang torques leave kinks in alpha).
    """
    th, tu = np.load(thrust_npz), np.load(turn_npz)
    gaits = {"thrust": zero_start_gait(th["opt_t"], th["opt_angle"]),
             "ccw": zero_start_gait(tu["opt_t"], tu["opt_angle"]),
             "cw": zero_start_gait(tu["opt_t"], tu["opt_angle"], mirror=True)}
    return library_from_gaits("internal", params, gaits, "thrust", torque_max, rtol=2e-3)


def zero_start_gait(t, alpha, n: int = 80, mirror: bool = False):
    """A periodic-spline gait through samples ``(t, alpha)`` of one period, time-shifted to ``alpha(0) = 0``.

    The samples (``t`` in [0, 1], the last sample may repeat the first at
    t = 1) are interpolated by a periodic cubic spline; the cycle is restarted
    at an upward zero crossing (found by Newton's method) and resampled at
    ``n`` uniform times into a :class:`~swimoc.gaits.spline.PeriodicSpline`.
    With ``mirror`` the gait is ``-alpha`` (the mirror image: turns the other way).
    A time shift changes neither the periodic orbit's dQ magnitude nor its dphi,
    only the cycle-start frame.
    """
    from scipy.interpolate import CubicSpline

    from swimoc.gaits.spline import PeriodicSpline

    t = np.asarray(t, dtype=float)
    a = -np.asarray(alpha, dtype=float) if mirror else np.asarray(alpha, dtype=float)
    if t.ndim != 1 or t.shape != a.shape or t.size < 4:
        raise ValueError("zero_start_gait: t and alpha must be 1-D arrays of the same length >= 4")
    if t[-1] >= 1.0 - 1e-12:
        t, a = t[:-1], a[:-1]
    cs = CubicSpline(np.append(t, 1.0 + t[0]), np.append(a, a[0]), bc_type="periodic")
    grid = t[0] + np.linspace(0.0, 1.0, 2049)
    f = cs(grid)
    up = np.flatnonzero((f[:-1] <= 0.0) & (f[1:] > 0.0))
    if not up.size:
        raise ValueError("zero_start_gait: the samples never cross alpha = 0 upwards")
    t0 = float(grid[up[0]])
    for _ in range(30):
        t0 -= float(cs(t0)) / float(cs(t0, 1))
    tj = np.arange(int(n)) / int(n)
    values = cs(t0 + tj - np.floor(t0 + tj - t[0]))
    values[0] = 0.0
    return PeriodicSpline(t=tj, values=values)
