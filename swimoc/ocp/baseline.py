"""Best-sinusoid baselines under the same constraints as an optimal-control problem.

Definition (used for every ratio reported by :mod:`swimoc.ocp`): the baseline
is the best **sinusoidal angle** gait -- the paper's family -- whose **peak
torque** (computed by :func:`swimoc.solvers.periodic_orbit` with the angle
drive, i.e. the torque the sinusoid actually needs, not its leading-order
estimate) is at most ``tau_max``, and which satisfies the problem's other
constraints (``|phi| <= phi_max``, the mean beat axis, ``|alpha| <=
alpha_max``, the thrust floor of the efficiency problem):

``external thrust / efficiency``
    ``phi = phi_mean + a sin(2 pi t)``, search over ``a`` (the mean is fixed
    by the problem).  The external swimmer's torque is linear in the gait, so
    the bound is ``a <= tau_max / torque_max(a = 1)``.  For reference the
    sinusoidal-*torque* gait ``tau~ = tau_max sin(2 pi t)`` is also evaluated
    (``torque_sine``).
``external lateral``
    A sinusoid with mean ``phi_mean`` moves along the beat axis only (its
    lateral displacement vanishes by symmetry), so the baseline is the best
    **velocity-modulated** sinusoid (paper, Figure 3)
    ``phi = phi_mean + a (sin(2 pi t + m cos 2 pi t) - J1(m))`` (cycle mean
    ``phi_mean``), search over ``a`` and ``|m| < 1``.
``internal turn / thrust / efficiency``
    ``alpha = o + a sin(2 pi t)``, search over amplitude ``a`` and offset
    ``o`` (the paper's offset-sinusoid turning gait), with
    ``|o| + a <= alpha_max``.

The baseline is evaluated at the optimisation's spatial resolution (same tail
modes) and, for the internal swimmer, the same collocation intervals and
degree (uniform mesh); the external swimmer's orbit is spectral in time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import j1

from swimoc.gaits import Sinusoid, velocity_modulated
from swimoc.gaits.base import Gait
from swimoc.ocp.model_orbit import orbit_on
from swimoc.solvers import SolverError

__all__ = ["Baseline", "best_sinusoid", "orbit_metrics", "EXTERNAL_TIME_SAMPLES"]

#: Spectral time samples for external-swimmer evaluations of smooth gaits.
EXTERNAL_TIME_SAMPLES = 512


@dataclass(frozen=True)
class Baseline:
    """The best sinusoid of a problem (see module docs)."""

    family: str
    gait: Gait
    parameters: dict
    dQ: np.ndarray
    dphi: float
    energy: float
    objective: float
    torque_max: float
    evaluations: int
    definition: str
    orbit: Any = field(repr=False, default=None)
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready dict (the gait as its ``to_dict`` and ``spec``)."""
        return {"family": self.family, "definition": self.definition, "parameters": dict(self.parameters),
                "gait": self.gait.to_dict(), "gait_spec": self.gait.spec(),
                "dQ": [float(v) for v in self.dQ], "dphi": float(self.dphi), "energy": float(self.energy),
                "objective": float(self.objective), "torque_max": float(self.torque_max),
                "evaluations": int(self.evaluations), **self.extra}


def _trapz_periodic(t: np.ndarray, f: np.ndarray) -> float:
    """Cycle integral of samples on [0, 1]: trapezoid (closed grid) or mean (open uniform grid)."""
    t = np.asarray(t, dtype=float)
    if t[-1] >= 1.0 - 1e-12:
        return float(np.trapezoid(f, t))
    return float(np.mean(f))


def orbit_metrics(problem, orbit, torque_gait=None) -> dict:
    """``dQ`` (in the problem's frame), ``dphi``, energy and objective of a periodic orbit.

    Frames: external swimmer, the lab frame (the orbit's mean phi is the
    problem's ``phi_mean``); internal swimmer, ``phi(0) = 0`` for ``turn`` and
    cycle-mean ``phi = 0`` otherwise (the orbit's ``dQ`` is rotated).

    The energy is ``int tau~ * rate dt`` (rate = phidot or alphadot).  For a
    piecewise-linear ``torque_gait`` it is evaluated as ``-int angle * dtau~/dt``
    (by parts over the period), the midpoint rate times the trapezoid of the
    smooth angle on each sample interval: the angle rate spikes after torque
    kinks, the angle does not.
    """
    t = np.asarray(orbit.t, dtype=float)
    ang = problem.angle_name
    if torque_gait is not None:
        a = np.asarray(orbit.sample(ang), dtype=float)
        tt = t
        if tt[-1] < 1.0 - 1e-12:
            tt, a = np.append(tt, 1.0), np.append(a, a[0])
        mid = 0.5 * (tt[1:] + tt[:-1])
        energy = -float(np.sum(np.asarray(torque_gait(mid, 1)) * 0.5 * (a[1:] + a[:-1]) * np.diff(tt)))
    else:
        rate = orbit.sample(ang + "dot")
        energy = _trapz_periodic(t, orbit.torque * rate)
    dQ = np.asarray(orbit.dQ, dtype=float)
    if problem.family.hinged:  # phi is the cargo's free orientation: measure dQ in the problem's frame
        phi = orbit.sample("phi")
        ref = float(phi[0]) if problem.phi_anchor == "start" else _trapz_periodic(t, phi)
        c, s = math.cos(-ref), math.sin(-ref)
        dQ = np.array([c * dQ[0] - s * dQ[1], s * dQ[0] + c * dQ[1]])
    return {"dQ": dQ, "dphi": float(orbit.dphi), "energy": energy,
            "objective": problem.value(dQ, orbit.dphi, energy), "torque_max": float(orbit.torque_max),
            "thrust": problem.value(dQ, orbit.dphi, energy) if problem.objective == "thrust"
            else -float(problem.axis() @ dQ)}


class _Evaluator:
    """Cached evaluation of angle gaits for one problem."""

    def __init__(self, problem, method) -> None:
        self.problem = problem
        self.model = problem.make_model("angle", problem.nodes)
        if problem.family.orbit_method == "spectral":
            self.kw = {"n_time": EXTERNAL_TIME_SAMPLES}
        else:
            self.kw = {"intervals": max(method.intervals, 16), "degree": method.degree}
        self.count = 0

    def __call__(self, gait: Gait) -> tuple[dict, Any] | tuple[None, None]:
        self.count += 1
        try:
            orbit = orbit_on(self.model, gait, **self.kw)
        except (SolverError, ValueError):
            return None, None
        return orbit_metrics(self.problem, orbit), orbit


def _argmax_1d(f, lo: float, hi: float, n: int = 12) -> tuple[float, float]:
    """Maximise a scalar function on [lo, hi]: grid then bounded Brent refinement."""
    xs = np.linspace(lo, hi, n)
    vals = np.array([f(x) for x in xs])
    vals = np.where(np.isfinite(vals), vals, -np.inf)
    i = int(np.argmax(vals))
    a, b = xs[max(i - 1, 0)], xs[min(i + 1, n - 1)]
    if b - a > 1e-9 and i not in (0, n - 1):
        r = minimize_scalar(lambda x: -f(x), bounds=(a, b), method="bounded", options={"xatol": 1e-4 * (hi - lo)})
        if np.isfinite(r.fun) and -r.fun > vals[i]:
            return float(r.x), float(-r.fun)
    return float(xs[i]), float(vals[i])


def best_sinusoid(problem, method, min_thrust: float | None = None) -> Baseline:
    """The best sinusoid of ``problem`` (see module docs) at ``method``'s resolution.

    Parameters
    ----------
    problem : GaitOCP
    method : DirectCollocation
    min_thrust : float, optional
        Thrust floor for the efficiency objective (default ``problem.min_thrust``,
        else the best thrust sinusoid's thrust).

    Raises
    ------
    ValueError
        If no sinusoid satisfies the constraints.
    """
    ev = _Evaluator(problem, method)
    family = problem.family.baseline_for(problem.objective)  # the registry's baseline family
    if family == "velocity_modulated":
        return _external_modulated(problem, ev)
    if family == "sinusoid":
        return _external_sine(problem, ev, min_thrust)
    if family == "offset_sinusoid":
        return _internal_sine(problem, ev, method, min_thrust)
    raise ValueError(f"no baseline of family {family!r} (swimmer {problem.swimmer}, objective {problem.objective})")


def _objective_or_nan(res: dict | None) -> float:
    return float("nan") if res is None else float(res["objective"])


def _external_sine(problem, ev, min_thrust) -> Baseline:
    pm = problem.phi_mean
    ref, _ = ev(Sinusoid(1.0, pm))
    a_max = problem.tau_max / ref["torque_max"]
    if problem.phi_max is not None:
        a_max = min(a_max, problem.phi_max - abs(pm))
        if a_max <= 0:
            raise ValueError("no sinusoid satisfies |phi| <= phi_max with the given phi_mean")
    obj = problem.objective
    floor = None
    if obj == "efficiency":
        floor = problem.min_thrust if problem.min_thrust is not None else min_thrust
        if floor is None:
            thr = problem.__class__(**{**_fields(problem), "objective": "thrust", "min_thrust": None})
            floor = _external_sine(thr, _Evaluator(thr, None), None).objective

    def f(a):
        res, _ = ev(Sinusoid(a, pm))
        if res is None:
            return float("nan")
        if floor is not None and res["thrust"] < floor * (1 - 1e-9):
            return -1e9 + res["thrust"]
        return res["objective"]

    a, _ = _argmax_1d(f, 0.05 * a_max, a_max)
    gait = Sinusoid(a, pm)
    res, orbit = ev(gait)
    if floor is not None and res["thrust"] < floor * (1 - 1e-6):
        raise ValueError(f"no sinusoid under the torque bound reaches the thrust floor {floor:.4g}")
    # reference: sinusoidal torque at the bound
    extra = {}
    try:
        tm = problem.make_model("torque", problem.nodes)
        o_t = orbit_on(tm, Sinusoid(problem.tau_max, 0.0), n_time=EXTERNAL_TIME_SAMPLES, phi_mean=pm)
        mt = orbit_metrics(problem, o_t)
        extra["torque_sine"] = {"gait": Sinusoid(problem.tau_max).to_dict(), "dQ": [float(v) for v in mt["dQ"]],
                                "objective": float(mt["objective"]), "energy": float(mt["energy"]),
                                "phi_amplitude": float(0.5 * np.ptp(o_t.sample("phi")))}
    except (SolverError, ValueError):
        pass
    if floor is not None:
        extra["min_thrust"] = float(floor)
    return Baseline("sine-angle", gait, {"amplitude": a, "offset": pm, "a_max": a_max}, res["dQ"], res["dphi"],
                    res["energy"], res["objective"], res["torque_max"], ev.count,
                    "phi = phi_mean + a sin(2 pi t), peak torque <= tau_max", orbit, extra)


def _fields(problem) -> dict:
    return {k: getattr(problem, k) for k in problem.__dataclass_fields__}


def _modulated(a, m, pm):
    return velocity_modulated(a, m, pm - a * float(j1(m)))


def _external_modulated(problem, ev) -> Baseline:
    pm = problem.phi_mean

    def a_max_of(m):
        res, _ = ev(_modulated(1.0, m, pm))
        am = problem.tau_max / res["torque_max"]
        if problem.phi_max is not None:
            am = min(am, (problem.phi_max - abs(pm)) / (1.0 + abs(float(j1(m)))))
        return am

    def f(a, m):
        res, _ = ev(_modulated(a, m, pm))
        return _objective_or_nan(res)

    best = (-np.inf, None, None)
    for m in np.linspace(-0.9, 0.9, 13):
        am = a_max_of(m)
        for frac in (0.4, 0.6, 0.8, 1.0):
            v = f(frac * am, m)
            if np.isfinite(v) and v > best[0]:
                best = (v, frac * am, m)
    _, a, m = best
    for _ in range(2):  # coordinate refinement
        m, _ = _argmax_1d(lambda mm: f(min(a, a_max_of(mm)), mm), max(m - 0.15, -0.95), min(m + 0.15, 0.95), 5)
        am = a_max_of(m)
        a, _ = _argmax_1d(lambda aa: f(aa, m), 0.3 * am, am, 6)
    gait = _modulated(a, m, pm)
    res, orbit = ev(gait)
    return Baseline("modulated-angle", gait, {"amplitude": a, "modulation": m, "offset": pm - a * float(j1(m)),
                                              "mean": pm}, res["dQ"], res["dphi"], res["energy"], res["objective"],
                    res["torque_max"], ev.count,
                    "phi = phi_mean + a (sin(2 pi t + m cos 2 pi t) - J1(m)), peak torque <= tau_max", orbit)


def _internal_sine(problem, ev, method, min_thrust) -> Baseline:
    lim = problem.alpha_limit
    tmax = problem.tau_max
    obj = problem.objective
    floor = None
    if obj == "efficiency":
        floor = problem.min_thrust if problem.min_thrust is not None else min_thrust
        if floor is None:
            thr = problem.__class__(**{**_fields(problem), "objective": "thrust", "min_thrust": None})
            floor = _internal_sine(thr, _Evaluator(thr, method), method, None).objective
    cache: dict = {}

    def evalg(a, o):
        key = (round(a, 12), round(o, 12))
        if key not in cache:
            cache[key] = ev(Sinusoid(a, o))
        return cache[key]

    def a_max_of(o):
        cap = lim - abs(o) - 1e-6
        if cap <= 0:
            return 0.0
        a = min(0.5, cap)
        for _ in range(5):
            res, _ = evalg(a, o)
            if res is None:
                a *= 0.7
                continue
            new = min(a * tmax / res["torque_max"], cap)
            if abs(new - a) < 1e-4 * a:
                a = new
                break
            a = new
        res, _ = evalg(a, o)
        while res is not None and res["torque_max"] > tmax * (1 + 1e-9):
            a *= 0.999 * tmax / res["torque_max"]
            res, _ = evalg(a, o)
        return a

    def score(a, o):
        res, _ = evalg(a, o)
        if res is None:
            return float("nan")
        if floor is not None and res["thrust"] < floor * (1 - 1e-9):
            return -1e9 + res["thrust"]
        return res["objective"]

    if problem.alpha_mean is not None:
        offsets = [problem.alpha_mean]
    else:
        offsets = list(np.linspace(-0.8 * lim, 0.8 * lim, 9))
    best = (-np.inf, 0.0, 0.0)
    for o in offsets:
        am = a_max_of(o)
        if am <= 0:
            continue
        for frac in (0.6, 1.0):
            v = score(frac * am, o)
            if np.isfinite(v) and v > best[0]:
                best = (v, frac * am, o)
    _, a, o = best
    if problem.alpha_mean is None:
        step = 0.8 * lim / 4
        o, _ = _argmax_1d(lambda oo: score(a_max_of(oo), oo), max(o - step, -lim + 0.05), min(o + step, lim - 0.05), 5)
    am = a_max_of(o)
    a, _ = _argmax_1d(lambda aa: score(aa, o), 0.5 * am, am, 4)
    gait = Sinusoid(a, o)
    res, orbit = evalg(a, o)
    if res is None:
        raise ValueError("no sinusoid satisfies the constraints of the internal problem")
    if floor is not None and res["thrust"] < floor * (1 - 1e-6):
        raise ValueError(f"no sinusoid under the torque bound reaches the thrust floor {floor:.4g}")
    extra = {"min_thrust": float(floor)} if floor is not None else {}
    return Baseline("offset-sine-angle", gait, {"amplitude": a, "offset": o}, res["dQ"], res["dphi"], res["energy"],
                    res["objective"], res["torque_max"], ev.count,
                    "alpha = o + a sin(2 pi t), peak joint torque <= tau_max, |o| + a <= alpha_max", orbit, extra)
