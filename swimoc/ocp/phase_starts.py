"""Starts of the phase transcription: stroke families with 1..M strokes and mixed ones.

A start is a bang-bang torque pattern: ``n`` strokes per period, each a
positive then a negative half of equal length (``square<n>``), or ``n``
strokes of unequal lengths ``(2, 1, ..., 1)`` (``mixed<n>``: one long stroke
among short ones).  Its phase boundaries are the switch times.  Family ``n``
is its own NLP with exactly ``2n`` phases (no idle phases), or ``4n`` with a
transition phase (a pause) after every switch.  The states are read off the
physical periodic orbit of the start:

* external swimmer: the torque pattern itself (spectral orbit, exact per
  harmonic; switch-aligned collocation for the nonlinear tail);
* internal swimmer: a triangle wave of ``alpha`` with the same switch times
  (angle drive, well conditioned), scaled so that its joint torque reaches
  the bound; its torque is averaged over each interval.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swimoc.gaits import PeriodicSpline, PiecewiseConstant
from swimoc.ocp.starts import orbit_samples
from swimoc.ocp.model_orbit import is_nonlinear, orbit_on
from swimoc.solvers import periodic_orbit

__all__ = ["TRANSITION", "PhaseStart", "stroke_pattern", "start_names", "orbit_of_pattern", "guess_from_samples", "with_quadratures",
           "sine_start", "phase_start_names"]


@dataclass(frozen=True)
class PhaseStart:
    """A named start: phase durations, per-phase signs and the orbit samples it came from."""

    name: str
    H: np.ndarray
    signs: np.ndarray
    description: str


def start_names(strokes: int) -> tuple[str, ...]:
    """Deterministic start order: ``square1..squareM`` then ``mixed2..mixedM``."""
    return tuple(f"square{n}" for n in range(1, strokes + 1)) + tuple(f"mixed{n}" for n in range(2, strokes + 1))


def phase_start_names(problem, method) -> tuple[str, ...]:
    """The starts of the global search: the stroke families, and first the best offset sinusoid where the
    joint angle's rate has ``pieces`` pieces (angle formulation)."""
    names = start_names(method.strokes)
    if method.formulation == "angle" and method.pieces is not None:
        names = ("sine",) + names
    return names


#: Initial duration of a transition phase (a pause or partial level at a switch).
TRANSITION = 0.004


def stroke_pattern(name: str, phases: int | None = None, transitions: bool = False) -> PhaseStart:
    """Phase durations and signs of the start ``name`` (``2n`` phases for ``n`` strokes).

    ``phases`` (optional, >= 2n) halves the longest phases (first on ties) until there are that many.
    """
    kind, n = name.rstrip("0123456789"), int(name[len(name.rstrip("0123456789")):] or 0)
    phases = 2 * n if phases is None else int(phases)
    if kind not in ("square", "mixed") or n < 1 or 2 * n > phases:
        raise ValueError(f"unknown start {name!r} (square<n>, mixed<n> with n >= 1)")
    lengths = np.ones(n) if kind == "square" else np.array([2.0] + [1.0] * (n - 1))
    lengths = lengths / lengths.sum()
    if transitions:
        tr = TRANSITION
        H = list(np.ravel([[l / 2 - tr, tr, l / 2 - tr, tr] for l in lengths]))
        signs = [1.0, 0.0, -1.0, 0.0] * n
        phases = max(phases, 4 * n)
    else:
        H = list(np.repeat(lengths / 2.0, 2))
        signs = [1.0, -1.0] * n
    while len(H) < phases:
        i = int(np.argmax(H))
        H[i:i + 1] = [H[i] / 2.0, H[i] / 2.0]
        signs[i:i + 1] = [signs[i], signs[i]]
    desc = (f"bang-bang torque, {n} equal strokes" if kind == "square"
            else f"bang-bang torque, {n} strokes of lengths {tuple(float(v) for v in np.round(lengths, 3))}")
    return PhaseStart(name, np.array(H), np.array(signs), desc)


def _edges_values(start: PhaseStart):
    edges = np.concatenate([[0.0], np.cumsum(start.H)])
    edges[-1] = 1.0
    keep = np.concatenate([[True], np.diff(start.signs) != 0])
    idx = np.nonzero(keep)[0]
    e = np.concatenate([edges[idx], [1.0]])
    return e, start.signs[idx]


def orbit_of_pattern(problem, start: PhaseStart, modes: int, kind: str):
    """The physical orbit of a start (see module docs) and its samples ``(t, {name: values})``."""
    tb = problem.tau_max
    e, s = _edges_values(start)
    if not problem.family.hinged:  # clamped tail: the torque pattern itself
        model = problem.make_model("torque", modes)
        if is_nonlinear(model):
            # the nonlinear tail: switch-aligned collocation (swimoc.physics.nonlinear.switching)
            from swimoc.physics.nonlinear.switching import piecewise_torque_orbit

            orbit = piecewise_torque_orbit(model, e, tb * s, 8, phi_mean=problem.phi_mean, estimate_error=False)
        else:
            orbit = periodic_orbit(model, PiecewiseConstant(e, tb * s), n_time=2048, phi_mean=problem.phi_mean)
        names = list(model.dae.x_names) + list(model.dae.z_names) + ["tau"]
        t, smp = orbit_samples(orbit, names)
        return orbit, t, smp
    # internal: triangle alpha through the switch times, angle drive
    amodel = problem.make_model("angle", modes)
    off = 0.0 if problem.alpha_mean is None else problem.alpha_mean
    corners_t = e[:-1]
    rising = s > 0
    amp = 0.4
    for _ in range(3):
        lv = np.where(rising, -amp, amp)  # value at the start of each half stroke
        g = PeriodicSpline(corners_t, off + lv, degree=1)
        orbit = orbit_on(amodel, g, method="collocation", intervals=max(64, 16 * len(corners_t)),
                         estimate_error=False)
        peak = float(orbit.torque_max)
        new = min(amp * 0.9 * tb / peak, 0.95 * problem.alpha_limit - abs(off))
        if abs(new - amp) < 0.02 * amp:
            break
        amp = new
    return _angle_samples(problem, amodel, g, orbit)


def _angle_samples(problem, amodel, g, orbit):
    """Samples of an angle-drive orbit of the gait ``g``, in the problem's frame (``alpha``, ``alphadot``
    exact from the gait)."""
    names = list(amodel.dae.x_names) + list(amodel.dae.z_names) + ["tau"]
    t, smp = orbit_samples(orbit, names)
    smp["alpha"] = np.asarray(g(t), dtype=float)
    smp["alphadot"] = np.asarray(g(t, 1), dtype=float)
    phi = smp["phi"]
    rot = -float(phi[0]) if problem.objective == "turn" else -float(np.trapezoid(phi, t))
    if rot:
        c, si = np.cos(rot), np.sin(rot)
        qx, qy = smp["Qx"] - smp["Qx"][0], smp["Qy"] - smp["Qy"][0]
        smp["Qx"], smp["Qy"] = c * qx - si * qy, si * qx + c * qy
        smp["phi"] = phi + rot
    return orbit, t, smp


#: Samples per period of the sinusoidal start's angle (a cubic spline through them).
SINE_SAMPLES = 256


def sine_start(problem, baseline, modes: int, phases: int = 2):
    """The internal swimmer's start from the best offset sinusoid ``alpha = o + a sin(2 pi t)`` (the
    baseline), shifted in time so that ``alpha`` is lowest at ``t = 0`` (the transcription's time anchor:
    the rate turns upwards there), on ``phases`` equal phases.

    Returns
    -------
    (PhaseStart, t, samples)
    """
    par = baseline.parameters
    a, o = float(par["amplitude"]), float(par["offset"])
    ts = np.arange(SINE_SAMPLES) / SINE_SAMPLES
    g = PeriodicSpline(ts, o - a * np.cos(2.0 * np.pi * ts), degree=3)
    amodel = problem.make_model("angle", modes)
    orbit = orbit_on(amodel, g, method="collocation", intervals=64, estimate_error=False)
    _, t, smp = _angle_samples(problem, amodel, g, orbit)
    H = np.full(phases, 1.0 / phases)
    signs = np.where(np.arange(phases) < phases // 2, 1.0, -1.0)
    st = PhaseStart("sine", H, signs, f"the best offset sinusoid alpha = {o:.4g} - {a:.4g} cos(2 pi t)")
    return st, t, smp


def _cumulative(t, f):
    return np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))])


def with_quadratures(form, t, smp) -> dict:
    """Add the quadrature states ``I_phi``, ``I_alpha``, ``E`` to orbit samples."""
    out = dict(smp)
    out["I_phi"] = _cumulative(t, smp["phi"])
    if "I_alpha" in form.names:
        out["I_alpha"] = _cumulative(t, smp["alpha"])
    from swimoc.registry import swimmer

    rate = smp[swimmer(form.model.kind).angle_rate]  # power = torque x rate of the actuated angle
    out["E"] = _cumulative(t, smp["tau"] * rate)
    return out


def guess_from_samples(nlp, start: PhaseStart, t, smp) -> np.ndarray:
    """Scaled primal vector of ``nlp`` from samples of a (near-)periodic orbit and a start pattern."""
    form, L, S = nlp.form, nlp.layout, nlp.scales
    tg = nlp.grid(start.H)
    h = np.diff(tg)
    ts = tg[:-1, None] + h[:, None] * nlp.scheme.tau[None, 1:]

    def at(names, tt, scale):
        cols = [np.interp(tt, t, smp[n]) if n in smp else np.zeros_like(tt) for n in names]
        return np.stack(cols, axis=-1) / scale

    xs = at(form.names, tg, S.x)
    X = at(form.names, ts, S.x)
    Z = at(form.z_names, ts, S.z)
    Z0 = at(form.z_names, tg[:-1], S.z) if L.left_algebraic else None
    for n in ("Qx", "Qy", "I_phi", "E", "I_alpha"):
        if n in form.names:
            i = form.index(n)
            off = xs[0, i]
            xs[:, i] -= off
            X[:, :, i] -= off
    mid = 0.5 * (tg[:-1] + tg[1:])
    if L.phase_controls and "control_levels" in smp:
        U = np.asarray(smp["control_levels"]) / S.c
    elif L.phase_controls and "control" in smp:
        # the control at each phase's middle (phases are where the control is constant)
        pe = np.concatenate([[0.0], np.cumsum(start.H)])
        U = np.interp(0.5 * (pe[:-1] + pe[1:]), t, smp["control"]) / S.c
    elif L.phase_controls and form.kind == "torque":
        U = start.signs * 0.98
    elif L.phase_controls:
        pe = np.concatenate([[0.0], np.cumsum(start.H)])
        U = np.interp(0.5 * (pe[:-1] + pe[1:]), t, smp["alphadot"]) / S.c
    elif "control" in smp:
        U = np.interp(mid, t, smp["control"]) / S.c
    elif form.kind == "torque":
        U = np.repeat(start.signs, L.per_phase) * 0.98
    else:
        U = np.interp(mid, t, smp["alphadot"]) / S.c
    return L.pack(xs, X, Z, Z0, U, start.H)
