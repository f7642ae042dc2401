"""Periodic orbit by collocation in time with periodicity, solved by Newton.

The generic periodic-regime solver (any swimmer, linear or not): Radau IIA
collocation on K uniform intervals of one period, all stage values unknown,
closed by

* periodicity of the periodic states (tail modes, and angles that are
  periodic states), ``x_p(1) = x_p(0)``;
* anchors for the drift states: ``Q(0) = 0``, and ``phi(0) = phi_start``
  for a cargo angle that drifts (internal swimmer), or the cycle mean of phi
  for the external torque drive (phi periodic but defined up to a constant).

The resulting square sparse system is solved by Newton's method, condensed
interval by interval (:mod:`swimoc.solvers.periodic_newton`: cost linear in
K, the Floquet monodromy comes with it) or, with :data:`NEWTON` = 'casadi'
(and for the external torque drive's mean anchor), by CasADi's rootfinder on
the whole system; for the external swimmer it is linear in the unknowns except
for Q and u^x, and Newton converges in two iterations.  There is no transient
to wait out.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from swimoc.solvers.accuracy import DEFAULT_RTOL, ROUNDOFF, check_rtol, needed_by_order, not_converged_message, verdict
from swimoc.solvers.collocation import CollocationScheme, collocation_residuals, dae_callables  # noqa: F401
from swimoc.solvers.floquet import floquet_collocation, floquet_from_monodromy
from swimoc.solvers.parametric_outputs import parametric_outputs
from swimoc.solvers.result import OrbitResult, SolverError, Trajectory

__all__ = ["collocation_orbit", "DEFAULT_INTERVALS", "MAX_INTERVALS"]

#: Default (with intervals='auto': starting) collocation intervals per period.
DEFAULT_INTERVALS = 64
#: Default cap of the adaptive number of intervals.
MAX_INTERVALS = 512
#: Sparse linear solver of the Newton iteration (CasADi's sparse QR: several times faster than
#: 'csparse' on these banded periodic systems, see benchmarks/run.py internal.orbit_ms_per_gait).
LINEAR_SOLVER = "qr"
#: Newton of the periodic equations: 'condensed' (:mod:`swimoc.solvers.periodic_newton`: the stage unknowns
#: eliminated per interval in numpy, cost linear in K; used with the 'start' anchor) or 'casadi' (CasADi's
#: rootfinder on the whole sparse system, :data:`LINEAR_SOLVER`).  Both solve the same equations.
NEWTON = "condensed"


#: Compiled collocation systems shared by all parameter values: (class, drive, modes, K, d, anchor) -> entry.
_SHARED: dict = {}


def _build(dae, scheme: CollocationScheme, K: int, phi_anchor: str, psym=None):
    d = scheme.degree
    ode, alg = dae_callables(dae, psym)
    f = {"ode": ode, "alg": alg}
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


def _solve_level(model, gait, K: int, d: int, scheme: CollocationScheme, phi_anchor: str, anchor: float,
                 w0: np.ndarray | None, max_iter: int, tol: float, monodromy: bool = True) -> dict:
    """One Newton solve of the periodic collocation equations on K intervals.

    ``monodromy=False``: the level's Floquet monodromy is not wanted (the condensed Newton then
    skips the Jacobians at the solution; the result has no ``monodromy`` entry).
    """
    dae = model.dae
    par = model.parametric_dae()
    if par is not None:  # one build for every parameter value
        cache, key = _SHARED, (type(model), model.drive, model.modes, K, d, phi_anchor, tol, max_iter)
        pdae, psym = par
    else:
        cache, key = model.__dict__.setdefault("_colloc_cache", {}), (K, d, tol, max_iter)
        pdae, psym = dae, None
    if NEWTON == "condensed" and phi_anchor == "start":
        return _solve_condensed(model, gait, K, scheme, anchor, w0, max_iter, tol, cache, key, pdae, psym,
                                monodromy)
    if key not in cache:
        w, g, U, anc = _build(pdae, scheme, K, phi_anchor, psym)
        pin = ca.vertcat(ca.vec(U), anc) if psym is None else ca.vertcat(ca.vec(U), anc, psym)
        G = ca.Function("G", [w, pin], [g])
        rf = ca.rootfinder("rf", "newton", G, {"abstol": tol, "max_iter": max_iter, "error_on_fail": False,
                                               "linear_solver": LINEAR_SOLVER})
        cache[key] = (rf, G, w.numel())
    rf, G, nw = cache[key]
    tk = np.arange(K) / K
    t_st = (tk[:, None] + scheme.tau[None, 1:] / K).ravel()
    u = model.inputs(gait, t_st)
    p = np.concatenate([u.ravel(order="F"), [anchor]] + ([] if psym is None else [model.param_values()]))
    if w0 is None:
        w0 = np.zeros(nw)
    sol = np.array(rf(w0, p)).ravel()
    res = float(np.max(np.abs(np.array(G(sol, p)))))
    stats = rf.stats()
    if not np.all(np.isfinite(sol)) or res > max(1e3 * tol, 1e-7):
        raise SolverError(f"periodic collocation did not converge at intervals={K}: residual {res:.3g} after "
                          f"{stats.get('iter_count', '?')} Newton iterations",
                          status=str(stats.get("return_status") or "failed"), stats=stats)
    nx, nz = dae.nx, dae.nz
    xs = sol[: K * nx].reshape(K, nx).T
    Xst = sol[K * nx: K * nx + K * d * nx].reshape(K * d, nx).T
    Zst = sol[K * nx + K * d * nx:].reshape(K * d, nz).T
    x_end = Xst[:, d - 1:: d]  # Radau: last stage = interval end
    iQ = [dae.x_names.index("Qx"), dae.x_names.index("Qy")]
    dQ = x_end[iQ, -1] - xs[iQ, 0]
    dphi = float(x_end[dae.x_names.index("phi"), -1] - xs[dae.x_names.index("phi"), 0]) \
        if "phi" in dae.x_names else 0.0
    return {"K": K, "xs": xs, "Xst": Xst, "Zst": Zst, "u": u, "t_st": t_st, "tk": tk, "dQ": dQ, "dphi": dphi,
            "res": res, "iters": int(stats.get("iter_count", -1))}


def _solve_condensed(model, gait, K: int, scheme: CollocationScheme, anchor: float, w0, max_iter: int, tol: float,
                     cache: dict, key: tuple, pdae, psym, monodromy: bool = True) -> dict:
    """:func:`_solve_level` by :class:`~swimoc.solvers.periodic_newton.CondensedNewton` (same equations)."""
    from swimoc.solvers.periodic_newton import CondensedNewton, NewtonFailure

    dae = model.dae
    d, nx, nz = scheme.degree, dae.nx, dae.nz
    ckey = key + ("condensed",)
    if ckey not in cache:
        cache[ckey] = CondensedNewton(pdae, psym, scheme, K)
    solver = cache[ckey]
    tk = np.arange(K) / K
    t_st = (tk[:, None] + scheme.tau[None, 1:] / K).ravel()
    u = model.inputs(gait, t_st)
    w0_given = w0  # a cold start (zeros) gets the algebraic projection after its first step
    w0 = np.zeros(K * nx + K * d * (nx + nz)) if w0 is None else np.asarray(w0, dtype=float)
    xs0 = w0[: K * nx].reshape(K, nx).T
    X0 = w0[K * nx: K * nx + K * d * nx].reshape(K * d, nx).T
    Z0 = w0[K * nx + K * d * nx:].reshape(K * d, nz).T
    targets = np.zeros(nx)
    if "phi" in dae.x_names:
        targets[dae.x_names.index("phi")] = anchor
    try:
        sol = solver.solve(xs0, X0, Z0, u, None if psym is None else model.param_values(), targets, tol, max_iter,
                           project=_algebraic(model) if w0_given is None else None, monodromy=monodromy)
    except NewtonFailure as exc:
        raise SolverError(f"periodic collocation did not converge at intervals={K}: residual {exc.res:.3g} after "
                          f"{exc.iters} Newton iterations", status=exc.status,
                          stats={"iter_count": exc.iters, "return_status": exc.status}) from None
    xs, Xst, Zst = sol["xs"], sol["Xst"], sol["Zst"]
    x_end = Xst[:, d - 1:: d]
    iQ = [dae.x_names.index("Qx"), dae.x_names.index("Qy")]
    dQ = x_end[iQ, -1] - xs[iQ, 0]
    dphi = float(x_end[dae.x_names.index("phi"), -1] - xs[dae.x_names.index("phi"), 0]) \
        if "phi" in dae.x_names else 0.0
    out = {"K": K, "xs": xs, "Xst": Xst, "Zst": Zst, "u": u, "t_st": t_st, "tk": tk, "dQ": dQ, "dphi": dphi,
           "res": sol["res"], "iters": sol["iters"]}
    if sol["monodromy"] is not None:
        out["monodromy"] = sol["monodromy"]
    return out


def _outputs(model, x: np.ndarray, z: np.ndarray, u: np.ndarray) -> dict:
    """The model's outputs at sample columns: by the compiled parametric functions when the model has them."""
    po = parametric_outputs(model)
    if po is None:
        return model.dae.evaluate_outputs(x, z, u)
    return po.outputs(x, z, u, model.param_values())


def _algebraic(model):
    """``(x, u) -> z`` solving the algebraic equations (compiled parametric function when available)."""
    po = parametric_outputs(model)
    if po is None:
        return model.dae.algebraic_solution()
    p = model.param_values()
    return lambda x, u: po.algebraic(x, u, p)


def _w_from_level(lv: dict, scheme: CollocationScheme, K: int) -> np.ndarray:
    """Warm start on K intervals from a solved level: its collocation polynomials evaluated at the new points.

    The states on each old interval are the degree-d polynomial through the
    interval start and the d stages (the collocation solution itself), so the
    start's error is that of the coarse level, O(h^(d+1)), not O(h^2) of linear
    interpolation (a K = 32 solve from a K = 16 level then needs one Newton
    step fewer); the algebraic unknowns use the degree d-1 polynomial through
    the stages.  Drift states need no special care: every new point lies in an
    old interval of the same period.
    """
    Ko, d = lv["K"], scheme.degree
    key = (Ko, K, d, tuple(np.asarray(scheme.tau, dtype=float).tolist()))
    hit = _REFINE.get(key)
    if hit is None:  # the interpolation weights depend on the grids alone
        tau = np.asarray(scheme.tau, dtype=float)  # (d + 1,): 0 and the Radau points
        tk = np.arange(K) / K
        t_st = (tk[:, None] + tau[None, 1:] / K).ravel()
        t_all = np.concatenate([tk, t_st])
        cell = np.minimum((t_all * Ko).astype(int), Ko - 1)
        s = t_all * Ko - cell  # local time in the old interval, in [0, 1]
        wx, wz = _lagrange(tau, s), _lagrange(tau[1:], s)  # weights (npts, d + 1) and (npts, d)
        # as matrices from the old level's values (interval by interval) to the new points
        Wx = np.zeros((Ko, d + 1, t_all.size))
        Wz = np.zeros((Ko, d, t_all.size))
        pts = np.arange(t_all.size)
        Wx[cell, :, pts] = wx
        Wz[cell, :, pts] = wz
        hit = (Wx.reshape(Ko * (d + 1), -1), Wz.reshape(Ko * d, -1)[:, K:])
        if len(_REFINE) >= 32:
            _REFINE.pop(next(iter(_REFINE)))
        _REFINE[key] = hit
    Wx, Wz = hit
    nx = lv["xs"].shape[0]
    xx = np.concatenate([lv["xs"][:, :, None], lv["Xst"].reshape(nx, Ko, d)], axis=2)  # (nx, Ko, d + 1)
    x_new = xx.reshape(nx, -1) @ Wx
    z_new = lv["Zst"] @ Wz  # (nz, Ko d): stage columns interval by interval
    xs, Xst = x_new[:, :K], x_new[:, K:]
    return np.concatenate([xs.T.ravel(), Xst.T.ravel(), z_new.T.ravel()])


_REFINE: dict = {}


def _lagrange(nodes: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Lagrange basis of ``nodes`` at the points ``s``: shape (len(s), len(nodes))."""
    w = np.ones((s.size, nodes.size))
    for j, nj in enumerate(nodes):
        for m, nm in enumerate(nodes):
            if m != j:
                w[:, j] *= (s - nm) / (nj - nm)
    return w


def _estimate(levels: list, d: int) -> tuple[float, float, float]:
    """``(e_dQ, e_dphi, order)``: Richardson estimate of the finest level's error from the last levels.

    The factor uses the order observed over three levels (within [1, 2d-1]) or,
    with two levels, the conservative ``d`` (Radau IIA reaches 2d-1 at the interval ends).
    """
    f, c = levels[-1], levels[-2]
    r = f["K"] / c["K"]
    ddq = float(np.linalg.norm(f["dQ"] - c["dQ"]))
    ddp = abs(f["dphi"] - c["dphi"])
    order = float(d)
    if len(levels) >= 3:
        b = levels[-3]
        prev = max(float(np.linalg.norm(c["dQ"] - b["dQ"])), abs(c["dphi"] - b["dphi"]))
        now = max(ddq, ddp)
        if prev > 0 and now > 0:
            order = float(np.clip(np.log(prev / now) / np.log(c["K"] / b["K"]), 1.0, 2 * d - 1))
    fac = r**order - 1.0
    return ddq / fac, ddp / fac, order


def collocation_orbit(model, gait, intervals: int | str = "auto", degree: int = 3,
                      phi_start: float = 0.0, phi_mean: float = 0.0, guess=None,
                      max_iter: int = 30, tol: float = 1e-10, *, rtol: float = DEFAULT_RTOL,
                      max_intervals: int = MAX_INTERVALS) -> OrbitResult:
    """Periodic orbit of any swimmer model by periodic Radau collocation + Newton.

    Parameters
    ----------
    model : ExternalSwimmer or InternalSwimmer
    gait : Gait
    intervals : int or 'auto'
        K uniform intervals per period, or 'auto': from ``model.default_intervals``,
        doubled until the error estimate meets ``rtol`` (at most ``max_intervals``).
    degree : int
        Radau degree d.
    phi_start : float
        Value of phi at the start of the cycle when phi drifts (internal swimmer).
    phi_mean : float
        Cycle mean of phi for the external torque drive.
    guess : OrbitResult, optional
        Warm start (e.g. a coarser orbit); default zero tail, zero velocities.
    max_iter, tol : Newton controls.
    rtol : float
        Relative tolerance on dQ and dphi of the error estimate.
    max_intervals : int
        Cap of the adaptive resolution.

    The error estimate compares the solution on K intervals with the one on
    K/2 (always solved, warm-starting the K solve) and, when refining, with the
    previous levels (Richardson extrapolation, see :func:`_estimate`).

    Raises
    ------
    SolverError
        If Newton does not converge (status and residual in the message).
    """
    t_start = time.perf_counter()
    auto = isinstance(intervals, str)
    if auto and intervals != "auto":
        raise ValueError(f"intervals must be a positive integer or 'auto', got {intervals!r}")
    if auto:
        intervals = getattr(model, "default_intervals", DEFAULT_INTERVALS)
    for name, v in (("intervals", intervals), ("degree", degree), ("max_intervals", max_intervals)):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise ValueError(f"{name} must be a positive integer, got {v!r}")
    if int(intervals) < 2:
        raise ValueError(f"intervals must be >= 2 (the error estimate compares with intervals/2), got {intervals!r}")
    rtol = check_rtol(rtol)
    K, d = int(intervals), int(degree)
    cap = max(int(max_intervals), K) if auto else K
    scheme = CollocationScheme(d, "radau")
    dae = model.dae
    phi_anchor = "mean" if ("phi" in dae.x_names and dae.periodic[dae.x_names.index("phi")]) else "start"
    anchor = phi_start if phi_anchor == "start" else phi_mean
    Kc = max(K // 2, 1)
    if guess is not None:
        w0 = _guess_from(guess, dae, scheme, Kc)
    else:
        w0 = _quasi_static_guess(model, gait, scheme, Kc, 0.0 if phi_anchor == "start" else phi_mean)
    # the coarse level serves the error estimate and the warm start; its monodromy is never wanted
    levels = [_solve_level(model, gait, Kc, d, scheme, phi_anchor, anchor, w0, max_iter, tol, monodromy=False)]
    while True:
        levels.append(_solve_level(model, gait, K, d, scheme, phi_anchor, anchor,
                                   _w_from_level(levels[-1], scheme, K), max_iter, tol))
        e_dq, e_dphi, order = _estimate(levels, d)
        lv = levels[-1]
        out_st = _outputs(model, lv["Xst"], lv["Zst"], lv["u"])
        qpeak = float(np.max(np.linalg.norm(out_st["Qdot"], axis=0)))
        ppeak = float(np.max(np.abs(out_st["phidot"]))) if "phidot" in out_st else 0.0
        ok, rel = verdict(e_dq, e_dphi, lv["dQ"], lv["dphi"], ROUNDOFF * (qpeak + ppeak), rtol)
        if ok or not auto or 2 * K > cap:
            break
        K *= 2
    status, message = "success", "converged"
    if not ok:
        need = needed_by_order(K, rel, rtol, order)
        status = "not_converged"
        message = not_converged_message("intervals", K, rel, rtol, need if need and need > K else 2 * K,
                                        f"Richardson estimate, observed order {order:.2g}")
    xs, Xst, Zst, u = lv["xs"], lv["Xst"], lv["Zst"], lv["u"]
    tk = lv["tk"]
    x_end = Xst[:, d - 1:: d]
    t = np.concatenate([[0.0], tk + 1.0 / K])
    x = np.hstack([xs[:, :1], x_end])
    uu = model.inputs(gait, t)
    z = _algebraic(model)(x, uu)
    outputs = _outputs(model, x, z, uu)
    traj = Trajectory(t=t, x=x, z=z, u=uu, outputs=outputs, x_names=dae.x_names, z_names=dae.z_names,
                      u_names=dae.u_names)
    torque = outputs["torque"]
    fl = floquet_from_monodromy(dae, lv["monodromy"]()) if "monodromy" in lv else \
        floquet_collocation(model, scheme, xs, Xst, Zst, u)
    return OrbitResult(
        dQ=lv["dQ"], dphi=lv["dphi"], trajectory=traj, torque=torque,
        torque_max=float(max(np.max(np.abs(torque)), np.max(np.abs(out_st["torque"])))),
        method="collocation",
        discretisation={"modes": model.modes, "nodes": model.modes, "intervals": K, "degree": d, "scheme": "radau"},
        residual=lv["res"], convergence={"newton_iterations": int(sum(v["iters"] for v in levels)),
                                         "newton_iterations_per_level": [v["iters"] for v in levels]},
        model=model.describe(), basis=model.basis, wall_s=time.perf_counter() - t_start,
        status=status, message=message,
        error_estimate=float(rel),
        error_detail={"dQ": e_dq, "dphi": e_dphi, "relative": rel, "tol": rtol, "order": order,
                        "method": "Richardson: intervals K against K/2 (and coarser levels)",
                        "history": [{"intervals": v["K"], "dQ": [float(q) for q in v["dQ"]], "dphi": float(v["dphi"])}
                                    for v in levels]},
        floquet_multipliers=fl[0], neutral=fl[1], stable=fl[2],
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
    Xst[: model.modes] = C
    xs[: model.modes] = np.array(qs.map(K)(xs, model.inputs(gait, tk))[0], dtype=float)
    return np.concatenate([xs.T.ravel(), Xst.T.ravel(), Zst.T.ravel()])
