"""Global search for the physical optimum with the phase transcription.

1. **Screening.** Every start of :func:`swimoc.ocp.phase_starts.start_names`
   (1..M equal strokes, then mixed ones) is solved cheaply: ``screen_modes``
   tail modes, ``screen_per_phase`` intervals per phase, at most
   ``screen_max_iter`` IPOPT iterations; a start stopped by that cap is
   listed and solved again without the cap only if it may still compete
   (:mod:`swimoc.ocp.screening`).
2. **Ranking.** Successful, non-trivial candidates are sorted by objective;
   objectives within :data:`SAME_RTOL` count as the same optimum and the one
   found by the earlier start (fixed order) stands for it.  Nothing depends on
   timing, thread count or the order in which starts finish.
3. **Refinement.** The best ``keep`` distinct optima (minus those more than
   :data:`PRUNE_GAP` below the best even with their screening mesh error) are re-solved at the
   problem's modes and ``per_phase`` intervals, warm-started; the best wins
   (same rule: by the exact objective of its control, then the tie rule); if every one of them fails to
   refine, the next screened optima are refined in rank order until one does; then, with ``refine``, at
   ``2 * per_phase``.  The last
   level runs with the tie-break weight 0 (the polish): it solves exactly
   ``|tau~| <= tau_bound``.  With ``max_pieces`` the refined optimum is then continued over the pieces
   (:mod:`swimoc.ocp.continuation`); without it, an angle formulation's result says in its warnings that
   its pieces are a restricted control space.
4. **Validation.** The optimum is re-simulated with 4 more modes (external
   swimmer on the linear model: the spectral orbit of the piecewise-constant
   torque; a model without the linear core such as ``'nonlinear'``:
   switch-aligned collocation, :mod:`swimoc.ocp.switched_check`; internal
   swimmer: periodic shooting, :mod:`swimoc.ocp.shooting`); its bounds are checked on
   the re-simulated orbit, and its Floquet multipliers give ``stable``.  If
   the objective disagrees by more than :data:`RESIM_TOL`, the mesh is
   refined ``max_refinements`` times (warm-started) and checked again.

Every periodic shooting orbit of the search is kept by its control and modes
(:func:`~swimoc.ocp.shooting.shoot_cached`): the ranking,
the warm starts and the validation integrate the same control at the same modes once.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

import numpy as np

from swimoc.ocp.baseline import best_sinusoid
from swimoc.ocp.formulation import Formulation
from swimoc.ocp.levels import FIRST_INTERVAL, Levels, grading_for  # noqa: F401 - re-exported
from swimoc.ocp.options import DirectCollocation
from swimoc.ocp.angle_checks import back_off, switch_torque_peak
from swimoc.ocp.phase_starts import (TRANSITION, PhaseStart, guess_from_samples, orbit_of_pattern, stroke_pattern,
                                     with_quadratures)
from swimoc.ocp.records import Candidate, ConvergenceRow, Validation
from swimoc.ocp.resume import resumed
from swimoc.ocp.screening import PRUNE_GAP, SCREEN_CAP_STATUS, screen_starts
from swimoc.ocp.shooting import ShootingOrbit, cell_averaged, merge_pieces, orbit_stability, shoot_cached
from swimoc.ocp.switched_check import switched_check, uses_switched_check
from swimoc.solvers.result import SolverError

__all__ = ["solve_phases", "SAME_RTOL", "TRIVIAL_FRACTION", "RESIM_TOL", "BOUND_RTOL", "SCREEN_CAP_STATUS"]

#: Objectives closer than this (relative) are the same optimum.
SAME_RTOL = 1e-4
#: Objective below this fraction of the baseline's: the trivial gait.
TRIVIAL_FRACTION = 1e-2
#: Re-simulation must agree to this (relative).
RESIM_TOL = 5e-3
#: A bound exceeded by more than this (relative) on the re-simulated orbit is a failure.
BOUND_RTOL = 1e-3
#: Angle formulation: a torque excess up to this (relative) between the collocation points is refined away.
REFINABLE_EXCESS = 0.05


def nlp_kind(cand) -> str:
    """The formulation of a candidate's NLP."""
    return cand.nlp.form.kind


def _log(verbose: bool, msg: str) -> None:
    if verbose:
        print(f"[swimoc.ocp] {msg}", file=sys.stderr, flush=True)


def _candidate(nlp, raw, start: PhaseStart, level: str, order: int, scale: float) -> Candidate:
    J = nlp.values(raw.w)["objective"] if raw.w.size else float("nan")
    trivial = not np.isfinite(J) or J <= TRIVIAL_FRACTION * scale
    status = "trivial_solution" if raw.success and trivial else raw.return_status
    return Candidate(start=start.name, description=start.description, level=level, modes=int(nlp.form.model.nodes), intervals=nlp.layout.K,
                     success=bool(raw.success and not trivial), return_status=status, ipopt_status=raw.return_status,
                     objective=float(J), iterations=raw.iterations, wall_s=raw.wall_s,
                     max_violation=raw.max_violation, order=order, w=raw.w, nlp=nlp)


def rank(cands: list[Candidate]) -> list[Candidate]:
    """Successful candidates, best first, one per distinct optimum.

    Ranked by :attr:`Candidate.score` (the exact objective of the candidate's
    control by shooting, so that a coarse mesh's discretisation error cannot
    promote a wrong family).  Scores within :data:`SAME_RTOL` of a group's
    best form one optimum, represented by its earliest start (fixed order):
    deterministic.
    """
    good = sorted((c for c in cands if c.success), key=lambda c: (-c.score, c.order))
    groups: list[list[Candidate]] = []
    for c in good:
        if groups and abs(c.score - groups[-1][0].score) <= SAME_RTOL * abs(groups[-1][0].score):
            groups[-1].append(c)
        else:
            groups.append([c])
    return [min(g, key=lambda d: d.order) for g in groups]


def _warm(nlp_to, cand: Candidate, shooters: dict) -> np.ndarray:
    """Guess for ``nlp_to`` from a solved candidate: its control, and the states of the exact periodic
    orbit under that control at ``nlp_to``'s modes (shooting), so the guess is dynamically consistent."""
    src = cand.nlp
    u = src.unscaled(cand.w)
    H = u["H"]
    if nlp_to.layout.phases == 2 * src.layout.phases:
        # insert a transition phase (a pause, control 0) after every phase
        tr = np.minimum(TRANSITION, 0.25 * H)
        H = np.ravel(np.column_stack([H - tr, tr]))
    start = PhaseStart(cand.start, H, np.zeros(H.size), cand.description)
    smp, t = dict(u["samples"]), u["t"]
    orb = _shoot(nlp_to, cand, shooters)
    if orb is not None:
        smp = dict(orb.samples)
        smp["control"] = np.interp(orb.t, t, u["samples"]["control"])
        smp.pop("tau", None)
        t = orb.t
        smp["I_phi"] = smp["I_phi"] - smp["I_phi"][0]
    if nlp_to.layout.phases == 2 * src.layout.phases:
        pe = np.concatenate([[0.0], np.cumsum(H)])
        mids = 0.5 * (pe[:-1] + pe[1:])
        lev = np.interp(mids, t, smp["control"])
        lev[1::2] = 0.0
        smp = dict(smp)
        smp["control_levels"] = lev
    return guess_from_samples(nlp_to, start, t, smp)


def _shoot(nlp_to, cand: Candidate, shooters: dict):
    key = (nlp_to.form.kind, int(nlp_to.form.model.nodes))
    if _spectral(nlp_to.problem) and key[0] == "torque":
        u = cand.nlp.unscaled(cand.w)
        try:
            return spectral_check(nlp_to.problem, u["edges"], u["controls"], key[1], n_time=RANK_SAMPLES,
                                  samples_for=nlp_to.form)
        except (ValueError, RuntimeError):
            return None
    if uses_switched_check(nlp_to.problem, key[0]):
        u = cand.nlp.unscaled(cand.w)
        try:
            orb = switched_check(nlp_to.problem, u["edges"], u["controls"], key[1], samples_for=nlp_to.form,
                                 estimate_error=False)
        except (ValueError, SolverError):
            return None
        return orb
    try:
        orb = shoot_cached(shooters, nlp_to.problem, nlp_to, key[1], cand.nlp.unscaled(cand.w), max_newton=8, tol=1e-10)
    except Exception:  # noqa: BLE001 - fall back to interpolating the candidate itself
        return None
    return orb if orb.periodicity_residual < 1e-6 else None


def _worth_refining(kept: list) -> list:
    """The kept screened optima minus those that cannot catch up with the best: a candidate whose NLP
    objective plus its own discretisation error (``|objective - exact|``, the screening mesh's) stays more
    than :data:`PRUNE_GAP` below the best's exact objective is not refined (a heuristic, not a bound: the
    screening-to-fine changes measured on the default problems are below 4 %)."""
    if not kept or not kept[0].score > 0:
        return kept
    top = kept[0].score
    out = [kept[0]]
    for c in kept[1:]:
        J, Jx = c.objective, c.exact_objective
        reach = max(J, Jx) + abs(J - Jx) if np.isfinite(Jx) else J
        if reach >= (1.0 - PRUNE_GAP) * top:
            out.append(c)
    return out


#: Periodicity tolerance of the validation's shooting Newton (scaled states): 10x the integrator's rtol
#: (1e-10); below it the residual is integration noise (measured at 8 modes on the default internal turn:
#: 7e-11, 2e-11, 6e-11, 1e-12 in successive Newton periods), so a tighter one only repeats periods.
VALIDATION_NEWTON_TOL = 1e-9


def _refinement_order(chosen: list, backups: list, fine: list):
    """The screened optima to refine: every one of ``chosen``, then, while no refinement in ``fine`` (filled
    by the caller as it goes) has succeeded, the ``backups`` one by one."""
    yield from chosen
    for c in backups:
        if any(f.success for f in fine):
            return
        yield c


def _validation_modes(nlp) -> int:
    """Tail modes of the re-simulation: 4 more than the optimiser's (at most 40)."""
    return min(int(nlp.form.model.nodes) + 4, 40)


def _validate(problem, method, nlp, w, reference: float, shooters: dict | None = None) -> Validation:
    u = nlp.unscaled(w)
    modes = _validation_modes(nlp)
    t0 = time.perf_counter()
    try:
        if _spectral(problem):
            orb = spectral_check(problem, u["edges"], u["controls"], modes)
        elif uses_switched_check(problem, nlp.form.kind):
            orb = switched_check(problem, u["edges"], u["controls"], modes)
        else:
            shooters = {} if shooters is None else shooters
            orb = shoot_cached(shooters, problem, nlp, modes, u, tol=VALIDATION_NEWTON_TOL)
    except Exception as exc:  # noqa: BLE001 - any solver failure is reported, never returned as an answer
        return Validation(objective=float("nan"), dQ=(float("nan"),) * 2, dphi=float("nan"), energy=float("nan"),
                          objective_error=float("inf"), torque_peak=float("nan"), bound_excess=float("nan"),
                          angle_peak=None, angle_excess=float("nan"), ok=False, stable=False,
                          floquet_multipliers=(), neutral_multipliers={}, newton_iterations=0,
                          periodicity_residual=float("nan"), modes=modes, method="shooting (CVODES)",
                          wall_s=time.perf_counter() - t0, status=f"re-simulation failed: {exc}")
    tb = problem.tau_max
    peak = orb.torque_peak
    if nlp.form.kind == "angle" and not (_spectral(problem) or uses_switched_check(problem, nlp.form.kind)):
        peak = max(peak, switch_torque_peak(shooters[(nlp.form.kind, int(modes))], orb, u))
    excess = max(peak / tb - 1.0, 0.0)
    ang_peak, ang_excess = None, 0.0
    if problem.angle_bound is not None:
        ang_peak = float(np.max(np.abs(orb.samples[problem.family.angle])))
        ang_excess = max(ang_peak / problem.angle_bound - 1.0, 0.0)
    err = abs(reference - orb.objective) / max(abs(orb.objective), 1e-300)
    converged = orb.periodicity_residual < 1e-8
    if _spectral(problem):
        method_text = f"spectral periodic orbit (exact per harmonic, {SPECTRAL_SAMPLES} samples), {modes} modes"
    elif uses_switched_check(problem, nlp.form.kind):
        est = orb.result.convergence.get("error_estimate")
        method_text = (f"periodic switch-aligned graded Radau collocation (16 intervals per piece, degree 3), "
                       f"{modes} modes, {problem.model} model; its own error estimate {est:.2g} (relative, "
                       f"against {modes - 2} modes on every second edge)")
    else:
        method_text = (f"periodic shooting, CVODES (rtol 1e-10) across the switches, {modes} modes, "
                       f"{problem.model} model")
    ok = bool(err <= RESIM_TOL and excess <= BOUND_RTOL and ang_excess <= BOUND_RTOL and converged)
    status = "" if converged else f"shooting Newton did not converge (residual {orb.periodicity_residual:.2g})"
    return Validation(objective=orb.objective, dQ=(float(orb.dQ[0]), float(orb.dQ[1])), dphi=orb.dphi,
                      energy=orb.energy, objective_error=float(err), torque_peak=orb.torque_peak,
                      bound_excess=float(excess), angle_peak=ang_peak, angle_excess=float(ang_excess), ok=ok,
                      stable=orb.stable, floquet_multipliers=tuple(orb.floquet_multipliers),
                      neutral_multipliers=orb.neutral, newton_iterations=orb.newton_iterations,
                      periodicity_residual=orb.periodicity_residual, modes=modes,
                      method=method_text, wall_s=orb.wall_s, status=status, orbit=orb.result)


def _exact(problem, nlp, w, shooters: dict, modes: int | None = None) -> float:
    """The exact objective of a candidate's control with ``modes`` tail modes (default: the NLP's own; nan on
    failure): the spectral orbit (external swimmer) or periodic shooting."""
    key = (nlp.form.kind, int(nlp.form.model.nodes) if modes is None else int(modes))
    if _spectral(problem) and nlp.form.kind == "torque":
        u = nlp.unscaled(w)
        try:
            return float(spectral_check(problem, u["edges"], u["controls"], key[1], n_time=RANK_SAMPLES).objective)
        except (ValueError, RuntimeError):
            return float("nan")
    if uses_switched_check(problem, nlp.form.kind):
        u = nlp.unscaled(w)
        try:
            return float(switched_check(problem, u["edges"], u["controls"], key[1], estimate_error=False).objective)
        except (ValueError, SolverError):
            return float("nan")
    try:
        orb = shoot_cached(shooters, problem, nlp, key[1], nlp.unscaled(w), max_newton=6, tol=1e-9)
    except Exception:  # noqa: BLE001 - an unverifiable candidate simply ranks by its NLP objective
        return float("nan")
    return float(orb.objective) if orb.periodicity_residual < 1e-6 else float("nan")


def _spectral(problem) -> bool:
    """External swimmer on a model with the linear tail core: re-simulate by the spectral orbit; else
    (internal swimmer, or a model without a linear core such as 'nonlinear') by periodic shooting."""
    return problem.family.orbit_method == "spectral" and problem.linear_core


#: Time samples of the external swimmer's spectral check (the jumps' sampling error is ~1/SPECTRAL_SAMPLES).
SPECTRAL_SAMPLES = 1 << 15
#: Time samples of the spectral orbits that rank candidates and warm-start the finer levels.
RANK_SAMPLES = 1 << 13


def spectral_check(problem, edges, controls, modes: int, n_time: int = SPECTRAL_SAMPLES,
                   samples_for=None) -> ShootingOrbit:
    """External swimmer: the spectral periodic orbit of the piecewise-constant torque, and its Floquet
    multipliers ``exp(eig(A))`` from the linear tail core (the orientation ``phi`` is neutral)."""
    from swimoc.gaits import PiecewiseConstant
    from swimoc.solvers import periodic_orbit

    t0 = time.perf_counter()
    e, v = merge_pieces(edges, controls)
    # cell averages on the sampling grid: exact integrals of the steps, exactly zero mean (see cell_averaged)
    gait = cell_averaged(PiecewiseConstant(e, v), n_time)
    model = problem.make_model("torque", modes)
    orbit = periodic_orbit(model, gait, n_time=n_time, phi_mean=problem.phi_mean)
    tau, rate = np.asarray(orbit.torque), np.asarray(orbit.sample("phidot"))
    energy = float(np.mean(tau * rate))
    from swimoc.ocp.objectives import CycleValues, get_objective

    q = CycleValues(float(orbit.dQ[0]), float(orbit.dQ[1]), 0.0, energy, tuple(float(a) for a in problem.axis()),
                    problem.sense)
    A = model.dae.core.reduced()[0]
    n = A.shape[0]
    M = np.eye(n + 1)
    M[:n, :n] = _expm(A)
    mu, neutral, stable = orbit_stability(M, list(range(n + 1)), {"orientation (phi)": n})
    smp = {"phi": np.asarray(orbit.sample("phi")), "tau": tau}
    t_s = np.asarray(orbit.t)
    if samples_for is not None:
        # every variable of ``samples_for`` (a Formulation) on [0, 1], for warm starts
        from swimoc.ocp.starts import orbit_samples

        names = list(model.dae.x_names) + list(model.dae.z_names) + ["tau"]
        t_s, smp = orbit_samples(orbit, names)
        smp = with_quadratures(samples_for, t_s, smp)
        smp["control"] = smp.pop("tau")
    return ShootingOrbit(t=t_s, samples=smp, dQ=np.asarray(orbit.dQ, float), dphi=0.0,
                         energy=energy, objective=float(get_objective(problem.objective).value(q)), monodromy=M,
                         floquet_multipliers=mu, neutral=neutral, stable=stable, newton_iterations=0,
                         periodicity_residual=0.0, torque_peak=float(np.max(np.abs(v))), modes=modes,
                         wall_s=time.perf_counter() - t0, result=orbit)


def _expm(A: np.ndarray) -> np.ndarray:
    w, V = np.linalg.eig(A)
    return np.real(V @ np.diag(np.exp(w)) @ np.linalg.inv(V))


def solve_phases(problem, method, verbose: bool = False):
    """Solve ``problem`` with a :class:`~swimoc.ocp.options.PhaseCollocation` (see module docs).

    Returns
    -------
    OCPResult
    """
    from swimoc.ocp.phase_result import assemble, failure

    t_all = time.perf_counter()
    try:
        baseline = best_sinusoid(problem, DirectCollocation())
        base_err = None
    except ValueError as exc:
        baseline, base_err = None, str(exc)
    if baseline is None or not abs(baseline.objective) > 0:
        return failure(problem, method, "infeasible_baseline",
                       f"no reference sinusoid for this problem ({base_err})", baseline, [], t_all)
    scale = abs(float(baseline.objective))
    min_thrust = 1.0
    if problem.objective == "efficiency":
        min_thrust = problem.min_thrust if problem.min_thrust is not None else baseline.extra["min_thrust"]
    # reference orbit (scales): one stroke at the bound, at the problem's modes
    form_ref = Formulation.build(problem, method.formulation, problem.nodes)
    _, t, smp = orbit_of_pattern(problem, stroke_pattern("square1"), problem.nodes, method.formulation)
    ref = with_quadratures(form_ref, t, smp)
    c_scale = problem.tau_max if method.formulation == "torque" else float(np.max(np.abs(smp["alphadot"])))
    levels = Levels(problem, method, ref, c_scale)
    shooters: dict = {}
    m_s, modes_s = method.screen_per_phase, min(method.screen_modes, problem.nodes)
    cands = screen_starts(problem, method, levels, baseline, scale, min_thrust, candidate=_candidate,
                          exact=lambda nlp, w: _exact(problem, nlp, w, shooters), log=lambda msg: _log(verbose, msg))
    ranked = rank(cands)
    if not ranked:
        return failure(problem, method, _failed_status(cands), "no start converged to a non-trivial optimum: "
                       + "; ".join(f"{c.start}: {c.return_status}" for c in cands), baseline, cands, t_all)
    table = [ConvergenceRow("none", modes_s, m_s, ranked[0].intervals, ranked[0].objective, ranked[0].iterations)]
    notes: list[str] = []  # warnings of the search itself, carried into the result
    last = method.tie_break if method.refine else 0.0
    fine = []
    chosen = _worth_refining(ranked[: method.keep])
    # if every chosen optimum fails to refine, the next screened ones are tried in rank order until one
    # refines (deterministic: the rank order); each attempt is listed in the starts
    backups = [c for c in ranked if not any(c is k for k in chosen)]
    for c in _refinement_order(chosen, backups, fine):
        P = c.nlp.layout.phases * (2 if method.transitions else 1)
        nlp_f = levels.nlp(problem.nodes, method.per_phase, P)
        raw = resumed(nlp_f, nlp_f.solve(_warm(nlp_f, c, shooters), scale, min_thrust, last, settle=True),
                      scale, min_thrust, last)
        cf = _candidate(nlp_f, raw, PhaseStart(c.start, np.zeros(P), np.zeros(P), c.description), "fine",
                        c.order, scale)
        if cf.success:
            # ranked by the exact objective of its control too: the families' optima can lie closer together
            # than the mesh's discretisation error (small torque bounds), so the NLP's value may pick wrongly
            # (with the validation's modes: the modal truncation error is of the same size)
            cf = replace(cf, exact_objective=_exact(problem, nlp_f, cf.w, shooters, _validation_modes(nlp_f)))
        cands.append(cf)
        fine.append(cf)
        _log(verbose, f"fine {c.start}: {cf.return_status}, objective {cf.objective:.6g} "
                      f"(exact {cf.exact_objective:.6g}), {cf.iterations} it")
    ranked_f = rank(fine)
    if not ranked_f:
        return failure(problem, method, _failed_status(fine), "refinement of the screened optima failed: "
                       + "; ".join(f"{c.start}: {c.return_status}" for c in fine), baseline, cands, t_all)
    best = ranked_f[0]
    table.append(ConvergenceRow("none", problem.nodes, method.per_phase, best.intervals, best.objective,
                                best.iterations))
    if method.max_pieces is None and method.formulation == "angle" and method.phase_controls(problem):
        notes.append(f"restricted control space: the joint-angle rate on {best.nlp.layout.phases} pieces, not "
                     f"continued over the pieces (a lower bound of the physical optimum; max_pieces / "
                     f"--max-pieces continues it, swimoc.ocp.continuation)")
    limit = None  # the continuation's extrapolated limit over the pieces
    if method.max_pieces is not None:
        from swimoc.ocp.continuation import continue_pieces

        best, pieces_note, limit = continue_pieces(
            problem, method, levels, best, table, cands, scale, min_thrust, candidate=_candidate,
            exact=lambda nlp, w: _exact(problem, nlp, w, shooters, _validation_modes(nlp)),
            log=lambda msg: _log(verbose, msg))
        if pieces_note:
            _log(verbose, pieces_note)
            notes.append(pieces_note)
        method = replace(method, pieces=best.nlp.layout.phases)
    if method.refine:
        P = best.nlp.layout.phases
        nlp_r = levels.nlp(problem.nodes, 2 * method.per_phase, P)
        raw = resumed(nlp_r, nlp_r.solve(_warm(nlp_r, best, shooters), scale, min_thrust, 0.0, settle=True),
                      scale, min_thrust, 0.0)
        cr = _candidate(nlp_r, raw, PhaseStart(best.start, np.zeros(P), np.zeros(P), best.description), "refined",
                        best.order, scale)
        cands.append(cr)
        _log(verbose, f"refined {best.start}: {cr.return_status}, objective {cr.objective:.6g}, {cr.iterations} it")
        if cr.success:
            table.append(ConvergenceRow("none", problem.nodes, 2 * method.per_phase, nlp_r.layout.K, cr.objective,
                                        cr.iterations))
            best = cr
    val = _validate(problem, method, best.nlp, best.w, best.objective, shooters)
    _log(verbose, f"re-simulation: {val.objective:.6g} (error {val.objective_error:.2e}), stable {val.stable}")
    factor = 1.0
    if nlp_kind(best) == "angle":
        best, val, factor = back_off(problem, best, val, scale, min_thrust, table, cands,
                                     candidate=_candidate, validate=lambda c: _validate(
                                         problem, method, c.nlp, c.w, c.objective, shooters),
                                     log=lambda msg: _log(verbose, msg))
    m_cur = best.nlp.layout.per_phase
    for _ in range(method.max_refinements):
        # the re-simulation disagrees: refine the mesh (warm-started) until it agrees.  The angle
        # formulation bounds the joint torque (a path constraint) at the collocation points only: a small
        # excess between them also asks for a finer mesh
        refinable = val.bound_excess <= (REFINABLE_EXCESS if nlp_kind(best) == "angle" else BOUND_RTOL)
        if val.ok or not np.isfinite(val.objective) or not refinable:
            break
        m_cur *= 2
        nlp_r = levels.nlp(problem.nodes, m_cur, best.nlp.layout.phases)
        raw = resumed(nlp_r, nlp_r.solve(_warm(nlp_r, best, shooters), scale, min_thrust, 0.0, settle=True),
                      scale, min_thrust, 0.0)
        cr = _candidate(nlp_r, raw, PhaseStart(best.start, np.zeros(1), np.zeros(1), best.description),
                        "refined", best.order, scale)
        cands.append(cr)
        _log(verbose, f"refined (re-simulation check) {best.start}: {cr.return_status}, objective "
                      f"{cr.objective:.6g}, {cr.iterations} it")
        if not cr.success:
            break
        table.append(ConvergenceRow("none", problem.nodes, m_cur, nlp_r.layout.K, cr.objective, cr.iterations))
        best = cr
        val = _validate(problem, method, best.nlp, best.w, best.objective, shooters)
        _log(verbose, f"re-simulation: {val.objective:.6g} (error {val.objective_error:.2e})")
    return assemble(problem, method, best, baseline, cands, table, val, scale, t_all, torque_factor=factor,
                    notes=tuple(notes), limit_estimate=limit)


def _failed_status(cands) -> str:
    st = [c.return_status for c in cands]
    if st and all(s == "trivial_solution" for s in st):
        return "trivial_solution"
    return next((s for s in st if s not in ("Solve_Succeeded", "Solved_To_Acceptable_Level")), "start_failed")


def with_formulation(method, formulation: str):
    """The same method in another formulation."""
    return replace(method, formulation=formulation)
