"""Benchmark hooks of the optimal-control layer (called by ``benchmarks/run.py``).

Each hook solves a default problem and returns a dict with the wall time of
the whole ``solve`` (NLP construction, baseline, every start, validation), the
NLP construction inside it, the IPOPT time, the winner's and the total IPOPT
iterations, the screening starts stopped by the screening's iteration cap
(``screen_capped``), the NLP size and which problem was solved
(``problem_solved``).
"""

from __future__ import annotations

import time

from swimoc.ocp.options import DirectCollocation
from swimoc.ocp.problem import GaitOCP
from swimoc.params import Params

__all__ = ["benchmark_external_thrust", "benchmark_internal_turn", "benchmark_internal_turn_rate_limited",
           "benchmark_iteration_cost", "default_problem"]


def default_problem(name: str) -> GaitOCP:
    """The default benchmark problems: ``'external_thrust'`` (rho = 0.15, eps = 0.4, tau_max from
    ``phi = sin(2 pi t)``) and ``'internal_turn'`` (rho = 0.2, eps = 0.7, tau_max from
    ``alpha = 0.3 + 0.8 sin(2 pi t)``)."""
    from swimoc.registry import reference_torque

    if name == "external_thrust":
        p = Params.paper(0.15, 0.4)
        return GaitOCP("external", p, "thrust", tau_max=reference_torque("external", p))
    if name == "internal_turn":
        p = Params.paper(0.2, 0.7)
        return GaitOCP("internal", p, "turn", tau_max=reference_torque("internal", p))
    raise ValueError(f"unknown benchmark problem {name!r}")


def _statement(res) -> str:
    """Which problem a result solved (its ``problem_solved`` statement)."""
    return res.problem_solved or str(res.to_dict().get("problem_solved", ""))


def _default_solve(problem: GaitOCP) -> dict:
    """``problem.solve()`` with its default method, end to end (NLP builds, baseline, every start,
    refinement, validation), from cold caches of the transcriptions; the figures of the benchmark lines."""
    from swimoc.ocp.options import PhaseCollocation
    from swimoc.ocp.screening import SCREEN_CAP_STATUS
    from swimoc.ocp.transcription import build_nlp

    build_nlp.cache_clear()
    t0 = time.perf_counter()
    res = problem.solve()
    wall = time.perf_counter() - t0
    if isinstance(res.method, PhaseCollocation):
        nlps = {id(c.nlp): c.nlp for c in res.starts if getattr(c, "nlp", None) is not None}
        build = float(sum(n.build_s for n in nlps.values()))
        win = [c for c in res.starts if c.start == res.start_used]
        it_win = int(win[-1].iterations) if win else -1
        it_all = int(sum(c.iterations for c in res.starts))
        ipopt = float(sum(c.wall_s for c in res.starts))
        capped = sum(1 for c in res.starts if c.return_status == SCREEN_CAP_STATUS)
    else:  # DirectCollocation: one NLP (cached by build_nlp during the solve), one IPOPT run per start
        build = float(build_nlp(res.problem, res.method).build_s)
        it_win = int(res.iterations)
        it_all = int(sum(int(c.iterations) for c in res.starts))
        ipopt = float(sum(float(c.wall_s) for c in res.starts))
        capped = 0
    return {
        "problem": f"{problem.swimmer}/{problem.objective}", "problem_solved": _statement(res),
        "start_used": res.start_used, "success": bool(res.success), "return_status": res.return_status,
        "wall_s": wall, "build_s": build, "solve_s": wall, "ipopt_s": ipopt,
        "iterations": it_win, "iterations_total": it_all, "screen_capped": capped,
        "nlp_variables": int(res.nlp_size.get("variables", -1)),
        "nlp_constraints": int(res.nlp_size.get("constraints", -1)),
        "objective_value": float(res.objective_value), "ratio_vs_baseline": float(res.ratio_vs_baseline),
        "resimulation_error": res.resimulated.get("objective_error") if res.resimulated is not None else None,
        "method": res.method.to_dict(), "method_name": type(res.method).__name__, "nodes": problem.nodes,
    }


def _bench(problem: GaitOCP, method: DirectCollocation, start: str) -> dict:
    from swimoc.ocp.transcription import build_nlp

    build_nlp.cache_clear()
    t0 = time.perf_counter()
    nlp = build_nlp(problem, method)
    t_build = time.perf_counter() - t0
    t1 = time.perf_counter()
    res = problem.solve(method, start=start)
    t_solve = time.perf_counter() - t1
    win = next((s for s in res.starts if s.get("start") == res.start_used), {})
    return {
        "problem": f"{problem.swimmer}/{problem.objective}", "problem_solved": _statement(res),
        "start": start,
        "start_used": res.start_used,
        "success": bool(res.success),
        "return_status": res.return_status,
        "wall_s": t_build + t_solve,
        "build_s": t_build,
        "solve_s": t_solve,
        "ipopt_s": float(win.get("wall_s", float("nan"))),
        "iterations": int(res.iterations),
        "iterations_total": int(sum(int(c.iterations) for c in res.starts)),
        "nlp_variables": int(nlp.n_w),
        "nlp_constraints": int(nlp.n_g),
        "objective_value": float(res.objective_value),
        "ratio_vs_baseline": float(res.ratio_vs_baseline),
        "resimulation_error": res.resimulated.get("objective_error"),
        "method": method.to_dict(),
        "method_name": type(method).__name__,
        "nodes": problem.nodes,
    }


def benchmark_external_thrust(start: str = "auto") -> dict:
    """External thrust (rho = 0.15, eps = 0.4): the default ``problem.solve()`` (the physical problem by
    :class:`~swimoc.ocp.options.PhaseCollocation`: baseline, screening of every start, refinement,
    validation), end to end.  ``build_s``: the phase NLPs' construction inside it; ``iterations``: the
    winner's IPOPT iterations (all its levels), ``iterations_total``: over every start and level."""
    return dict(_default_solve(default_problem("external_thrust")), start=start)


def benchmark_iteration_cost(per_phase: tuple[int, int] = (5, 20), phases: int = 8, iterations: int = 15,
                             repeats: int = 1) -> dict:
    """Wall time per IPOPT iteration of the default external-thrust phase NLP at K = phases * per_phase
    intervals (default K = 40 and 160), from the same two-stroke start, ``iterations`` iterations each.

    Returns ``{"K": (K1, K2), "per_iteration_s": (t1, t2), "ratio": t2 / t1}`` (wall time, best of
    ``repeats``) and the same in process CPU time (``cpu_per_iteration_s``, ``cpu_ratio``: on a shared
    machine the steadier measure of the work).
    """
    from swimoc.ocp.formulation import Formulation
    from swimoc.ocp.options import IpoptOptions, PhaseCollocation
    from swimoc.ocp.phase_starts import guess_from_samples, orbit_of_pattern, stroke_pattern, with_quadratures
    from swimoc.ocp.levels import Levels as _Levels

    problem = default_problem("external_thrust")
    method = PhaseCollocation(ipopt=IpoptOptions(max_iter=iterations))
    modes = problem.nodes
    form = Formulation.build(problem, "torque", modes)
    _, t, smp = orbit_of_pattern(problem, stroke_pattern("square1"), modes, "torque")
    levels = _Levels(problem, method, with_quadratures(form, t, smp), problem.tau_max)
    st = stroke_pattern("square2", transitions=True)
    _, t, smp = orbit_of_pattern(problem, st, modes, "torque")
    per_it, cpu_it, ks = [], [], []
    for m in per_phase:
        nlp = levels.nlp(modes, m, phases)
        w0 = guess_from_samples(nlp, st, t, with_quadratures(nlp.form, t, smp))
        best, best_cpu = float("inf"), float("inf")
        for _ in range(max(1, repeats)):
            c0 = time.process_time()
            raw = nlp.solve(w0, 0.0045 * problem.tau_max**2, 1.0, 0.0)
            n = max(raw.iterations, 1)
            best, best_cpu = min(best, raw.wall_s / n), min(best_cpu, (time.process_time() - c0) / n)
        per_it.append(best)
        cpu_it.append(best_cpu)
        ks.append(nlp.layout.K)
    return {"K": tuple(ks), "per_iteration_s": tuple(per_it), "ratio": per_it[1] / per_it[0],
            "cpu_per_iteration_s": tuple(cpu_it), "cpu_ratio": cpu_it[1] / cpu_it[0]}


def benchmark_internal_turn(start: str = "auto") -> dict:
    """Internal turn (rho = 0.2, eps = 0.7): the default ``problem.solve()``, whichever problem and method
    that is (``problem_solved``, ``method``), end to end: NLP build, baseline, every start, validation."""
    return dict(_default_solve(default_problem("internal_turn")), start=start)


def benchmark_internal_turn_rate_limited(start: str = "auto") -> dict:
    """Internal turn (rho = 0.2, eps = 0.7) with the stated torque-rate limit (``TorqueRate()``) by
    :class:`~swimoc.ocp.options.DirectCollocation` (K = 40, degree 3), 8 modes: NLP build, baseline, every
    start, validation."""
    return _bench(default_problem("internal_turn"), DirectCollocation(), start)
