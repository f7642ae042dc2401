"""Studies of the internal swimmer's physical optimal-control problem (problems/internal_{turn,thrust}.py).

* :func:`entry`: the stored summary of one solve (success, objective, both stabilities, realisation);
* :func:`convergence_table`: the default's continuation over the pieces (its restricted control space,
  "the joint-angle rate piecewise constant on at most P pieces", vanishes as P grows), read off the
  result's convergence table, with the successive differences and the observed rate;
* :func:`continued`: the continuation from other start families (a cross-check of the global search);
* :func:`rate_limited`: the older default, the torque-rate limited problem, for reference.
"""

from __future__ import annotations

from dataclasses import replace

from swimoc.ocp import DirectCollocation, TorqueRate
from swimoc.ocp.extrapolation import doubling_limit

__all__ = ["entry", "convergence_table", "continued", "rate_limited", "MIN_RATE"]

#: Smallest observed rate (log2 of the ratio of successive differences) that is extrapolated.
MIN_RATE = 1.0


def entry(res) -> dict:
    """The stored summary of one solve (JSON-ready dict: success, objective, stability under the servo and
    open loop, realisation, convergence table, re-simulation checks).

    ``res``: an :class:`~swimoc.ocp.result.OCPResult` or its stored ``to_dict()`` (``summary.json``)."""
    r = res if isinstance(res, dict) else res.to_dict()
    rs = r.get("resimulated") or {}
    base = r.get("baseline") or {}
    d = {"formulation": r["formulation"], "success": bool(r["success"]), "return_status": r["return_status"],
         "message": r["message"], "problem_solved": r["problem_solved"], "realisation": r["realisation"],
         "objective": r["objective_value"], "ratio_vs_baseline": r["ratio_vs_baseline"],
         "baseline_objective": base.get("objective"), "stable": r["stable"],
         "floquet_multipliers": r["floquet_multipliers"], "open_loop_stability": r.get("open_loop_stability"),
         "convergence": r["convergence"], "limit_estimate": r.get("limit_estimate"), "wall_s": r["wall_s"],
         "method": r["method"]}
    if rs:
        d["resimulated"] = {k: rs.get(k) for k in ("objective", "objective_error", "torque_peak", "bound_excess",
                                                   "angle_peak", "angle_excess", "neutral_multipliers", "modes",
                                                   "method")}
    return d


def convergence_table(res) -> dict:
    """The continuation over the pieces of a solve (:mod:`swimoc.ocp.continuation`), from its convergence
    table's ``pieces`` rows: no further solves.

    Parameters
    ----------
    res : OCPResult or dict
        A result, or its stored ``to_dict()`` (``summary.json``).

    Returns
    -------
    dict
        ``rows`` (per level: pieces, intervals, the NLP's objective, the re-simulated objective of its
        control, IPOPT iterations), the ``differences`` of the re-simulated objectives between successive
        levels and, from the last three, the ``observed_rate`` ``log2(d1 / d2)`` with the Richardson
        ``extrapolated`` limit where the differences shrink at least at :data:`MIN_RATE`; otherwise
        ``note`` says why there is no rate or no extrapolation.
        ``warnings``: the result's own warning when the continuation did not converge.
    """
    d = res if isinstance(res, dict) else res.to_dict()
    rows = [{"pieces": r["pieces"], "intervals": r["intervals"], "per_phase": r["per_phase"],
             "objective": r["objective"], "resimulated_objective": r["exact_objective"],
             "iterations": r["iterations"]}
            for r in d.get("convergence", ()) if r.get("pieces") is not None]
    out = {"rows": rows, "measure": "re-simulated objective of each level's control (periodic shooting, "
                                    "the validation's modes)",
           "method": "continuation over the pieces: every piece cut in two (the previous optimum feasible), "
                     "warm-started (swimoc.ocp.continuation)",
           "warnings": [w for w in d.get("warnings", ()) if "continuation over the pieces" in w]}
    J = [r["resimulated_objective"] for r in rows]
    out["differences"] = [b - a for a, b in zip(J[:-1], J[1:])]
    if len(J) >= 3:
        est = doubling_limit([r["pieces"] for r in rows], J)
        out["limit_estimate"] = est.to_dict() if est is not None else None
        if est is None:
            out["observed_rate"] = None
            out["note"] = ("the last two differences do not shrink: no rate; the limit lies above the last level "
                           "by at least its last difference")
        else:
            out["observed_rate"] = est.order
            if est.order >= MIN_RATE:
                out["extrapolated"] = est.limit
                out["remaining_relative"] = est.error / abs(est.limit)
            else:
                out["note"] = (f"the differences shrink at rate {est.order:.2g} < {MIN_RATE:g} per doubling: not "
                               f"in an asymptotic range, no extrapolation; the limit lies above the last level by "
                               f"at least its last difference")
    return out


def continued(problem, max_pieces: int, strokes: int | None = 2, pieces: int | None = 8) -> dict:
    """The physical default with start families of 1..``strokes`` strokes searched on ``pieces`` pieces
    (default 2 and 8, the library's default before round 7; None: the swimmer family's current defaults),
    continued over the pieces up to ``max_pieces`` (JSON-ready dict:
    the start families, the solve's success, status, objective, re-simulated objective, the winning start,
    warnings, wall time, and its :func:`convergence_table`)."""
    changes = {k: v for k, v in (("strokes", strokes), ("pieces", pieces)) if v is not None}
    method = replace(problem.physical_method(), max_pieces=max_pieces, **changes)
    res = problem.solve(method)
    rs = res.resimulated or {}
    return {"strokes": method.strokes, "search_pieces": method.pieces, "max_pieces": max_pieces,
            "success": bool(res.success), "return_status": res.return_status, "objective": res.objective_value,
            "resimulated_objective": rs.get("objective"), "start_used": res.start_used,
            "pieces": res.method.pieces, "warnings": list(res.warnings), "wall_s": res.wall_s,
            "convergence": convergence_table(res)}


def rate_limited(problem, ramp: float = 0.05) -> dict:
    """The torque-rate limited problem (``TorqueRate(ramp)``, ``DirectCollocation()``): the older default,
    for reference (JSON-ready dict)."""
    rl = replace(problem, torque_rate=TorqueRate(ramp=ramp)).solve(DirectCollocation())
    return {"problem_solved": rl.to_dict()["problem_solved"], "success": bool(rl.success),
            "objective": rl.objective_value, "resimulated_objective": rl.resimulated.get("objective"),
            "stable": rl.stable, "wall_s": rl.wall_s,
            "note": f"the older default: a stated actuator torque-rate limit (a full swing takes >= {ramp:g} of the "
                    f"period); not the physical problem"}
