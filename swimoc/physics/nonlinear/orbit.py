"""Periodic orbits of the nonlinear swimmers: mapped collocation, continuation, error estimate.

The equations are exactly those of :func:`swimoc.solvers.orbit_collocation.collocation_orbit`
(Radau IIA collocation on K uniform intervals of one period, periodicity of
the periodic states, anchors ``Q(0) = 0`` and ``phi(0) = phi_start`` or the
cycle mean of phi), built from the same pieces
(:class:`~swimoc.solvers.collocation.CollocationScheme`,
:func:`~swimoc.solvers.collocation.collocation_residuals`) and returning the
same :class:`~swimoc.solvers.result.OrbitResult`.  What differs is how the
Newton system is built: the per-interval equations are one CasADi Function
mapped over the K intervals instead of being inlined K times as SX, so
building the solver costs one interval's Jacobian and not K of them (the
tangent-angle model is ~20x larger per evaluation than the linear one, and
inlining made building dominate: 4 s vs 0.3 s of Newton at N = 8, K = 32).
``tests/test_nonlinear_model.py`` (``test_mapped_orbit_equals_the_generic_collocation_orbit_and_time_stepping``)
checks that both give the same orbit.

On top of it, :func:`nonlinear_orbit` adds

* continuation in the drive amplitude when Newton does not converge from
  the straight-tail start (large amplitude or Machin number), and
* an a-posteriori error estimate: the same orbit at a coarser resolution
  (fewer modes and intervals); the difference bounds the coarse error and,
  with the spectral convergence in s and the order-(2d-1) convergence in t,
  over-estimates the fine one.
"""

from __future__ import annotations

import dataclasses
import time

import casadi as ca
import numpy as np

from swimoc.solvers.collocation import CollocationScheme, collocation_residuals
from swimoc.solvers.result import OrbitResult, SolverError, Trajectory

__all__ = ["mapped_collocation_orbit", "nonlinear_orbit", "ScaledGait", "check_mesh"]


class ScaledGait:
    """``s * gait`` (angle or torque), for continuation in the drive amplitude."""

    def __init__(self, gait, scale: float) -> None:
        self.gait, self.scale = gait, float(scale)

    def __call__(self, t, derivative: int = 0):
        """Values (or derivatives) at ``t``."""
        return self.scale * np.asarray(self.gait(t, derivative), dtype=float)

    def mean(self) -> float:
        """Cycle mean (``scale`` times the gait's own, closed form where it has one)."""
        if hasattr(self.gait, "mean"):
            return self.scale * float(self.gait.mean())
        return float(np.mean(self(np.arange(8192) / 8192.0)))

    def spec(self) -> str:
        """Spec string of the scaled gait (for records)."""
        inner = self.gait.spec() if hasattr(self.gait, "spec") else repr(self.gait)
        return f"{self.scale!r}*({inner})"


def _solver(model, scheme: CollocationScheme, K: int, phi_anchor: str, tol: float, max_iter: int):
    dae = model.dae
    d, nx, nz, nu = scheme.degree, dae.nx, dae.nz, dae.nu
    f = dae.functions()
    x0 = ca.SX.sym("x0", nx)
    Xs = ca.SX.sym("X", nx, d)
    Zs = ca.SX.sym("Z", nz, d)
    Us = ca.SX.sym("U", nu, d)
    hs = ca.SX.sym("h")  # the interval's length: a parameter, so one solver serves every mesh of K intervals
    res, x_end = collocation_residuals(f["ode"], f["alg"], scheme, hs, x0, [Xs[:, j] for j in range(d)],
                                       [Zs[:, j] for j in range(d)], [Us[:, j] for j in range(d)])
    F = ca.Function("interval", [x0, Xs, Zs, Us, hs], [ca.vertcat(*res), x_end])
    FK = F.map(K, "serial")
    xs = ca.MX.sym("xs", nx, K)
    X = ca.MX.sym("Xall", nx, d * K)
    Z = ca.MX.sym("Zall", nz, d * K)
    U = ca.MX.sym("Uall", nu, d * K)
    anchor = ca.MX.sym("anchor")
    H = ca.MX.sym("H", 1, K)
    R, XE = FK(xs, X, Z, U, H)
    iphi = dae.x_names.index("phi") if "phi" in dae.x_names else None
    eqs = [ca.vec(R)]
    if K > 1:
        eqs.append(ca.vec(xs[:, 1:] - XE[:, :-1]))
    for i, periodic in enumerate(dae.periodic):
        if not periodic:
            eqs.append(xs[i, 0] - (anchor if i == iphi else 0.0))
        elif not (phi_anchor == "mean" and i == iphi):
            eqs.append(xs[i, 0] - XE[i, K - 1])
    if phi_anchor == "mean" and iphi is not None:
        B = np.asarray(scheme.B, dtype=float)
        wst = ca.vec(ca.mtimes(ca.DM(B[1:]).reshape((d, 1)), H))  # stage weights h_k B_j, interval-major
        mean = B[0] * ca.sum2(H * xs[iphi, :]) + ca.mtimes(X[iphi, :], wst)
        eqs.append(mean - anchor)
    w = ca.vertcat(ca.vec(xs), ca.vec(X), ca.vec(Z))
    G = ca.Function("G", [w, ca.vertcat(ca.vec(U), anchor, ca.vec(H))], [ca.vertcat(*eqs)])
    rf = ca.rootfinder("rf_mapped", "newton", G, {"abstol": tol, "max_iter": max_iter, "error_on_fail": False})
    return rf, G, w.numel()


def _unpack(sol: np.ndarray, nx: int, nz: int, K: int, d: int):
    xs = sol[: K * nx].reshape(K, nx).T
    X = sol[K * nx : K * nx + K * d * nx].reshape(K * d, nx).T
    Z = sol[K * nx + K * d * nx :].reshape(K * d, nz).T
    return xs, X, Z


def _pack(xs: np.ndarray, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
    return np.concatenate([xs.T.ravel(), X.T.ravel(), Z.T.ravel()])


def _guess_from_orbit(orbit: OrbitResult, dae, scheme: CollocationScheme, K: int,
                      edges: np.ndarray | None = None) -> np.ndarray:
    """Interpolate a previous orbit (any resolution, same variable names) onto this grid."""
    tr = orbit.trajectory
    edges = np.arange(K + 1) / K if edges is None else edges
    tk, hk = edges[:-1], np.diff(edges)
    t_st = (tk[:, None] + scheme.tau[None, 1:] * hk[:, None]).ravel()

    def rows(names, tt):
        out = np.zeros((len(names), tt.size))
        for i, name in enumerate(names):
            try:
                v = np.asarray(tr[name], dtype=float)
            except KeyError:
                continue
            if v.ndim == 1:
                out[i] = np.interp(tt, tr.t, v)
        return out

    return _pack(rows(dae.x_names, tk), rows(dae.x_names, t_st), rows(dae.z_names, t_st))


def _start(model, gait, scheme, K, phi_anchor, phi_mean, nw) -> np.ndarray:
    """Straight tail at rest; for torque drives the quasi-static (eps -> 0) angle of the generic solver."""
    if model.drive == "torque":
        try:  # the generic solver's start (same unknown layout)
            from swimoc.solvers.orbit_collocation import _quasi_static_guess
        except ImportError:  # pragma: no cover - renamed upstream
            _quasi_static_guess = None
        if _quasi_static_guess is not None:
            w0 = _quasi_static_guess(model, gait, scheme, K, 0.0 if phi_anchor == "start" else phi_mean)
            if w0 is not None and np.size(w0) == nw:
                return np.asarray(w0, dtype=float)
    w0 = np.zeros(nw)
    if phi_anchor == "mean":
        dae = model.dae
        xs0, X0, Z0 = _unpack(w0, dae.nx, dae.nz, K, scheme.degree)
        xs0[dae.x_names.index("phi")] = phi_mean
        X0[dae.x_names.index("phi")] = phi_mean
        w0 = _pack(xs0, X0, Z0)
    return w0


def check_mesh(mesh) -> np.ndarray:
    """Validated interval edges ``0 = t_0 < t_1 < ... < t_K = 1`` (ValueError naming ``mesh``)."""
    e = np.asarray(mesh, dtype=float).ravel()
    if e.size < 3 or not np.all(np.isfinite(e)) or e[0] != 0.0 or e[-1] != 1.0 or np.any(np.diff(e) <= 0):
        raise ValueError("mesh must be increasing interval edges from 0 to 1 (at least 2 intervals)")
    return e


def mapped_collocation_orbit(model, gait, intervals: int | None = None, degree: int = 3, phi_start: float = 0.0,
                             phi_mean: float = 0.0, guess: OrbitResult | np.ndarray | None = None,
                             max_iter: int = 40, tol: float = 1e-10, mesh=None, floquet: bool = False) -> OrbitResult:
    """Periodic orbit by periodic Radau collocation + Newton, with the equations mapped over intervals.

    Same problem, arguments and result as
    :func:`swimoc.solvers.orbit_collocation.collocation_orbit` (see module
    docs); ``guess`` may also be the raw unknown vector of a previous solve
    at the same resolution (``result.convergence['unknowns']`` is not stored:
    pass the OrbitResult).  ``intervals`` defaults to ``model.default_intervals``.

    ``mesh`` (optional) gives the interval edges instead of ``intervals``
    uniform ones (:func:`check_mesh`).  The inputs are then sampled just
    inside each interval (the last Radau stage, at the interval's right end,
    takes the left limit), so a piecewise-constant torque whose jumps lie on
    mesh edges is collocated exactly (full order, no smeared switch).
    ``floquet``: also the Floquet multipliers of the collocation map
    (:func:`swimoc.solvers.floquet.floquet_collocation`) and ``stable``.
    ``convergence['work']`` is the Radau quadrature of the drive's power
    over the cycle (the actuation work ``int tau~ * rate dt``).

    Raises
    ------
    SolverError
        If Newton does not converge (residual and iterations in the message).
    """
    t_start = time.perf_counter()
    edges = None if mesh is None else check_mesh(mesh)
    if edges is not None:
        intervals = edges.size - 1
    K = int(getattr(model, "default_intervals", 32) if intervals is None else intervals)
    for name, v in (("intervals", K), ("degree", degree)):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise ValueError(f"{name} must be a positive integer, got {v!r}")
    d = int(degree)
    scheme = CollocationScheme(d, "radau")
    dae = model.dae
    model.check_gait(gait)
    phi_anchor = "mean" if ("phi" in dae.x_names and dae.periodic[dae.x_names.index("phi")]) else "start"
    cache = model.__dict__.setdefault("_mapped_cache", {})
    key = (K, d, tol, max_iter)
    if key not in cache:
        cache[key] = _solver(model, scheme, K, phi_anchor, tol, max_iter)
    rf, G, nw = cache[key]
    if edges is None:
        tk, hk = np.arange(K) / K, np.full(K, 1.0 / K)
        t_st = (tk[:, None] + scheme.tau[None, 1:] / K).ravel()
        t_in = t_st
    else:
        tk, hk = edges[:-1], np.diff(edges)
        t_st = (tk[:, None] + scheme.tau[None, 1:] * hk[:, None]).ravel()
        t_in = (tk[:, None] + np.minimum(scheme.tau[None, 1:], 1.0 - 1e-9) * hk[:, None]).ravel()
    u = model.inputs(gait, t_in)
    p = np.concatenate([u.ravel(order="F"), [phi_start if phi_anchor == "start" else phi_mean], hk])
    if guess is None:
        w0 = _start(model, gait, scheme, K, phi_anchor, phi_mean, nw)
    elif isinstance(guess, OrbitResult):
        w0 = _guess_from_orbit(guess, dae, scheme, K, edges)
    else:
        w0 = np.asarray(guess, dtype=float)
    sol = np.array(rf(w0, p)).ravel()
    res = float(np.max(np.abs(np.array(G(sol, p))))) if np.all(np.isfinite(sol)) else float("inf")
    stats = rf.stats()
    if not np.isfinite(res) or res > max(1e3 * tol, 1e-7):
        raise SolverError(f"periodic collocation (mapped) did not converge: residual {res:.3g} after "
                          f"{stats.get('iter_count', '?')} Newton iterations",
                          status=str(stats.get("return_status") or "failed"), stats=stats)
    nx, nz = dae.nx, dae.nz
    xs, Xst, Zst = _unpack(sol, nx, nz, K, d)
    x_end = Xst[:, d - 1 :: d]
    t = np.concatenate([[0.0], tk + hk])
    x = np.hstack([xs[:, :1], x_end])
    uu = model.inputs(gait, t if edges is None else np.concatenate([[0.0], tk + hk * (1.0 - 1e-9)]))
    z = dae.algebraic_solution()(x, uu)
    outputs = dae.evaluate_outputs(x, z, uu)
    traj = Trajectory(t=t, x=x, z=z, u=uu, outputs=outputs, x_names=dae.x_names, z_names=dae.z_names,
                      u_names=dae.u_names)
    iQ = [dae.x_names.index("Qx"), dae.x_names.index("Qy")]
    dQ = x[iQ, -1] - x[iQ, 0]
    dphi = float(x[dae.x_names.index("phi"), -1] - x[dae.x_names.index("phi"), 0]) if "phi" in dae.x_names else 0.0
    torque = outputs["torque"]
    stage_out = dae.evaluate_outputs(Xst, Zst, u)
    conv = {"newton_iterations": int(stats.get("iter_count", -1))}
    if "power" in stage_out:
        wst = (hk[:, None] * np.asarray(scheme.B, dtype=float)[None, 1:]).ravel()
        conv["work"] = float(np.dot(wst, np.asarray(stage_out["power"], dtype=float).ravel()))
    fl = {}
    if floquet:
        from swimoc.solvers.floquet import floquet_collocation

        mult, neutral, stable = floquet_collocation(model, scheme, xs, Xst, Zst, u, h=hk)
        fl = {"floquet_multipliers": mult, "neutral": neutral, "stable": stable}
    result = OrbitResult(
        dQ=dQ, dphi=dphi, trajectory=traj, torque=torque,
        torque_max=float(max(np.max(np.abs(torque)), np.max(np.abs(stage_out["torque"])))),
        method="collocation", discretisation={"modes": model.modes, "nodes": model.modes, "n_quad": model.basis.n_quad, "intervals": K,
                                              "degree": d, "scheme": "radau",
                                              **({} if edges is None else {"mesh": "given edges"})},
        residual=res, convergence=conv,
        model=model.describe(), basis=model.basis, wall_s=time.perf_counter() - t_start, **fl,
    )
    model.check_orbit(result)
    return result


def _continued(model, gait, intervals, degree, kw, steps: int, guess=None, mesh=None) -> OrbitResult:
    """Newton from ``guess`` (default the straight tail), else continuation in the drive amplitude
    (``steps`` stages, doubled on failure)."""
    try:
        return mapped_collocation_orbit(model, gait, intervals, degree, guess=guess, mesh=mesh, **kw)
    except SolverError as first:
        error = first
    for n in (steps, 2 * steps, 4 * steps):
        guess, ok = None, True
        for s in np.arange(1, n + 1) / n:
            g = gait if s == 1.0 else ScaledGait(gait, s)
            try:
                guess = mapped_collocation_orbit(model, g, intervals, degree, guess=guess, mesh=mesh, **kw)
            except SolverError as e:
                error, ok = e, False
                break
        if ok:
            return dataclasses.replace(guess, convergence={**guess.convergence, "continuation_steps": int(n)})
    raise SolverError(f"nonlinear orbit: Newton failed even with continuation in the amplitude ({error.message})",
                      status=error.status, stats=error.stats)


def coarse_companion(model, modes: int | None = None):
    """The same swimmer with fewer modes (``max(2, N - 2)`` by default), cached on ``model``."""
    n = max(2, model.modes - 2) if modes is None else int(modes)
    cache = model.__dict__.setdefault("_companions", {})
    if n not in cache:
        extra = model.basis.n_quad - model.modes
        cache[n] = type(model)(model.params, model.drive, modes=n, n_quad=n + extra)
    return cache[n]


def nonlinear_orbit(model, gait, intervals: int | None = None, degree: int = 3, *, phi_start: float = 0.0,
                    phi_mean: float = 0.0, estimate_error: bool = True, continuation_steps: int = 4,
                    guess: OrbitResult | None = None, mesh=None, floquet: bool = False) -> OrbitResult:
    """Periodic orbit of a nonlinear swimmer with continuation and an a-posteriori error estimate.

    Parameters
    ----------
    model : NonlinearExternalSwimmer or NonlinearInternalSwimmer
    gait : Gait
    intervals, degree : int
        Radau collocation intervals (default ``model.default_intervals``) and degree.
    phi_start, phi_mean : float
        Anchors as in :func:`swimoc.solvers.periodic_orbit`.
    estimate_error : bool
        Also solve at the coarser resolution (N - 2 modes, ``K/2`` intervals: a nested grid)
        and record ``convergence['error_estimate']`` =
        ``max(|dQ - dQ_c|, |dphi - dphi_c|) / max(|dQ|, |dphi|, 1e-14)`` (relative,
        of the coarse solution, so conservative for the returned one), and the
        absolute ``dQ``/``dphi`` differences.  When the OrbitResult type has an
        ``error_estimate`` field it is set too.
    continuation_steps : int
        Amplitude-continuation stages used if Newton fails from the start.
    guess : OrbitResult, optional
        Start of the first Newton solve (e.g. the orbit at a neighbouring eps);
        variables are matched by name, missing ones start at zero.
    mesh : array, optional
        Interval edges (see :func:`mapped_collocation_orbit`); the coarse
        solve of the error estimate keeps every second edge and the last one
        (put jumps of the input on even-numbered edges to keep them on both).
    floquet : bool
        Floquet multipliers of the returned (fine) orbit.

    Raises
    ------
    SolverError
        If Newton fails even with continuation.
    """
    kw = {"phi_start": phi_start, "phi_mean": phi_mean}
    t0 = time.perf_counter()
    fine = _continued(model, gait, intervals, degree, {**kw, "floquet": floquet}, continuation_steps, guess, mesh)
    if not estimate_error:
        return fine
    K = fine.discretisation["intervals"]
    coarse_model = coarse_companion(model)
    Kc = max(4, K // 2)  # nested grid: keeps the kinks of piecewise-linear inputs on interval ends
    mesh_c = None
    if mesh is not None:
        e = check_mesh(mesh)
        mesh_c = np.unique(np.concatenate([e[::2], [1.0]]))
        Kc = mesh_c.size - 1
    try:
        coarse = mapped_collocation_orbit(coarse_model, gait, Kc, degree, guess=fine, mesh=mesh_c, **kw)
    except SolverError:
        coarse = _continued(coarse_model, gait, Kc, degree, kw, continuation_steps, mesh=mesh_c)
    dq_err = float(np.max(np.abs(fine.dQ - coarse.dQ)))
    dphi_err = abs(fine.dphi - coarse.dphi)
    scale = max(float(np.max(np.abs(fine.dQ))), abs(fine.dphi), 1e-14)
    rel = max(dq_err, dphi_err) / scale
    conv = {**fine.convergence, "error_estimate": rel, "dQ_error": dq_err, "dphi_error": dphi_err,
            "error_reference": {"modes": coarse_model.modes, "intervals": Kc}}
    changes = {"convergence": conv, "wall_s": time.perf_counter() - t0}
    if "error_estimate" in {f.name for f in dataclasses.fields(OrbitResult)}:
        changes["error_estimate"] = rel
    return dataclasses.replace(fine, **changes)
