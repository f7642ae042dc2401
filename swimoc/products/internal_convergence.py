"""Studies of the internal swimmer's physical optimal-control problem (problems/internal_{turn,thrust}.py).

* :func:`entry`: the stored summary of one solve (success, objective, both stabilities, realisation);
* :func:`convergence_table`: the default angle formulation with more and more pieces (its restricted
  control space, "the joint-angle rate piecewise constant on at most P pieces", vanishes as P grows),
  with the successive differences and the observed rate;
* :func:`rate_limited`: the older default, the torque-rate limited problem, for reference.
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace

import numpy as np

from swimoc.ocp import DirectCollocation, TorqueRate

__all__ = ["PIECES", "entry", "convergence_table", "rate_limited"]

#: Pieces of the angle formulation's convergence table.
PIECES = (8, 16, 32)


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


def convergence_table(problem, pieces=PIECES) -> dict:
    """The default angle formulation of ``problem`` at each number of ``pieces`` (independent solves, the
    default's other settings).

    Returns
    -------
    dict
        ``rows`` (per P: success, objective, re-simulated objective and error, torque excess, both
        stabilities, wall time); from three successful rows the ``differences`` of the re-simulated
        objectives, the ``observed_rate`` ``log2(d1 / d2)`` (pieces doubled each step), the Richardson
        ``extrapolated`` limit and the ``remaining_relative`` gap of the finest row to it.
    """
    rows = []
    for P in pieces:
        res = problem.solve(replace(problem.physical_method(), pieces=P))
        rs = res.resimulated or {}
        rows.append({"pieces": P, "success": bool(res.success), "return_status": res.return_status,
                     "objective": res.objective_value, "resimulated_objective": rs.get("objective"),
                     "objective_error": rs.get("objective_error"), "bound_excess": rs.get("bound_excess"),
                     "stable": res.stable, "open_loop_stable": (res.open_loop or {}).get("stable"),
                     "intervals": res.nlp_size.get("intervals"), "wall_s": res.wall_s})
        print(f"[convergence] pieces {P}: {res.return_status}, objective {res.objective_value:.6g}",
              file=sys.stderr, flush=True)
    J = [r["resimulated_objective"] if r["success"] else None for r in rows]
    out = {"rows": rows, "measure": "re-simulated objective of the successful solves"}
    if all(v is not None for v in J) and len(J) >= 3:
        d1, d2 = J[1] - J[0], J[2] - J[1]
        out["differences"] = [d1, d2]
        if d1 * d2 > 0 and abs(d2) < abs(d1):
            p = math.log2(abs(d1 / d2))
            out["observed_rate"] = p
            out["extrapolated"] = J[2] + d2 / (2.0 ** p - 1.0)
            out["remaining_relative"] = abs(out["extrapolated"] - J[2]) / abs(out["extrapolated"])
        else:
            out["observed_rate"] = None
            out["note"] = "the differences do not shrink monotonically: no rate (local optima of the NLPs differ)"
    return out


def rate_limited(problem, ramp: float = 0.05) -> dict:
    """The torque-rate limited problem (``TorqueRate(ramp)``, ``DirectCollocation()``): the older default,
    for reference (JSON-ready dict)."""
    rl = replace(problem, torque_rate=TorqueRate(ramp=ramp)).solve(DirectCollocation())
    return {"problem_solved": rl.to_dict()["problem_solved"], "success": bool(rl.success),
            "objective": rl.objective_value, "resimulated_objective": rl.resimulated.get("objective"),
            "stable": rl.stable, "wall_s": rl.wall_s,
            "note": f"the older default: a stated actuator torque-rate limit (a full swing takes >= {ramp:g} of the "
                    f"period); not the physical problem"}
