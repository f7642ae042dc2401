"""Initial guesses (starts) for the gait NLP.

Every start is a *physical* periodic orbit, so the NLP starts feasible up to
the piecewise-linear representation of the torque:

* external swimmer: a torque gait (smoothed square waves with ``n`` switch
  pairs per period, ramps at the rate bound) or an angle gait (the best
  sinusoid, a velocity-modulated sinusoid) solved by
  :func:`swimoc.solvers.periodic_orbit` (spectral, exact per harmonic);
* internal swimmer: angle gaits (offset sinusoid, smoothed triangle waves,
  velocity-modulated) solved with the angle drive (well conditioned; the
  torque-driven orbit of the internal swimmer is not, see
  :mod:`swimoc.ocp.validate`), their joint torque read off the orbit.

Every start is shifted in time so that the torque crosses zero upwards at
``t = 0`` (the NLP's phase anchor) and rotated into the NLP's frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swimoc.gaits import Fourier, PeriodicSpline, Sinusoid, velocity_modulated
from swimoc.gaits.base import Gait
from swimoc.registry import swimmer, swimmer_names
from swimoc.ocp.model_orbit import orbit_on

__all__ = ["Start", "square_torque", "triangle_angle", "guess_from_orbit", "upward_zero", "orbit_samples",
           "DEFAULT_STARTS"]

#: Starts tried by ``start='auto'`` for each (swimmer, objective): a view of the registry's
#: ``SwimmerFamily.ocp_starts`` for the families registered at import (kept name).
DEFAULT_STARTS = {(name, objective): tuple(starts) for name in swimmer_names()
                  for objective, starts in swimmer(name).ocp_starts.items()}


@dataclass(frozen=True)
class Start:
    """A named initial guess: the primal vector and where it came from."""

    name: str
    w0: np.ndarray
    description: str


def square_torque(tau_max: float, pairs: int, ramp: float | None, duty: float = 0.5) -> PeriodicSpline:
    """Smoothed square torque with ``pairs`` switch pairs per period (piecewise linear).

    ``tau~(0) = 0`` rising; the torque changes at the rate ``2 tau_max / ramp``
    (``ramp``: time of a full swing ``-tau_max -> tau_max`` as a fraction of the
    period; default 0.05).  ``duty`` is the fraction of each stroke spent on
    the positive side; the levels ``+a``, ``-b`` keep a zero cycle mean with
    ``max(a, b) = tau_max`` (lowered if a stroke is too short for its ramps).
    """
    n = int(pairs)
    if n < 1:
        raise ValueError(f"pairs must be >= 1, got {pairs!r}")
    if not 0.05 <= duty <= 0.95:
        raise ValueError(f"duty must be in [0.05, 0.95], got {duty!r}")
    T = 1.0 / n
    rate = 2.0 * tau_max / (0.05 if ramp is None else float(ramp))
    up, down = duty * T, (1.0 - duty) * T
    # zero mean: a * up = b * down (the ramps are antisymmetric about each level's centre)
    if up >= down:
        b = tau_max
        a = b * down / up
    else:
        a = tau_max
        b = a * up / down
    # strokes must hold their ramps: 2 a / rate <= up, 2 b / rate <= down
    s = min(1.0, 0.5 * rate * up / a, 0.5 * rate * down / b)
    a, b = a * s, b * s
    ta, tb = a / rate, b / rate
    ts, vs = [], []
    for k in range(n):
        t0 = k * T
        for dt, v in ((0.0, 0.0), (ta, a), (up - ta, a), (up, 0.0), (up + tb, -b), (T - tb, -b)):
            if ts and t0 + dt <= ts[-1] + 1e-12:
                continue
            ts.append(t0 + dt)
            vs.append(v)
    ts.append(1.0)
    vs.append(0.0)
    ts, vs = np.array(ts), np.array(vs)
    # exact zero mean: scale down the lobe with the larger area (slopes stay within the rate)
    seg = 0.5 * (vs[1:] + vs[:-1]) * np.diff(ts)
    pos, neg = float(np.sum(seg[seg > 0])), float(-np.sum(seg[seg < 0]))
    if pos > neg > 0:
        vs = np.where(vs > 0, vs * neg / pos, vs)
    elif neg > pos > 0:
        vs = np.where(vs < 0, vs * pos / neg, vs)
    return PeriodicSpline(ts, vs, degree=1)


def triangle_angle(amplitude: float, offset: float, pairs: int, harmonics: int = 4) -> Fourier:
    """Smoothed triangle wave ``offset + amplitude * tri(pairs t)`` (odd harmonics up to 2*harmonics-1).

    Its angle rate is a smoothed square wave: at leading order the joint
    torque is bang-bang-like.  ``tri`` starts at its minimum (rising).
    """
    n = int(pairs)
    cos = [0.0] * (n * (2 * harmonics - 1))
    for i in range(harmonics):
        m = 2 * i + 1
        cos[n * m - 1] = -amplitude * 8.0 / (math.pi**2 * m**2)
    return Fourier(a0=float(offset), cos=tuple(cos), sin=())


def upward_zero(t: np.ndarray, f: np.ndarray) -> float:
    """Time in [0, 1) of the upward zero crossing of periodic samples ``f(t)`` with the largest slope."""
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    if t[-1] >= 1.0:
        t, f = t[:-1], f[:-1]
    fn = np.roll(f, -1)
    tn = np.roll(t, -1)
    tn[-1] += 1.0
    idx = np.nonzero((f < 0) & (fn >= 0))[0]
    if idx.size == 0:
        return 0.0
    slope = (fn[idx] - f[idx]) / (tn[idx] - t[idx])
    i = idx[int(np.argmax(slope))]
    tz = t[i] - f[i] * (tn[i] - t[i]) / (fn[i] - f[i])
    return float(tz % 1.0)


def orbit_samples(orbit, names) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Samples of an orbit on ``[0, 1]`` including the end point (drift states continued).

    Returns ``(t, {name: values})`` for each requested name (``'tau'`` is the torque).
    """
    t = np.asarray(orbit.t, dtype=float)
    close = t[-1] < 1.0
    out = {}
    for name in names:
        v = np.asarray(orbit.torque if name == "tau" else orbit.sample(name), dtype=float)
        if close:
            end = v[0]
            if name == "Qx":
                end = v[0] + orbit.dQ[0]
            elif name == "Qy":
                end = v[0] + orbit.dQ[1]
            elif name == "phi":
                end = v[0] + orbit.dphi
            v = np.append(v, end)
        out[name] = v
    if close:
        t = np.append(t, 1.0)
    return t, out


def guess_from_orbit(nlp, orbit, rotate: float = 0.0) -> np.ndarray:
    """Primal vector of ``nlp`` interpolated from a periodic orbit (any drive of the same swimmer).

    The torque becomes piecewise linear through its values at the interval
    boundaries (the NLP's representation); ``rotate`` turns the frame
    (phi and Q) by this angle.
    """
    dae = nlp.dae
    names = list(dae.x_names) + list(dae.z_names) + ["tau"]
    cn = [n for n in dae.x_names if n.startswith("c")]
    n_orbit = sum(1 for n in orbit.trajectory.x_names if n.startswith("c"))
    t, s = orbit_samples(orbit, [n for n in names if not (n in cn and int(n[1:]) >= n_orbit)])
    for n in cn:
        if n not in s:
            s[n] = np.zeros_like(t)
    if rotate:
        cr, sr = math.cos(rotate), math.sin(rotate)
        qx, qy = s["Qx"], s["Qy"]
        s["Qx"], s["Qy"] = cr * qx - sr * qy, sr * qx + cr * qy
        s["phi"] = s["phi"] + rotate
        if "phidot" not in dae.z_names:
            pass
    tn = nlp.grid
    ts = nlp.stage_times()

    def interp(name, tt):
        return np.interp(tt, t, s[name])

    xn = list(dae.x_names)
    tau_nodes = interp("tau", tn)
    tau_nodes[0] = 0.0
    tau_nodes[-1] = 0.0
    tmax = nlp.problem.tau_max
    tau_nodes = np.clip(tau_nodes, -tmax, tmax)
    xs = np.column_stack([interp(n, tn) for n in xn] + [tau_nodes])
    xs[0, xn.index("Qx")] = xs[0, xn.index("Qy")] = 0.0
    V = np.diff(tau_nodes) / nlp.h
    X = np.stack([np.column_stack([interp(n, ts[:, j]) for n in xn]
                                  + [tau_nodes[:-1] + V * (ts[:, j] - tn[:-1])]) for j in range(nlp.d)], axis=1)
    Z = np.stack([np.column_stack([interp(n, ts[:, j]) for n in dae.z_names]) for j in range(nlp.d)], axis=1)
    return nlp.pack(xs, X, Z, V)


def aligned_angle_orbit(problem, gait: Gait, nodes: int, method_kw: dict):
    """Angle-drive orbit of ``gait`` shifted so that its torque crosses zero upwards at t = 0.

    Returns ``(orbit, shifted_gait)``.
    """
    model = problem.make_model("angle", nodes)
    kw = dict(method_kw)
    orbit = orbit_on(model, gait, **kw, estimate_error=False)
    t, s = orbit_samples(orbit, ["tau"])
    ts = upward_zero(t, s["tau"])
    shifted = gait.shifted(-ts)
    return orbit_on(model, shifted, **kw, estimate_error=False), shifted


def torque_orbit(problem, gait: Gait, nodes: int, n_time: int = 1024):
    """External swimmer: spectral orbit of a torque gait (mean removed) at ``phi_mean``."""
    model = problem.make_model("torque", nodes)
    g = gait.plus(-gait.mean())
    return orbit_on(model, g, n_time=n_time, phi_mean=problem.phi_mean, estimate_error=False)


def make_start(name: str, nlp, problem, baseline, orbit_kw: dict) -> Start:
    """Build the named start for ``nlp`` (see :meth:`swimoc.ocp.problem.GaitOCP.solve`)."""
    nodes = problem.nodes
    tmax = problem.tau_max
    ramp = problem.rate_limit.ramp
    if name in ("sine",) and baseline is None:
        raise ValueError("start 'sine' needs the best-sinusoid baseline, which does not exist for this problem")
    if name == "zero":
        w0 = np.zeros(nlp.n_w)
        return Start(name, w0, "the trivial gait tau~ = 0 (a stationary point; refused if it wins)")
    if not problem.family.hinged:  # clamped tail: torque patterns and angle gaits of phi
        if name.startswith("square") or name.startswith("skewed"):
            pairs = int(name[-1])
            duty = 0.5
            if name.startswith("skewed"):
                # lateral: slow while phi > 0, fast while phi < 0 (C < 0 moves +e2)
                duty = 0.5 + 0.2 * problem.sense
            gait = square_torque(tmax, pairs, ramp, duty=duty)
            orbit = torque_orbit(problem, gait, nodes)
            return Start(name, guess_from_orbit(nlp, orbit),
                         f"smoothed square torque, {pairs} switch pair(s) per period, duty {duty:g}")
        if name in ("sine", "modulated"):
            lateral = problem.objective == "lateral"
            if (name == "sine") != lateral and baseline is not None:
                g = baseline.gait  # the best sinusoid (lateral: the best velocity-modulated gait)
            elif (name == "sine") != lateral:  # no baseline (eps continuation): the family's plain member
                g = velocity_modulated(0.8, 0.5 * problem.sense, problem.phi_mean) if lateral else \
                    Sinusoid(1.0, problem.phi_mean)
            elif name == "sine":
                g = Sinusoid(1.0, problem.phi_mean)
            else:
                g = velocity_modulated(0.8, 0.5 * problem.sense, problem.phi_mean)
            orbit, shifted = aligned_angle_orbit(problem, g, nodes, {"n_time": 1024})
            if baseline is None or g is not baseline.gait:
                # scale the oscillation to the torque bound (the external torque is linear in the gait)
                s = 0.98 * tmax / orbit.torque_max
                g = g.plus(-problem.phi_mean).scaled(s).plus(problem.phi_mean)
                orbit, shifted = aligned_angle_orbit(problem, g, nodes, {"n_time": 1024})
            return Start(name, guess_from_orbit(nlp, orbit), f"angle gait {shifted.spec()}")
        raise ValueError(f"unknown start {name!r} for the {problem.swimmer} swimmer")
    # hinged tail (internal swimmer): angle gaits, angle drive
    K = max(nlp.K, 32)
    kw = {"intervals": K, "degree": 3}
    off = baseline.parameters.get("offset", 0.0) if baseline is not None else 0.0
    amp = baseline.parameters.get("amplitude", 0.5) if baseline is not None else 0.5
    if name == "sine":
        g = baseline.gait
    elif name.startswith("square"):
        pairs = int(name[-1])
        g = triangle_angle(amp / pairs, off, pairs)
    elif name == "modulated":
        g = velocity_modulated(amp, 0.5 * (1 if problem.objective != "turn" else problem.sense), off)
    else:
        raise ValueError(f"unknown start {name!r} for the {problem.swimmer} swimmer")
    orbit, shifted = aligned_angle_orbit(problem, g, nodes, kw)
    if name != "sine":
        # rescale the oscillation to the torque bound (torque ~ amplitude)
        for _ in range(2):
            if orbit.torque_max <= tmax and orbit.torque_max > 0.9 * tmax:
                break
            s = 0.97 * tmax / orbit.torque_max
            g2 = g.plus(-off).scaled(s).plus(off) if abs(s - 1) > 1e-3 else g
            lim = problem.alpha_limit
            if g2.max_abs() >= lim:
                break
            g = g2
            orbit, shifted = aligned_angle_orbit(problem, g, nodes, kw)
    rot = 0.0
    if nlp.phi_anchor == "mean":
        t, s = orbit_samples(orbit, ["phi"])
        rot = -float(np.trapezoid(s["phi"], t))
    else:
        rot = -float(orbit.sample("phi")[0])
    return Start(name, guess_from_orbit(nlp, orbit, rotate=rot), f"angle gait {shifted.spec()}")
