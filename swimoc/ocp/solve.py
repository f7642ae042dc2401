"""Solve a :class:`~swimoc.ocp.problem.GaitOCP`: starts, IPOPT, refusal of trivial
points, mesh refinement on a failed re-simulation check, validation.

Globalisation
-------------
The NLP has several local optima (differing in the number of strokes per
period) and the zero gait is a stationary point that IPOPT reports as a
success.  ``start='auto'`` therefore runs every start of
the swimmer family's ``ocp_starts`` (:mod:`swimoc.registry`) for the problem (smoothed square
torques with 1-3 switch pairs, the best sinusoid, velocity-modulated gaits;
for the internal swimmer smoothed triangle angle waves) plus, if none of them
succeeds, an eps continuation (``eps/4 -> eps/2 -> eps`` from the first
start), and keeps the best non-trivial optimum.  A candidate whose objective
is below :data:`TRIVIAL_FRACTION` of the baseline's, or whose peak torque is
below :data:`TRIVIAL_FRACTION` of ``tau_max``, is refused
(``'trivial_solution'``).  Every start's outcome is a typed
:class:`~swimoc.ocp.rate_candidate.StartCandidate` (``success``,
``return_status``, ``message``, ``raise_for_status()``).
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import numpy as np

from swimoc.ocp.baseline import best_sinusoid
from swimoc.ocp.objectives import get_objective
from swimoc.ocp.rate_candidate import StartCandidate, orbit_stability
from swimoc.ocp.result import OCPResult
from swimoc.ocp.starts import Start, guess_from_orbit, make_start
from swimoc.ocp.transcription import build_nlp
from swimoc.ocp.validate import RESIM_TOL, first_order, resimulate

__all__ = ["solve_ocp", "TRIVIAL_FRACTION", "START_NAMES", "extract", "StartCandidate"]

#: Objective (relative to the baseline) or peak torque (relative to tau_max) below which an optimum is trivial.
TRIVIAL_FRACTION = 1e-2
#: Mesh refinements (by 2) tried when the re-simulation disagrees by more than 1 %.
MAX_REFINEMENTS = 2
#: Every start name accepted by ``solve(start=...)``.
START_NAMES = ("auto", "sine", "square1", "square2", "square3", "modulated", "skewed1", "skewed2",
               "continuation", "zero")


def _log(verbose: bool, msg: str) -> None:
    if verbose:
        print(f"[swimoc.ocp] {msg}", file=sys.stderr, flush=True)


def extract(nlp, w: np.ndarray) -> tuple[np.ndarray, dict]:
    """The primal vector as time samples ``(t, {name: values})`` on the collocation grid."""
    u = nlp.unpack(w)
    dae = nlp.dae
    nx = nlp.nx
    K, d = nlp.K, nlp.d
    ts = nlp.stage_times()
    radau = nlp.scheme.tau[-1] == 1.0
    t_list, x_list, z_list, v_list = [], [], [], []
    algsol = dae.algebraic_solution()
    for k in range(K):
        if k == 0 or not radau:
            xk = u["xs"][k]
            zk = algsol(xk[:nx, None], xk[nx:, None])[:, 0]
            t_list.append(nlp.grid[k])
            x_list.append(xk)
            z_list.append(zk)
            v_list.append(u["V"][k])
        for j in range(d):
            t_list.append(ts[k, j])
            x_list.append(u["X"][k, j])
            z_list.append(u["Z"][k, j])
            v_list.append(u["V"][k])
    if not radau:
        xk = u["xs"][K]
        t_list.append(1.0)
        x_list.append(xk)
        z_list.append(algsol(xk[:nx, None], xk[nx:, None])[:, 0])
        v_list.append(u["V"][K - 1])
    t = np.array(t_list)
    order = np.argsort(t, kind="stable")
    t = t[order]
    x = np.array(x_list)[order].T
    z = np.array(z_list)[order].T
    v = np.array(v_list)[order]
    out = {}
    for i, n in enumerate(dae.x_names):
        out[n] = x[i]
    out["tau"] = x[nx]
    for i, n in enumerate(dae.z_names):
        out[n] = z[i]
    outs = dae.evaluate_outputs(x[:nx], z, x[nx:])
    for n, val in outs.items():
        if n not in out:
            out[n] = val
    out["v"] = v
    for a in out.values():
        a.setflags(write=False)
    t.setflags(write=False)
    return t, out


def _reference_scale(problem, baseline) -> float:
    """Objective normalisation: the baseline's objective, or a first-order scale when it vanishes."""
    if baseline is not None and abs(baseline.objective) > 0:
        return abs(float(baseline.objective))
    bound = problem.family.theory(problem.params).thrust_bound(problem.tau_max)
    return bound if bound is not None else 1e-3


def _candidate(nlp, raw, start: Start, problem, scale: float) -> StartCandidate:
    return StartCandidate.of_run(nlp, raw, start, problem, scale, TRIVIAL_FRACTION)


def _continuation(problem, method, baseline, scale, min_thrust, first: str, verbose: bool) -> StartCandidate:
    eps = problem.params.eps
    seq = [eps / 4.0, eps / 2.0, eps]
    w = None
    cand = None
    t0 = time.perf_counter()
    iters = 0
    for e in seq:
        pr = problem.with_eps(e)
        nlp = build_nlp(pr, method)
        if w is None:
            # a clamped tail's starts are rebuilt at each eps from the torque bound; a hinge's need the baseline
            st = make_start(first, nlp, pr, baseline if pr.family.hinged else None, {})
            w = st.w0
        raw = nlp.solve(w, scale, min_thrust)
        iters += raw.iterations
        _log(verbose, f"  continuation eps={e:.4g}: {raw.return_status}, {raw.iterations} it")
        if not raw.success:
            break
        w = raw.w
    start = Start(f"continuation({first})", w, f"eps continuation {seq} from {first}")
    cand = replace(_candidate(nlp, raw, start, problem, scale), iterations=iters, wall_s=time.perf_counter() - t0)
    if abs(nlp.problem.params.eps - eps) > 0:
        cand = replace(cand, success=False, return_status="continuation_failed")
    return cand


def _failure(problem, method, status, message, baseline, starts, wall, nlp) -> OCPResult:
    empty = np.zeros(0)
    return OCPResult(problem=problem, method=method, success=False, return_status=status, message=message,
                     iterations=max([s.iterations for s in starts] or [0]), wall_s=wall,
                     objective_value=float("nan"), dQ=np.full(2, np.nan), dphi=float("nan"), energy=float("nan"),
                     torque_max=float("nan"), t=empty, samples={}, knots=empty, tau_knots=empty, rates=empty,
                     baseline=baseline, starts=tuple(starts), nlp_size=nlp.size() if nlp is not None else {})


def solve_ocp(problem, method, start: str = "auto", verbose: bool = False, refine: bool = True,
              warm: OCPResult | None = None) -> OCPResult:
    """Solve ``problem`` with ``method`` (see :meth:`swimoc.ocp.problem.GaitOCP.solve`).

    Parameters
    ----------
    warm : OCPResult, optional
        A finished neighbour (e.g. the previous point of a sweep): its
        re-simulated optimal orbit, interpolated onto this NLP (torque clipped
        to this bound), is solved first as the extra start ``'warm'``; the
        starts of ``start`` still run and the best optimum is kept.
    refine : bool
        While the re-simulation disagrees by more than 1 % (at most
        :data:`MAX_REFINEMENTS` times), solve again on the mesh refined by 2,
        warm-started from the re-simulated orbit, and keep the refined result
        (its ``warnings`` say so; the last check's flag stays in
        ``resimulated['ok']``).
    """
    t_all = time.perf_counter()
    if start not in START_NAMES:
        raise ValueError(f"start must be one of {START_NAMES}, got {start!r}")
    nlp = build_nlp(problem, method)
    _log(verbose, f"NLP: {nlp.n_w} variables, {nlp.n_g} constraints (built in {nlp.build_s:.2f} s)")
    baseline_error = None
    try:
        baseline = best_sinusoid(problem, method)
        _log(verbose, f"baseline {baseline.family} {baseline.parameters}: objective {baseline.objective:.6g}")
    except ValueError as exc:
        # no sinusoid satisfies the constraints: still let IPOPT judge the problem itself
        baseline, baseline_error = None, str(exc)
        _log(verbose, f"no baseline: {exc}")
    scale = _reference_scale(problem, baseline)
    min_thrust = 0.0
    if problem.objective == "efficiency":
        if problem.min_thrust is not None:
            min_thrust = problem.min_thrust
        elif baseline is not None:
            min_thrust = baseline.extra["min_thrust"]
        else:
            return _failure(problem, method, "infeasible_baseline",
                            f"no sinusoid satisfies the constraints ({baseline_error}); give min_thrust",
                            None, [], time.perf_counter() - t_all, nlp)
    names = list(problem.family.ocp_starts_for(problem.objective)) if start == "auto" else [start]
    cands = []
    warm_orbit = None if warm is None or not warm.success else warm.resimulated.get("orbit")
    if warm_orbit is not None:
        try:
            st = Start("warm", guess_from_orbit(nlp, warm_orbit),
                       f"warm start from a neighbour's optimum ({warm.start_used})")
        except Exception as exc:  # a neighbour that does not fit this NLP is skipped, not fatal
            cands.append(StartCandidate("warm", message=str(exc)))
        else:
            c = _candidate(nlp, nlp.solve(st.w0, scale, min_thrust), st, problem, scale)
            cands.append(c)
            _log(verbose, f"start warm: {c.return_status}, objective {c.objective:.6g}")
    for name in names:
        if name == "continuation":
            first = problem.family.ocp_starts_for(problem.objective)[0]
            c = _continuation(problem, method, baseline, scale, min_thrust, first, verbose)
        else:
            try:
                st = make_start(name, nlp, problem, baseline, {})
            except Exception as exc:  # a start that cannot be built is skipped, not fatal
                cands.append(StartCandidate(name, message=str(exc)))
                _log(verbose, f"start {name}: could not be built ({exc})")
                continue
            raw = nlp.solve(st.w0, scale, min_thrust)
            c = _candidate(nlp, raw, st, problem, scale)
        cands.append(c)
        _log(verbose, f"start {c.start}: {c.return_status}, objective {c.objective:.6g}, "
                      f"{c.iterations} it, {c.wall_s:.2f} s")
    good = [c for c in cands if c.success]
    if not good and start == "auto":
        c = _continuation(problem, method, baseline, scale, min_thrust, names[0], verbose)
        cands.append(c)
        good = [c] if c.success else []
    if not good:
        statuses = [c.return_status for c in cands]
        status = "trivial_solution" if "trivial_solution" in statuses and all(
            s in ("trivial_solution", "start_failed") for s in statuses) else next(
            (s for s in statuses if s not in ("start_failed",)), "start_failed")
        msg = "; ".join(f"{c.start}: {c.return_status}" for c in cands)
        if status == "trivial_solution":
            msg = ("refused: the optimiser converged to the trivial (zero) gait, a stationary point of the "
                   f"problem; starts: {msg}")
        else:
            msg = f"no start converged: {msg}"
        if baseline_error is not None:
            msg += f"; no sinusoid satisfies the constraints either: {baseline_error}"
        return _failure(problem, method, status, msg, baseline, cands, time.perf_counter() - t_all, nlp)
    best = max(good, key=lambda c: c.objective)
    res = _assemble(problem, method, best, baseline, cands, scale, t_all)
    cur = method
    notes: list[str] = []
    for _ in range(MAX_REFINEMENTS if refine else 0):
        if not res.success or res.resimulated.get("ok", False) or cur.intervals >= 640:
            break
        fine = cur.refined(2)
        _log(verbose, f"re-simulation error {res.resimulated.get('objective_error')}: refining to K={fine.intervals}")
        nlp_f = build_nlp(problem, fine)
        orbit = res.resimulated.get("orbit")
        w0 = guess_from_orbit(nlp_f, orbit) if orbit is not None else make_start(names[0], nlp_f, problem,
                                                                                 baseline, {}).w0
        raw = nlp_f.solve(w0, scale, min_thrust)
        st = Start(f"{res.start_used}+refined", w0, f"refined mesh K={fine.intervals} from {res.start_used}")
        c = _candidate(nlp_f, raw, st, problem, scale)
        cands.append(c)
        _log(verbose, f"start {c.start}: {c.return_status}, objective {c.objective:.6g}")
        if not c.success:
            break
        res2 = _assemble(problem, fine, c, baseline, cands, scale, t_all)
        notes.append(f"mesh refined from K={cur.intervals} to K={fine.intervals} after a re-simulation error "
                     f"of {res.resimulated.get('objective_error', float('nan')):.3g} (> 1 %)")
        res = replace(res2, warnings=tuple(res2.warnings) + tuple(notes))
        cur = fine
    return res


def _assemble(problem, method, best: StartCandidate, baseline, cands, scale, t_all) -> OCPResult:
    nlp, raw = best.nlp, best.raw
    q = nlp.quantities(raw.w)
    J, dQ, dphi, energy = float(q[0]), np.array(q[1]).ravel(), float(q[2]), float(q[3])
    t, samples = extract(nlp, raw.w)
    u = nlp.unpack(raw.w)
    tau_k = u["xs"][:, -1].copy()
    tau_k[-1] = tau_k[0]
    from swimoc.gaits import PeriodicSpline

    gait = PeriodicSpline(nlp.grid, tau_k, degree=1)
    reference = {"dQ": dQ, "dphi": dphi, "objective": J}
    resim = resimulate(problem, method, gait, samples, t, reference)
    fo = first_order(problem, gait, samples, t)
    warns = []
    if not resim.get("ok", False):
        warns.append(f"re-simulation disagrees by {resim.get('objective_error', float('nan')):.3g} "
                     f"(> {RESIM_TOL:g}) or failed: {resim.get('status', '')}".strip())
    if "angle" in resim:  # the hinge's angle-drive cross-check (validate.resimulate)
        ang = resim["angle"]
        if not ang.get("ok", False):
            warns.append(f"angle-drive re-simulation disagrees by {ang.get('objective_error', float('nan')):.3g}")
    fo = fo.compared_with(resim.get("objective"))
    stab = orbit_stability(resim.get("orbit"), lambda orb: _refloquet(problem, method, gait, orb))
    if stab.stable is None:
        warns.append(f"stability unknown: {stab.status}")
    elif not stab.stable:
        warns.append("the optimum is an unstable periodic orbit under its open-loop torque (see realisation)")
    bound = None
    if get_objective(problem.objective).displacement:  # a displacement: the first-order bound where one is known
        bound = problem.family.theory(problem.params).thrust_bound(problem.tau_max)
    ratio = J / baseline.objective if baseline is not None and baseline.objective else float("nan")
    return OCPResult(
        problem=problem, method=method, success=True, return_status=best.return_status,
        message="converged" if not warns else "converged; " + "; ".join(warns),
        iterations=int(best.iterations), wall_s=time.perf_counter() - t_all, objective_value=J, dQ=dQ,
        dphi=dphi, energy=energy, torque_max=float(np.max(np.abs(samples["tau"]))), t=t, samples=samples,
        knots=nlp.grid.copy(), tau_knots=tau_k, rates=u["V"], baseline=baseline, ratio_vs_baseline=float(ratio),
        resimulated=resim, first_order=fo, leading_order_bound=bound, start_used=best.start,
        starts=tuple(cands), nlp_size=nlp.size(), warnings=tuple(warns),
        objective_scale=scale, realisation=stab.realisation(), stable=stab.stable,
        floquet_multipliers=stab.floquet_multipliers,
    )


def _refloquet(problem, method, gait, orbit):
    """The re-simulated orbit again with its Floquet multipliers (the nonlinear tail's collocation computes
    them only on request): one Newton solve from the converged orbit, on its own mesh."""
    from swimoc.ocp.model_orbit import is_nonlinear, orbit_on

    model = problem.make_model("torque", int(orbit.discretisation.get("modes", orbit.discretisation.get("nodes"))))
    if not is_nonlinear(model):
        return orbit
    phi_start = float(np.asarray(orbit.sample("phi"))[0]) if "phi" in model.dae.x_names else 0.0
    return orbit_on(model, gait, phi_mean=problem.phi_mean, phi_start=phi_start, guess=orbit, floquet=True,
                    mesh=np.asarray(orbit.trajectory.t, dtype=float), estimate_error=False)
