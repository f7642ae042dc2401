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
    PYTHONPATH=. python problems/nonlinear_linear_optima.py      (~30 s)
Output
    results/nonlinear/linear_optima.{json,md}
What to expect
    At the paper's eps (0.4, 0.7) the ranking optimum > sinusoid is kept.  The external optima and the
    internal thrust gain 1-4 % on the nonlinear tail; the internal turn loses about 24 % (ratio to the
    sinusoid 3.02 -> 2.49).  The servo-driven internal optima need up to 0.1 % more joint torque there
    than the bound.  Nonlinear error estimates below 4e-4 (switch-aligned meshes).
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
from swimoc.physics.nonlinear.switching import switch_times, switched_mesh
from swimoc.registry import make_model
from swimoc.solvers import periodic_orbit

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "nonlinear" / "linear_optima"
CASES = ("external_thrust", "external_lateral", "internal_turn", "internal_thrust")
#: Graded collocation intervals per piece of the optimum's nonlinear orbit, on a mesh holding every switch
#: (even: the coarse companion of the error estimate keeps every switch too).
PER_PIECE = 8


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
    guess_nl = None
    # how the stored optimum is realised: its open-loop torque, or (angle formulation, the internal default)
    # a servo on the joint angle alpha(t), which the stored gait then is
    opt_drive = "angle" if s.get("formulation") == "angle" else "torque"
    out["optimum_drive"] = opt_drive
    if swimmer == "internal" and opt_drive == "torque":
        # the joint angle of a torque drive is only weakly pinned (no joint spring): start both models from
        # the optimiser's own alpha(t), through its angle-driven orbit, so they find the orbit it optimised
        z = np.load(ROOT / "results" / name / "optimal_gait.npz")
        alpha = PeriodicSpline(z["opt_t"][:-1], z["opt_angle"][:-1])
        guess_nl = nonlinear_orbit(make_model(swimmer, params, "angle", 10, model="nonlinear"), alpha,
                                   intervals=80, estimate_error=False)
    edges = switch_times(tau)
    out["optimum_pieces"] = int(edges.size - 1)
    for label, gait, drive in (("optimum", tau, opt_drive), ("sine", sine, "angle")):
        nl_mesh = {"mesh": switched_mesh(edges, PER_PIECE)} if label == "optimum" else {"intervals": 80}
        nl = nonlinear_orbit(make_model(swimmer, params, drive, 10, model="nonlinear"), gait,
                             guess=guess_nl if drive == "torque" else None, **nl_mesh, **kw)
        if label == "optimum":
            # the linear tail: the optimiser's own validation of the stored gait (spectral orbit or periodic
            # shooting across the switches, summary.json "resimulated"), exact at the switches
            rs = s["resimulated"]
            lin_obj, lin_tau = float(rs["objective"]), float(rs.get("torque_peak", rs["torque_max"]))
            lin_dQ, lin_dphi = [float(v) for v in rs["dQ"]], float(rs["dphi"])
            lin_method = rs["method"]
        else:
            extra = {"intervals": 80} if swimmer == "internal" else {}
            lin = periodic_orbit(make_model(swimmer, params, drive, 12), gait, **extra, **kw)
            if not lin.success:
                raise StepFailed(f"{name}: the {label}'s linear orbit is not converged ({lin.message})")
            lin_obj, lin_tau = objective(name, lin), float(lin.torque_max)
            lin_dQ, lin_dphi = [float(v) for v in lin.dQ], float(lin.dphi)
            lin_method = "swimoc.solvers.periodic_orbit, 12 modes" + (", 80 intervals" if extra else "")
        if not nl.success:
            raise StepFailed(f"{name}: the {label}'s nonlinear orbit is not converged ({nl.message})")
        out[label] = {"linear": lin_obj, "nonlinear": objective(name, nl),
                      "torque_max_linear": lin_tau, "torque_max_nonlinear": float(nl.torque_max),
                      "nonlinear_error_estimate": float(nl.convergence["error_estimate"]),
                      "dQ_nonlinear": [float(v) for v in nl.dQ], "dphi_nonlinear": float(nl.dphi),
                      "dQ_linear": lin_dQ, "dphi_linear": lin_dphi, "linear_method": lin_method,
                      "nonlinear_method": (f"swimoc.physics.nonlinear.nonlinear_orbit, 10 modes, "
                                           + (f"{PER_PIECE} graded intervals per piece between the "
                                              f"{edges.size - 1} pieces' switches" if label == "optimum"
                                              else "80 intervals")),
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
             "sinusoid (angle gait), each on the linear and on the geometrically nonlinear tail.  The optimum "
             "on the linear tail is the optimiser's own validation (summary.json `resimulated`); on the "
             "nonlinear tail it is the periodic orbit on a mesh holding every switch of its torque or kink of "
             f"its angle ({PER_PIECE} graded intervals per piece, 10 modes); the sinusoids: 80 intervals, "
             "10 modes.  Error estimates (nonlinear) in the JSON.  The peak torques on the nonlinear tail are "
             "given beside the bound (the gaits are not re-optimised: the nonlinear tail may need more "
             "torque).", "",
             "| problem | eps | tau_max | optimum lin | optimum nonlin | optimum peak torque nonlin | sine lin "
             "| sine nonlin | sine peak torque nonlin | ratio lin | ratio nonlin |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in rows.items():
        lines.append(f"| {name} | {r['eps']:g} | {r['tau_max']:.4g} | {r['optimum']['linear']:.5g} | "
                     f"{r['optimum']['nonlinear']:.5g} | {r['optimum']['torque_max_nonlinear']:.4g} | "
                     f"{r['sine']['linear']:.5g} | {r['sine']['nonlinear']:.5g} | "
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
