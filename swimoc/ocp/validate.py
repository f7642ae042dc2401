"""Validation of an optimal gait: re-simulation and first-order prediction.

Re-simulation
-------------
The optimiser's torque ``tau~(t)`` is piecewise linear with kinks at the
collocation mesh points; :attr:`OCPResult.gait` represents it exactly
(:class:`~swimoc.gaits.PeriodicSpline`, degree 1).  It is fed back to
:func:`swimoc.solvers.periodic_orbit` at a finer resolution:

* nonlinear tail (``problem.model == 'nonlinear'``): the same, by the mapped
  collocation of :func:`swimoc.physics.nonlinear.orbit.nonlinear_orbit`
  (external: on the optimiser's mesh refined by 2, the torque as it is: its
  cycle mean is not removed, the nonlinear tail needs a nonzero one for zero
  rotation) with its own error estimate (``orbit_error_estimate``);
* external swimmer: spectral orbit, ``nodes + 8`` tail modes,
  :data:`RESIM_TIME_SAMPLES` time samples (the torque's Fourier coefficients
  decay like ``k^-2``; the resulting dQ error is far below 1e-4);
* internal swimmer: periodic Radau collocation with ``nodes + 4`` modes,
  twice the intervals and degree ``d + 1``, warm-started from the optimiser's
  solution.  The internal torque-driven orbit is badly conditioned: the cycle
  mean of ``alpha`` is fixed only at ``O(eps)`` by the torque's cycle mean (at
  rho = 0.2, eps = 0.7 a torque offset of 1e-4 moves mean alpha by about
  0.13 rad), so Newton needs the warm start and small discretisation
  differences of the rectified torque move mean alpha.  The
  internal swimmer is therefore also re-simulated with the **angle** drive
  on the optimiser's realised ``alpha(t)`` (``resimulated_angle``), which is
  well conditioned and checks the optimiser's dynamics directly.

The relative error of the objective (and of |dQ|, dphi) against the
re-simulation is reported; more than :data:`RESIM_TOL` (1 %) flags the result
(``resimulated['ok'] = False``).

First order
-----------
External swimmer: :func:`swimoc.theory.external.dQ_first_order` with
``drive='torque'``, i.e. on the leading-order angle
``phi0 = phi_in + T0^-1 int tau~`` (NOTES, "First-order check of
torque-driven gaits").  Internal swimmer: the analogous prescribed-torque
leading order ``R(alpha0) alpha0' = tau~`` with
``R(alpha) = U0y(alpha)/2 + (varphi0(alpha) + 1)/3`` (the order-0 joint
moment ``u0y/2 + thetadot0/3``), the mean of ``alpha0`` matched to the realised
one, then :class:`swimoc.theory.internal.InternalTheory` on ``alpha0``; the
same theory on the realised ``alpha`` is reported as ``first_order_realised``.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.optimize import brentq

from swimoc.gaits import PeriodicSpline
from swimoc.ocp.baseline import orbit_metrics
from swimoc.ocp.checks import FirstOrderCheck, Resimulation
from swimoc.ocp.model_orbit import is_nonlinear, orbit_on
from swimoc.ocp.objectives import get_objective
from swimoc.solvers import SolverError
from swimoc.solvers.result import OrbitResult, Trajectory
from swimoc.theory.external import T0, dQ_first_order

__all__ = ["resimulate", "first_order", "alpha0_from_torque", "RESIM_TOL", "RESIM_TIME_SAMPLES", "relative_error"]

#: Relative agreement required between the optimiser and its re-simulation.
RESIM_TOL = 0.01
#: Spectral time samples of the external re-simulation.
RESIM_TIME_SAMPLES = 4096


def relative_error(a: float, b: float) -> float:
    """``|a - b| / |b|`` (inf if b == 0 and a != 0)."""
    if b == 0:
        return 0.0 if a == 0 else float("inf")
    return float(abs(a - b) / abs(b))


def _summary(problem, orbit, reference: dict, torque_gait=None) -> dict:
    m = orbit_metrics(problem, orbit, torque_gait)
    dq_ref = np.asarray(reference["dQ"], dtype=float)
    out = {"dQ": [float(v) for v in m["dQ"]], "dphi": float(m["dphi"]), "energy": float(m["energy"]),
           "objective": float(m["objective"]), "torque_max": float(m["torque_max"]),
           "objective_error": relative_error(reference["objective"], m["objective"]),
           "dQ_error": float(np.linalg.norm(dq_ref - m["dQ"]) / max(np.linalg.norm(m["dQ"]), 1e-300)),
           "dphi_error": relative_error(reference["dphi"], m["dphi"]) if problem.family.turns else 0.0,
           "method": orbit.method, "discretisation": dict(orbit.discretisation), "residual": float(orbit.residual),
           "wall_s": float(orbit.wall_s)}
    if getattr(orbit, "error_estimate", None) is not None:
        out["orbit_error_estimate"] = float(orbit.error_estimate)  # the re-simulation's own error
    key = "dphi_error" if problem.objective == "turn" else "objective_error"
    out["error"] = out[key] if problem.objective != "turn" else max(out["objective_error"], 0.0)
    out["ok"] = bool(out["objective_error"] <= RESIM_TOL)
    return out


def _guess_orbit(model, samples: dict, t: np.ndarray) -> OrbitResult:
    """An :class:`OrbitResult` holding the optimiser's samples in ``model``'s layout (warm start)."""
    dae = model.dae
    nt = t.size
    x = np.vstack([samples[n] if n in samples else np.zeros(nt) for n in dae.x_names])
    z = np.vstack([samples[n] if n in samples else np.zeros(nt) for n in dae.z_names])  # extra modes start at 0
    u = np.atleast_2d(samples["tau"])
    traj = Trajectory(t=t, x=x, z=z, u=u, outputs={}, x_names=dae.x_names, z_names=dae.z_names, u_names=dae.u_names)
    return OrbitResult(dQ=np.zeros(2), dphi=0.0, trajectory=traj, torque=samples["tau"], torque_max=0.0,
                       method="ocp", discretisation={}, residual=0.0, convergence={}, model=model.describe())


def resimulate(problem, method, tau_gait, samples: dict, t: np.ndarray, reference: dict) -> Resimulation:
    """Re-simulate the optimal torque at finer resolution (see module docs); a typed :class:`Resimulation`.

    The checks of :func:`_resimulate` (a dict with the keys below) as a record; failures are
    ``ok = False`` with the reason in ``status``, never an exception.
    """
    return Resimulation.from_mapping(_resimulate(problem, method, tau_gait, samples, t, reference))


def _resimulate(problem, method, tau_gait, samples: dict, t: np.ndarray, reference: dict) -> dict:
    """Re-simulate the optimal torque at finer resolution (see module docs).

    Parameters
    ----------
    problem : GaitOCP
    method : DirectCollocation
    tau_gait : Gait
        The optimiser's torque.
    samples, t : dict, array
        The optimiser's states/algebraics on its time grid (warm start, frame).
    reference : dict
        The optimiser's ``dQ``, ``dphi``, ``objective``.

    Returns
    -------
    dict
        ``dQ``, ``dphi``, ``objective``, errors, ``ok`` (error <= 1 %), and for
        the internal swimmer ``angle`` (the angle-drive re-simulation); on a
        solver failure ``ok`` is False and ``status`` holds the message.
    """
    if problem.family.orbit_method == "spectral":
        nodes_f = min(problem.nodes + 8, 40)
        model = problem.make_model("torque", nodes_f)
        kw = {"n_time": RESIM_TIME_SAMPLES}
        if is_nonlinear(model):
            # the nonlinear tail's zero-rotation torque has a (small) nonzero mean: re-simulate the optimiser's
            # torque as it is, on its own mesh refined by 2 (its kinks stay on interval edges)
            g0 = tau_gait
            grid = np.asarray(method.grid, dtype=float)
            kw = {"mesh": np.sort(np.concatenate([grid, 0.5 * (grid[1:] + grid[:-1])]))}
        else:
            g0 = tau_gait.plus(-tau_gait.mean())
        try:
            orbit = orbit_on(model, g0, phi_mean=problem.phi_mean, **kw)
        except (SolverError, ValueError) as exc:
            return {"ok": False, "status": str(exc)}
        out = _summary(problem, orbit, reference, g0)
        out["orbit"] = orbit
        return out
    nodes_f = min(problem.nodes + 4, 40)
    K_f = 2 * method.intervals
    d_f = min(method.degree + 1, 9)
    phi_start = float(samples["phi"][0])
    out: dict = {}
    model = problem.make_model("torque", nodes_f)
    try:
        guess = _guess_orbit(model, samples, t)
        orbit = orbit_on(model, tau_gait, method="collocation", intervals=K_f, degree=d_f,
                               phi_start=phi_start, guess=guess)
        out = _summary(problem, orbit, reference, tau_gait)
        out["orbit"] = orbit
        out["alpha_mean_shift"] = float(np.mean(orbit.sample("alpha")) - np.mean(samples["alpha"]))
    except (SolverError, ValueError) as exc:
        out = {"ok": False, "status": f"torque-drive re-simulation failed: {exc}"}
    # angle drive on the realised alpha
    try:
        agait = PeriodicSpline(t[:-1] if t[-1] >= 1.0 else t, samples["alpha"][:-1] if t[-1] >= 1.0
                               else samples["alpha"], degree=3)
        amodel = problem.make_model("angle", nodes_f)
        ao = orbit_on(amodel, agait, method="collocation", intervals=K_f, degree=d_f, phi_start=phi_start)
        a_sum = _summary(problem, ao, reference)
        a_sum["orbit"] = ao
        a_sum["torque_excess"] = float(ao.torque_max / problem.tau_max - 1.0)
        out["angle"] = a_sum
    except (SolverError, ValueError) as exc:
        out["angle"] = {"ok": False, "status": str(exc)}
    return out


def alpha0_from_torque(theory, tau_gait, alpha_mean: float, n: int = 4096) -> PeriodicSpline:
    """Leading-order joint angle of a prescribed joint torque (see module docs).

    Solves ``R(alpha0) alpha0' = tau~ - mean(tau~)`` with the cycle mean of
    ``alpha0`` equal to ``alpha_mean``; returns a periodic cubic spline.

    Raises
    ------
    ValueError
        If ``alpha0`` would leave ``|alpha| < pi/2``.
    """
    A = np.linspace(-1.56, 1.56, 6241)
    U = theory.U0(A)
    R = U[1] / 2.0 + (U[2] + 1.0) / 3.0
    if np.any(R <= 0):
        raise ValueError("leading-order joint resistance R(alpha) is not positive")
    G = np.concatenate([[0.0], np.cumsum(0.5 * (R[1:] + R[:-1]) * np.diff(A))])
    G -= np.interp(0.0, A, G)
    tf = np.arange(8 * n + 1) / (8 * n)
    tau = np.asarray(tau_gait(tf), dtype=float)
    tau = tau - np.trapezoid(tau, tf)
    F = np.concatenate([[0.0], np.cumsum(0.5 * (tau[1:] + tau[:-1]) * np.diff(tf))])[::8][:-1]
    t = tf[::8][:-1]

    def alpha_of(a_in):
        g = np.interp(a_in, A, G) + F
        if g.min() <= G[0] or g.max() >= G[-1]:
            raise ValueError("leading-order alpha0 leaves |alpha| < pi/2")
        return np.interp(g, G, A)

    def mean_err(a_in):
        return float(np.mean(alpha_of(a_in))) - alpha_mean

    # admissible start values: G(a_in) + F(t) must stay inside the tabulated range
    g_lo, g_hi = G[0] - F.min(), G[-1] - F.max()
    if g_lo >= g_hi:
        raise ValueError("leading-order alpha0 leaves |alpha| < pi/2")
    pad = 1e-6 * (g_hi - g_lo)
    lo, hi = float(np.interp(g_lo + pad, G, A)), float(np.interp(g_hi - pad, G, A))
    if mean_err(lo) * mean_err(hi) > 0:
        raise ValueError(f"no leading-order alpha0 with mean {alpha_mean:.4g} inside |alpha| < pi/2")
    a_in = brentq(mean_err, lo, hi, xtol=1e-12)
    return PeriodicSpline(t, alpha_of(a_in), degree=3)


def first_order(problem, tau_gait, samples: dict, t: np.ndarray) -> FirstOrderCheck:
    """First-order prediction of the optimal gait's cycle, a typed :class:`FirstOrderCheck` (see :func:`_first_order`)."""
    return FirstOrderCheck.from_mapping(_first_order(problem, tau_gait, samples, t))


def _first_order(problem, tau_gait, samples: dict, t: np.ndarray) -> dict:
    """First-order prediction of the optimal gait's cycle (see module docs).

    Returns a dict with ``dQ``, ``dphi``, ``objective``, ``energy`` and, for
    the external thrust, ``bound`` = ``eps |C| (tau_max / T0)^2``.
    """
    p = problem.params
    if "torque" in problem.family.first_order_drives:  # the theory predicts a torque-driven gait directly
        g0 = tau_gait.plus(-tau_gait.mean())
        dq = dQ_first_order(p, g0, drive="torque", phi_mean=problem.phi_mean, n=RESIM_TIME_SAMPLES,
                                 mean_rtol=1e-6)
        tt = np.arange(RESIM_TIME_SAMPLES) / RESIM_TIME_SAMPLES
        energy = float(np.mean(np.asarray(g0(tt)) ** 2) / T0(p))
        out = {"dQ": [float(v) for v in dq], "dphi": 0.0, "energy": energy,
               "objective": problem.value(dq, 0.0, energy),
               "theory": "swimoc.theory.external.dQ_first_order(drive='torque'), phi0 = phi_in + T0^-1 int tau~"}
        if get_objective(problem.objective).displacement:
            out["bound"] = problem.family.theory(p).thrust_bound(problem.tau_max)
        return out
    from swimoc.theory.internal import InternalTheory

    th = InternalTheory(p)
    out = {}
    for key, gait in (("torque", None), ("realised", None)):
        try:
            if key == "torque":
                gait = alpha0_from_torque(th, tau_gait, float(np.trapezoid(samples["alpha"], t)))
            else:
                tt = t[:-1] if t[-1] >= 1.0 else t
                aa = samples["alpha"][:-1] if t[-1] >= 1.0 else samples["alpha"]
                gait = PeriodicSpline(tt, aa, degree=3)
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                dphi = float(th.dphi_first_order(gait, rtol=1e-7))
                dq = np.asarray(th.dQ_first_order(gait, rtol=1e-7), dtype=float)
            notes = sorted({str(w.message) for w in caught})
            if problem.objective != "turn":
                # theory frame: phi(0) = 0; problem frame: cycle mean of phi = 0 (leading order Phi0)
                ts = np.arange(2048) / 2048
                ph = th.Phi0(gait(ts)) - th.Phi0(gait(0.0))
                ref = float(np.mean(ph))
                c, s = math.cos(-ref), math.sin(-ref)
                dq = np.array([c * dq[0] - s * dq[1], s * dq[0] + c * dq[1]])
            ts = np.arange(4096) / 4096
            a, ad = gait(ts), gait(ts, 1)
            U = th.U0(a)
            energy = float(np.mean((U[1] / 2.0 + (U[2] + 1.0) / 3.0) * ad**2))
            rec = {"dQ": [float(v) for v in dq], "dphi": dphi, "energy": energy,
                   "objective": problem.value(dq, dphi, energy)}
            if notes:
                rec["quadrature_note"] = "; ".join(notes)
        except ValueError as exc:
            rec = {"status": f"first-order theory not applicable: {exc}"}
        if key == "torque":
            out.update(rec)
            out["theory"] = ("InternalTheory on alpha0 from R(alpha0) alpha0' = tau~ (leading-order joint "
                             "torque), mean alpha0 = realised mean")
        else:
            out["realised"] = rec
    return out
