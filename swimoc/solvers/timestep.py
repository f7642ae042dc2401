"""Time integration of a swimmer from any initial tail shape (transients).

Fixed-step Radau IIA collocation (degree d, classical order 2d-1, L-stable) on
the semi-explicit DAE; each step's collocation equations are solved by
Newton's method (CasADi ``rootfinder``; one iteration for a linear model) and
all steps of a run are chained in one CasADi ``mapaccum`` call.  This is the
solver for transients and the independent check of the periodic-orbit
solvers: after a few periods its per-cycle displacement approaches the
periodic orbit's (the paper: "n ~ 3 for most simulations").
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Mapping

import casadi as ca
import numpy as np

from swimoc.solvers.accuracy import DEFAULT_RTOL, ROUNDOFF, check_rtol, needed_by_order, not_converged_message, verdict
from swimoc.solvers.collocation import CollocationScheme, collocation_residuals
from swimoc.solvers.result import SolverError, Trajectory

__all__ = ["simulate", "Simulation", "DEFAULT_STEPS"]

#: Default time steps per period.
DEFAULT_STEPS = 200


@dataclass(frozen=True)
class Simulation:
    """A time-integrated run over several periods.

    ``trajectory`` holds the step-end samples (t = 0, h, ..., periods),
    ``dQ_per_cycle`` (periods, 2) the cargo displacement over each period
    (lab frame), ``dQ_cycle_frame`` the same expressed in the frame in which
    phi = 0 at the start of that cycle (the internal swimmer's Delta_0 Q),
    ``dphi_per_cycle`` the rotation over each period.  ``error_estimate``
    compares the last cycle with the same run at half the steps (Richardson,
    conservative order d); ``status`` is 'not_converged' when it misses the
    tolerance (``message`` names the steps needed).
    """

    trajectory: Trajectory
    dQ_per_cycle: np.ndarray
    dQ_cycle_frame: np.ndarray
    dphi_per_cycle: np.ndarray
    discretisation: Mapping[str, Any]
    model: Mapping[str, Any]
    wall_s: float
    status: str = "success"
    message: str = "converged"
    error_estimate: float | None = None
    error_detail: Mapping[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """True when the error estimate of the last cycle meets the tolerance."""
        return self.status == "success"

    def raise_for_status(self) -> "Simulation":
        """Return self if successful, else raise :class:`SolverError` with the status and message."""
        if not self.success:
            raise SolverError(self.message, status=self.status)
        return self


def _stepper(dae, scheme: CollocationScheme):
    d = scheme.degree
    f = dae.functions()
    nx, nz, nu = dae.nx, dae.nz, dae.nu
    X = [ca.SX.sym(f"X{j}", nx) for j in range(d)]
    Z = [ca.SX.sym(f"Z{j}", nz) for j in range(d)]
    x0 = ca.SX.sym("x0", nx)
    U = ca.SX.sym("U", nu, d)
    h = ca.SX.sym("h")
    res, x_end = collocation_residuals(f["ode"], f["alg"], scheme, h, x0, X, Z, [U[:, j] for j in range(d)])
    V = ca.vertcat(*X, *Z)
    P = ca.vertcat(x0, ca.vec(U), h)
    G = ca.Function("G", [V, P], [ca.vertcat(*res)])
    rf = ca.rootfinder("rf", "newton", G, {"abstol": 1e-11, "max_iter": 20, "error_on_fail": False})
    x0m, Um, hm, zg = ca.MX.sym("x0", nx), ca.MX.sym("U", nu, d), ca.MX.sym("h"), ca.MX.sym("zg", nz)
    guess = ca.vertcat(ca.repmat(x0m, d, 1), ca.repmat(zg, d, 1))
    sol = rf(guess, ca.vertcat(x0m, ca.vec(Um), hm))
    Zs = sol[nx * d :]
    x_end_f = ca.Function("xe", [x0, V], [x_end])
    xe = x_end_f(x0m, sol)
    z_last = Zs[nz * (d - 1) :]
    # residual check of the solved step
    res_norm = ca.norm_inf(G(sol, ca.vertcat(x0m, ca.vec(Um), hm)))
    step = ca.Function("step", [x0m, zg, Um, hm], [xe, z_last, res_norm], ["x0", "zg", "U", "h"], ["x1", "z1", "res"])
    return step


def simulate(model, gait, periods: int = 5, steps_per_period: int = DEFAULT_STEPS, degree: int = 3,
             c0: np.ndarray | None = None, phi0: float = 0.0, *, rtol: float = DEFAULT_RTOL) -> Simulation:
    """Integrate ``model`` under ``gait`` for ``periods`` periods from a given tail shape.

    Parameters
    ----------
    model : ExternalSwimmer or InternalSwimmer
    gait : Gait
        The drive's gait (angle or torque).
    periods : int
        Number of periods to integrate (>= 1).
    steps_per_period : int
        Fixed Radau steps per period.
    degree : int
        Radau IIA degree (stages).
    c0 : array (nodes,), optional
        Initial tail modal amplitudes (default: straight tail).  Use
        ``model.basis`` to project a shape.
    phi0 : float
        Initial cargo angle when phi is a state (torque drive, internal swimmer).
    rtol : float
        Relative tolerance of the error estimate on the last cycle's dQ and dphi.

    Raises
    ------
    SolverError
        If a Newton step fails (non-finite values or residual above 1e-6).
    """
    t_start = time.perf_counter()
    for name, v in (("periods", periods), ("steps_per_period", steps_per_period)):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise ValueError(f"{name} must be a positive integer, got {v!r}")
    periods, steps_per_period = int(periods), int(steps_per_period)
    rtol = check_rtol(rtol)
    scheme = CollocationScheme(degree, "radau")
    dae = model.dae
    x0 = np.zeros(dae.nx)
    if c0 is not None:
        c0 = np.asarray(c0, dtype=float).ravel()
        if c0.size != model.modes or not np.all(np.isfinite(c0)):
            raise ValueError(f"c0 must be {model.modes} finite modal amplitudes")
        x0[: model.modes] = c0
    if "phi" in dae.x_names:
        x0[dae.x_names.index("phi")] = phi0
    x1, z1, tk, h = _run(model, gait, scheme, periods, steps_per_period, x0)
    t = np.concatenate([[0.0], tk + h])
    z0 = dae.algebraic_solution()(x0[:, None], model.inputs(gait, np.array([0.0])))
    x = np.hstack([x0[:, None], x1])
    z = np.hstack([z0, z1])
    u = model.inputs(gait, t)
    outputs = dae.evaluate_outputs(x, z, u)
    traj = Trajectory(t=t, x=x, z=z, u=u, outputs=outputs, x_names=dae.x_names, z_names=dae.z_names,
                      u_names=dae.u_names)
    iQ = [dae.x_names.index("Qx"), dae.x_names.index("Qy")]
    Qn = x[iQ][:, ::steps_per_period].T
    phin = outputs["phi"][::steps_per_period]
    dQn = np.diff(Qn, axis=0)
    cs, sn = np.cos(phin[:-1]), np.sin(phin[:-1])
    dQ_frame = np.column_stack([cs * dQn[:, 0] + sn * dQn[:, 1], -sn * dQn[:, 0] + cs * dQn[:, 1]])
    dphin = np.diff(phin)
    # embedded estimate: the same run at half the steps per period
    est = {"tol": rtol, "method": "Richardson: steps_per_period against half of it (order d assumed)"}
    status, message = "success", "converged"
    if steps_per_period >= 2:
        sc = steps_per_period // 2
        xc, _, _, _ = _run(model, gait, scheme, periods, sc, x0)
        xq = np.hstack([x0[:, None], xc])[iQ][:, ::sc]
        if "phi" in dae.x_names:
            xc_phi = np.hstack([x0[:, None], xc])[dae.x_names.index("phi")][::sc]
            ph = xc_phi[-1] - xc_phi[-2]
        else:  # prescribed angle: no rotation per cycle
            ph = dphin[-1]
        fac = (steps_per_period / sc) ** degree - 1.0
        e_dq = float(np.linalg.norm((xq[:, -1] - xq[:, -2]) - dQn[-1])) / fac
        e_dphi = abs(float(ph) - float(dphin[-1])) / fac
        qpeak = float(np.max(np.linalg.norm(outputs["Qdot"], axis=0)))
        ok, rel = verdict(e_dq, e_dphi, dQn[-1], dphin[-1], ROUNDOFF * qpeak, rtol)
        est.update({"dQ": e_dq, "dphi": e_dphi, "relative": rel})
        rel_out = rel
        if not ok:
            need = needed_by_order(steps_per_period, rel, rtol, degree)
            status = "not_converged"
            message = not_converged_message("steps_per_period", steps_per_period, rel, rtol, need,
                                            f"Richardson estimate, order {degree} assumed")
    else:
        est.update({"dQ": float("inf"), "dphi": float("inf"), "relative": float("inf")})
        rel_out = float("inf")
        status, message = "not_converged", "not converged: steps_per_period=1 leaves no coarser run to estimate the error"
    return Simulation(
        trajectory=traj, dQ_per_cycle=dQn, dQ_cycle_frame=dQ_frame, dphi_per_cycle=dphin,
        discretisation={"modes": model.modes, "nodes": model.modes, "steps_per_period": steps_per_period,
                        "degree": degree,
                        "scheme": "radau"},
        model=model.describe(), wall_s=time.perf_counter() - t_start,
        status=status, message=message, error_estimate=rel_out, error_detail=est,
    )


def _run(model, gait, scheme: CollocationScheme, periods: int, steps_per_period: int, x0: np.ndarray):
    """All Radau steps of a run in one mapaccum call: ``(x (nx, n), z (nz, n), step starts, h)``."""
    dae = model.dae
    degree = scheme.degree
    cache = model.__dict__.setdefault("_timestep_cache", {})
    n = periods * steps_per_period
    key = (degree, n)
    if key not in cache:
        step = cache.get(("step", degree))
        if step is None:
            step = cache[("step", degree)] = _stepper(dae, scheme)
        cache[key] = step.mapaccum("run", n, [0, 1], [0, 1])
    run = cache[key]
    h = 1.0 / steps_per_period
    tk = np.arange(n) * h
    t_stages = (tk[:, None] + h * scheme.tau[None, 1:]).ravel()
    # column k*d + j is stage j of step k: the horizontal concatenation of the
    # per-step (nu, d) input blocks that mapaccum expects
    Ust = model.inputs(gait, t_stages)
    x1, z1, res = run(x0, np.zeros(dae.nz), Ust, h)
    x1, z1, res = np.array(x1), np.array(z1), np.array(res).ravel()
    if not np.all(np.isfinite(x1)) or np.max(res) > 1e-6:
        bad = int(np.argmax(~np.isfinite(res) | (res > 1e-6)))
        raise SolverError(f"Radau step {bad} failed (residual {res[bad]:.3g})", status="newton_failed")
    return x1, z1, tk, h
