"""Do the linear model's optimal gaits stay good on the geometrically nonlinear tail?

Physics
    The optimal-control results of swimoc (results/external_thrust, external_lateral, internal_turn,
    internal_thrust) are gaits optimised on the paper's linear tail model under a torque bound tau_max,
    compared there with the best sinusoidal angle gait of the same peak torque: torque gaits tau~(t)
    (external swimmer), joint-angle gaits alpha(t) realised by a servo (internal swimmer, the angle
    formulation).  Here the same gaits, realised the same way (torque drive, or angle drive for the
    servo), drive the geometrically nonlinear tail (swimoc.physics.nonlinear), and the best sinusoids
    (angle drive) are re-simulated on it as well.
Question
    Is the linear optimum still better than the sinusoid when the tail is exact, and by how much does
    the linear model misjudge both?  (This is *not* the nonlinear optimum: that is
    problems/nonlinear_optima.py, GaitOCP(model='nonlinear').)
How to run
    PYTHONPATH=. python problems/nonlinear_linear_optima.py      (~1 min)
Output
    results/nonlinear/linear_optima.{json,md}
What to expect
    At the paper's eps (0.4, 0.7) the tail deflections are moderate and the objectives move by a few %,
    the ranking optimum > sinusoid is kept.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from swimoc.gaits.spec import gait_from_dict
from swimoc.gaits.spline import PeriodicSpline
from swimoc.io import write_json
from swimoc.products import ProblemScript, Step, stored_text_report
from swimoc.products.script import StepFailed
from swimoc.params import Params
from swimoc.physics.nonlinear.orbit import nonlinear_orbit
from swimoc.registry import make_model
from swimoc.solvers import periodic_orbit

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "nonlinear" / "linear_optima"
CASES = ("external_thrust", "external_lateral", "internal_turn", "internal_thrust")


def objective(name: str, orbit) -> float:
    """Objective per period as in results/ocp_table.md.

    thrust: head-first displacement along -e1 of the mean beat axis (internal swimmer: dQ turned into the
    frame of the cycle-mean cargo angle, as the optimiser reports it); lateral: |dQ.e2|; turn: |dphi|.
    """
    dQ = np.asarray(orbit.dQ, dtype=float)
    if orbit.model["swimmer"] == "internal":
        phi = np.asarray(orbit.sample("phi"), dtype=float)[:-1]
        m = float(np.mean(phi))
        dQ = np.array([np.cos(m) * dQ[0] + np.sin(m) * dQ[1], -np.sin(m) * dQ[0] + np.cos(m) * dQ[1]])
    if name.endswith("thrust"):
        return float(-dQ[0])
    if name.endswith("lateral"):
        return float(abs(dQ[1]))
    return float(abs(orbit.dphi))


def case(name: str) -> dict:
    """Linear optimum and best sinusoid of ``name``, each on the linear and the nonlinear tail."""
    s = json.loads((ROOT / "results" / name / "summary.json").read_text())
    prob = s["problem"]
    swimmer = prob["swimmer"]
    params = Params(**prob["params"])
    tau = gait_from_dict(s["gait"])
    sine = gait_from_dict(s["baseline"]["gait"])
    kw = {"phi_mean": prob.get("phi_mean") or 0.0} if swimmer == "external" else {}
    out = {"swimmer": swimmer, "eps": params.eps, "rho": params.rho, "tau_max": s["tau_max"],
           "objective": s["objective"]}
    guess_lin = guess_nl = None
    # how the stored optimum is realised: its open-loop torque, or (angle formulation, the internal default)
    # a servo on the joint angle alpha(t), which the stored gait then is
    opt_drive = "angle" if s.get("formulation") == "angle" else "torque"
    out["optimum_drive"] = opt_drive
    if swimmer == "internal" and opt_drive == "torque":
        # the joint angle of a torque drive is only weakly pinned (no joint spring): start both models from
        # the optimiser's own alpha(t), through its angle-driven orbit, so they find the orbit it optimised
        z = np.load(ROOT / "results" / name / "optimal_gait.npz")
        alpha = PeriodicSpline(z["opt_t"][:-1], z["opt_angle"][:-1])
        guess_lin = periodic_orbit(make_model(swimmer, params, "angle", 12), alpha, intervals=80)
        guess_nl = nonlinear_orbit(make_model(swimmer, params, "angle", 10, model="nonlinear"), alpha,
                                   intervals=80, estimate_error=False)
    for label, gait, drive in (("optimum", tau, opt_drive), ("sine", sine, "angle")):
        extra = {"intervals": 80, "guess": guess_lin if drive == "torque" else None} if swimmer == "internal" else {}
        lin = periodic_orbit(make_model(swimmer, params, drive, 12), gait, **extra, **kw)
        nl = nonlinear_orbit(make_model(swimmer, params, drive, 10, model="nonlinear"), gait, intervals=80,
                             guess=guess_nl if drive == "torque" else None, **kw)
        for what, orb in (("linear", lin), ("nonlinear", nl)):
            if not orb.success:
                raise StepFailed(f"{name}: the {label}'s {what} orbit is not converged ({orb.message}); the "
                                 f"optimum's switches need a switch-aligned mesh (not built here)")
        out[label] = {"linear": objective(name, lin), "nonlinear": objective(name, nl),
                      "torque_max_linear": float(lin.torque_max), "torque_max_nonlinear": float(nl.torque_max),
                      "nonlinear_error_estimate": float(nl.convergence["error_estimate"]),
                      "dQ_nonlinear": [float(v) for v in nl.dQ], "dphi_nonlinear": float(nl.dphi),
                      "dQ_linear": [float(v) for v in lin.dQ], "dphi_linear": float(lin.dphi),
                      "ocp_reported": s["objective_value"] if label == "optimum" else s["baseline"].get("objective")}
    out["ratio_linear"] = out["optimum"]["linear"] / out["sine"]["linear"]
    out["ratio_nonlinear"] = out["optimum"]["nonlinear"] / out["sine"]["nonlinear"]
    return out


def compute(args) -> Path:
    """Re-simulate every case; write JSON and a markdown table."""
    stem = args.out / OUT.name  # <out>/linear_optima.json, .md
    rows = {name: case(name) for name in CASES}
    write_json(stem.with_suffix(".json"), {"cases": rows, "note": "linear optima re-simulated on the nonlinear "
                                          "tail; NOT optima of the nonlinear model"})
    lines = ["# Linear-model optima re-simulated on the nonlinear tail", "",
             "Objective per period (thrust, lateral: tail lengths; turn: rad) of the gait optimised on the "
             "linear model (external: its torque; internal: its joint angle, servo-driven) and of the best "
             "sinusoid (angle gait), each simulated on the linear and on the "
             "geometrically nonlinear tail (10 modes, 80 intervals; error estimate in the JSON).  The sinusoid's "
             "peak torque on the nonlinear tail is given beside the bound (it is not re-optimised).", "",
             "| problem | eps | tau_max | optimum lin | optimum nonlin | sine lin | sine nonlin | sine peak torque nonlin "
             "| ratio lin | ratio nonlin |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in rows.items():
        lines.append(f"| {name} | {r['eps']:g} | {r['tau_max']:.4g} | {r['optimum']['linear']:.5g} | "
                     f"{r['optimum']['nonlinear']:.5g} | {r['sine']['linear']:.5g} | {r['sine']['nonlinear']:.5g} | "
                     f"{r['sine']['torque_max_nonlinear']:.4g} | {r['ratio_linear']:.3f} | {r['ratio_nonlinear']:.3f} |")
    stem.with_suffix(".md").write_text("\n".join(lines) + "\n")
    return stem.with_suffix(".md")



#: The script: one product (JSON + markdown table, no figure), the table on stdout.
SCRIPT = ProblemScript(name="nonlinear_linear_optima", description=__doc__.split("\n")[0],
                       steps=(Step("linear_optima", compute, None),),
                       default_out=OUT.parent, report=stored_text_report(OUT.with_suffix(".md").name))


def main(argv=None) -> int:
    """Re-simulate every case; write JSON and a markdown table. Returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
