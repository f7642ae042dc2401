"""Benchmark hooks of the optimal-control layer (called by ``benchmarks/run.py``).

Each hook solves a default problem from its default start and returns a dict
with the wall time split into NLP construction, baseline search, the IPOPT
solve of the winning start and the whole ``solve`` (multi-start + validation),
the NLP size and the IPOPT iterations.
"""

from __future__ import annotations

import time

from swimoc.ocp.options import DirectCollocation
from swimoc.ocp.problem import GaitOCP
from swimoc.params import Params

__all__ = ["benchmark_external_thrust", "benchmark_internal_turn", "default_problem"]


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
        "problem": f"{problem.swimmer}/{problem.objective}",
        "start": start,
        "start_used": res.start_used,
        "success": bool(res.success),
        "return_status": res.return_status,
        "wall_s": t_build + t_solve,
        "build_s": t_build,
        "solve_s": t_solve,
        "ipopt_s": float(win.get("wall_s", float("nan"))),
        "iterations": int(res.iterations),
        "nlp_variables": int(nlp.n_w),
        "nlp_constraints": int(nlp.n_g),
        "objective_value": float(res.objective_value),
        "ratio_vs_baseline": float(res.ratio_vs_baseline),
        "resimulation_error": res.resimulated.get("objective_error"),
        "method": method.to_dict(),
        "nodes": problem.nodes,
    }


def benchmark_external_thrust(start: str = "auto") -> dict:
    """External thrust (rho = 0.15, eps = 0.4), default method (K = 40, degree 3), 8 modes."""
    return _bench(default_problem("external_thrust"), DirectCollocation(), start)


def benchmark_internal_turn(start: str = "auto") -> dict:
    """Internal turn (rho = 0.2, eps = 0.7), default method (K = 40, degree 3), 8 modes."""
    return _bench(default_problem("internal_turn"), DirectCollocation(), start)
