"""Studies of the internal swimmer's physical optimal-control problem (problems/internal_{turn,thrust}.py).

* :func:`entry`: the stored summary of one solve (success, objective, both stabilities, realisation);
* :func:`convergence_table`: the default's continuation over the pieces (its restricted control space,
  "the joint-angle rate piecewise constant on at most P pieces", vanishes as P grows), read off the
  result's convergence table, with the successive differences and the observed rate;
* :func:`extended`: the continuation taken one doubling further than the stored optimum;
* :func:`rate_limited`: the older default, the torque-rate limited problem, for reference.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from swimoc.ocp import DirectCollocation, TorqueRate

__all__ = ["entry", "convergence_table", "extended", "rate_limited", "MIN_RATE"]

#: Smallest observed rate (log2 of the ratio of successive differences) that is extrapolated.
MIN_RATE = 1.0


def entry(res) -> dict:
    """The stored summary of one solve (JSON-ready dict: success, objective, stability under the servo and
    open loop, realisation, convergence table, re-simulation checks)."""
    rs = res.resimulated
    d = {"formulation": res.formulation, "success": bool(res.success), "return_status": res.return_status,
         "message": res.message, "problem_solved": res.problem_solved, "realisation": res.realisation,
         "objective": res.objective_value, "ratio_vs_baseline": res.ratio_vs_baseline,
         "baseline_objective": res.baseline.objective if res.baseline is not None else None,
         "stable": res.stable, "floquet_multipliers": [[float(np.real(m)), float(np.imag(m))]
                                                        for m in (res.floquet_multipliers or ())],
         "open_loop_stability": dict(res.open_loop) if res.open_loop else None,
         "convergence": [r.to_dict() for r in res.convergence], "wall_s": res.wall_s,
         "method": res.method.to_dict()}
    if rs is not None:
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
        d1, d2 = out["differences"][-2:]
        if d1 * d2 > 0 and abs(d2) < abs(d1):
            p = math.log2(abs(d1 / d2))
            out["observed_rate"] = p
            if p >= MIN_RATE:
                out["extrapolated"] = J[-1] + d2 / (2.0 ** p - 1.0)
                out["remaining_relative"] = abs(out["extrapolated"] - J[-1]) / abs(out["extrapolated"])
            else:
                out["note"] = (f"the differences shrink at rate {p:.2g} < {MIN_RATE:g} per doubling: not in an "
                               f"asymptotic range, no extrapolation; the limit lies above the last level by at "
                               f"least its last difference")
        else:
            out["observed_rate"] = None
            out["note"] = ("the last two differences do not shrink: no rate; the limit lies above the last level "
                           "by at least its last difference")
    return out


def extended(problem, max_pieces: int) -> dict:
    """The default continued further, up to ``max_pieces`` (JSON-ready dict: the solve's success, status,
    objective, re-simulated objective, warnings, wall time, and its :func:`convergence_table`)."""
    res = problem.solve(replace(problem.physical_method(), max_pieces=max_pieces))
    rs = res.resimulated or {}
    return {"max_pieces": max_pieces, "success": bool(res.success), "return_status": res.return_status,
            "objective": res.objective_value, "resimulated_objective": rs.get("objective"),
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
