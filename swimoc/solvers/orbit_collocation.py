"""Periodic orbit by collocation in time with periodicity, solved by Newton.

The generic periodic-regime solver (any swimmer, linear or not): Radau IIA
collocation on K uniform intervals of one period, all stage values unknown,
closed by

* periodicity of the periodic states (tail modes, and angles that are
  periodic states), ``x_p(1) = x_p(0)``;
* anchors for the drift states: ``Q(0) = 0``, and ``phi(0) = phi_start``
  for a cargo angle that drifts (internal swimmer), or the cycle mean of phi
  for the external torque drive (phi periodic but defined up to a constant).

The resulting square sparse system is solved by CasADi's Newton rootfinder;
for the external swimmer it is linear in the unknowns except for Q and u^x,
and Newton converges in two iterations.  There is no transient to wait out.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from swimoc.solvers.collocation import CollocationScheme, collocation_residuals
from swimoc.solvers.result import OrbitResult, SolverError, Trajectory

__all__ = ["collocation_orbit", "DEFAULT_INTERVALS"]

#: Default collocation intervals per period.
DEFAULT_INTERVALS = 64


def _build(dae, scheme: CollocationScheme, K: int, phi_anchor: str):
    d = scheme.degree
    f = dae.functions()
    nx, nz, nu = dae.nx, dae.nz, dae.nu
    xs = [ca.SX.sym(f"x{k}", nx) for k in range(K)]  # interval starts (x_K = x_0 periodic part)
    X = [[ca.SX.sym(f"X{k}_{j}", nx) for j in range(d)] for k in range(K)]
    Z = [[ca.SX.sym(f"Z{k}_{j}", nz) for j in range(d)] for k in range(K)]
    U = ca.SX.sym("U", nu, K * d)
    anchor = ca.SX.sym("anchor")
    h = 1.0 / K
    eqs = []
    iphi = dae.x_names.index("phi") if "phi" in dae.x_names else None
    x_end = None
    for k in range(K):
        res, x_end = collocation_residuals(f["ode"], f["alg"], scheme, h, xs[k], X[k], Z[k],
                                           [U[:, k * d + j] for j in range(d)])
        eqs += res
        if k + 1 < K:
            eqs.append(xs[k + 1] - x_end)
    # periodicity of periodic states, anchors for drift states (Q(0) = 0, a drifting phi(0) = anchor)
    close, anchors = [], []
    for i, periodic in enumerate(dae.periodic):
        if not periodic:
            anchors.append(xs[0][i] - (anchor if i == iphi else 0.0))
        elif not (phi_anchor == "mean" and i == iphi):
            close.append(xs[0][i] - x_end[i])
    if phi_anchor == "mean" and iphi is not None:
        # phi is periodic only up to a constant (it enters nothing but Qdot): instead of
        # its periodicity, fix its cycle mean (collocation quadrature of the interpolant)
        mean = 0
        for k in range(K):
            mean = mean + h * scheme.B[0] * xs[k][iphi]
            for j in range(d):
                mean = mean + h * scheme.B[j + 1] * X[k][j][iphi]
        anchors.append(mean - anchor)
    w = ca.vertcat(*xs, *[v for row in X for v in row], *[v for row in Z for v in row])
    g = ca.vertcat(*eqs, *close, *anchors)
    return w, g, U, anchor


def collocation_orbit(model, gait, intervals: int = DEFAULT_INTERVALS, degree: int = 3,
                      phi_start: float = 0.0, phi_mean: float = 0.0, guess=None,
                      max_iter: int = 30, tol: float = 1e-10) -> OrbitResult:
    """Periodic orbit of any swimmer model by periodic Radau collocation + Newton.

    Parameters
    ----------
    model : ExternalSwimmer or InternalSwimmer
    gait : Gait
    intervals, degree : int
        K uniform intervals per period, Radau degree d.
    phi_start : float
        Value of phi at the start of the cycle when phi drifts (internal swimmer).
    phi_mean : float
        Cycle mean of phi for the external torque drive.
    guess : OrbitResult, optional
        Warm start (e.g. a coarser orbit); default zero tail, zero velocities.
    max_iter, tol : Newton controls.

    Raises
    ------
    SolverError
        If Newton does not converge (status and residual in the message).
    """
    t_start = time.perf_counter()
    for name, v in (("intervals", intervals), ("degree", degree)):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise ValueError(f"{name} must be a positive integer, got {v!r}")
    K, d = int(intervals), int(degree)
    scheme = CollocationScheme(d, "radau")
    dae = model.dae
    phi_anchor = "mean" if ("phi" in dae.x_names and dae.periodic[dae.x_names.index("phi")]) else "start"
    cache = model.__dict__.setdefault("_colloc_cache", {})
    key = (K, d)
    if key not in cache:
        w, g, U, anchor = _build(dae, scheme, K, phi_anchor)
        G = ca.Function("G", [w, ca.vertcat(ca.vec(U), anchor)], [g])
        rf = ca.rootfinder("rf", "newton", G, {"abstol": tol, "max_iter": max_iter, "error_on_fail": False})
        cache[key] = (rf, G, w.numel())
    rf, G, nw = cache[key]
    tk = np.arange(K) / K
    t_st = (tk[:, None] + scheme.tau[None, 1:] / K).ravel()
    u = model.inputs(gait, t_st)
    p = np.concatenate([u.ravel(order="F"), [phi_start if phi_anchor == "start" else phi_mean]])
    w0 = np.zeros(nw)
    if guess is not None:
        w0 = _guess_from(guess, dae, scheme, K)
    else:
        start = _quasi_static_guess(model, gait, scheme, K, 0.0 if phi_anchor == "start" else phi_mean)
        if start is not None:
            w0 = start
    sol = np.array(rf(w0, p)).ravel()
    res = float(np.max(np.abs(np.array(G(sol, p)))))
    stats = rf.stats()
    if not np.all(np.isfinite(sol)) or res > max(1e3 * tol, 1e-7):
        raise SolverError(f"periodic collocation did not converge: residual {res:.3g} after "
                          f"{stats.get('iter_count', '?')} Newton iterations",
                          status=str(stats.get("return_status") or "failed"), stats=stats)
    nx, nz = dae.nx, dae.nz
    xs = sol[: K * nx].reshape(K, nx).T
    Xst = sol[K * nx : K * nx + K * d * nx].reshape(K * d, nx).T
    Zst = sol[K * nx + K * d * nx :].reshape(K * d, nz).T
    # samples: interval starts (x) with z from the algebraic solution; plus the stage grid
    x_end = Xst[:, d - 1 :: d]  # Radau: last stage = interval end
    t = np.concatenate([[0.0], tk + 1.0 / K])
    x = np.hstack([xs[:, :1], x_end])
    uu = model.inputs(gait, t)
    z = dae.algebraic_solution()(x, uu)
    outputs = dae.evaluate_outputs(x, z, uu)
    traj = Trajectory(t=t, x=x, z=z, u=uu, outputs=outputs, x_names=dae.x_names, z_names=dae.z_names,
                      u_names=dae.u_names)
    iQ = [dae.x_names.index("Qx"), dae.x_names.index("Qy")]
    dQ = x[iQ, -1] - x[iQ, 0]
    dphi = float(x[dae.x_names.index("phi"), -1] - x[dae.x_names.index("phi"), 0]) if "phi" in dae.x_names else 0.0
    torque = outputs["torque"]
    stage_out = dae.evaluate_outputs(Xst, Zst, u)
    return OrbitResult(
        dQ=dQ, dphi=dphi, trajectory=traj, torque=torque,
        torque_max=float(max(np.max(np.abs(torque)), np.max(np.abs(stage_out["torque"])))),
        method="collocation", discretisation={"nodes": model.nodes, "intervals": K, "degree": d, "scheme": "radau"},
        residual=res, convergence={"newton_iterations": int(stats.get("iter_count", -1))},
        model=model.describe(), basis=model.basis, wall_s=time.perf_counter() - t_start,
    )


def _guess_from(orbit: OrbitResult, dae, scheme: CollocationScheme, K: int) -> np.ndarray:
    """Interpolate a previous orbit onto this collocation grid, matching variables by name.

    Works across drives (e.g. an angle-drive orbit as the guess of a torque-drive
    solve): a variable the previous orbit lacks is started at zero.
    """
    tr = orbit.trajectory
    tk = np.arange(K) / K
    t_st = (tk[:, None] + scheme.tau[None, 1:] / K).ravel()

    def rows(names, tt):
        out = np.zeros((len(names), tt.size))
        for i, name in enumerate(names):
            try:
                v = np.asarray(tr[name], dtype=float)
            except KeyError:  # not a variable of the previous orbit's drive: start at zero
                continue
            if v.ndim == 1:
                out[i] = np.interp(tt, tr.t, v)
        return out

    xs = rows(dae.x_names, tk)
    Xst = rows(dae.x_names, t_st)
    Zst = rows(dae.z_names, t_st)
    return np.concatenate([xs.T.ravel(), Xst.T.ravel(), Zst.T.ravel()])


def _quasi_static_guess(model, gait, scheme: CollocationScheme, K: int, anchor: float) -> np.ndarray | None:
    """Start for torque drives: the quasi-static (eps -> 0) angle, by RK4 on a fine grid.

    With the tail in quasi-static equilibrium (:meth:`SwimmerModel.quasi_static`)
    the balances give the angle rate as a function of the angle and the torque;
    integrating it over one period (mean fixed by ``anchor``) gives the
    leading-order angle the Newton iteration starts from.  Returns None when the
    drive has no periodic angle state.
    """
    dae = model.dae
    name = "alpha" if "alpha" in dae.x_names else ("phi" if "phi" in dae.x_names and
                                                     dae.periodic[dae.x_names.index("phi")] else None)
    if name is None or model.drive != "torque":
        return None
    ia, rate = dae.x_names.index(name), name + "dot"
    iz = dae.z_names.index(rate)
    qs = model.quasi_static()
    n = 2 * K * scheme.degree
    t = np.arange(n + 1) / n
    h = 1.0 / n

    def f(tt, a):
        x = np.zeros(dae.nx)
        x[ia] = a
        return float(qs(x, model.inputs(gait, np.array([tt]))[:, 0])[1][iz])

    a = np.zeros(n + 1)
    for k in range(n):
        k1 = f(t[k], a[k])
        k2 = f(t[k] + h / 2, a[k] + h / 2 * k1)
        k3 = f(t[k] + h / 2, a[k] + h / 2 * k2)
        k4 = f(t[k] + h, a[k] + h * k3)
        a[k + 1] = a[k] + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    a += anchor - np.mean(a[:-1])
    limit = getattr(model, "angle_limit", None)
    if limit is not None and np.max(np.abs(a)) >= limit:
        raise ValueError(f"{name} must stay in |{name}| < {limit:.4g}; at leading order (quasi-static tail) this torque "
                         f"drives it to |{name}| = {np.max(np.abs(a)):.4g}: lower the torque")
    tk = np.arange(K) / K
    t_st = (tk[:, None] + scheme.tau[None, 1:] / K).ravel()
    xs = np.zeros((dae.nx, K))
    Xst = np.zeros((dae.nx, K * scheme.degree))
    xs[ia] = np.interp(tk, t, a)
    Xst[ia] = np.interp(t_st, t, a)
    U = model.inputs(gait, t_st)
    C, Zst = (np.array(v, dtype=float) for v in qs.map(t_st.size)(Xst, U))
    Xst[: model.nodes] = C
    xs[: model.nodes] = np.array(qs.map(K)(xs, model.inputs(gait, tk))[0], dtype=float)
    return np.concatenate([xs.T.ravel(), Xst.T.ravel(), Zst.T.ravel()])
