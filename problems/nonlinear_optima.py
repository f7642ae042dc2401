"""Optimal gaits of the geometrically nonlinear tail, and whether the linear model's optima stay optimal.

Physics
    The gait OCPs of swimoc (a periodic torque ``|tau~(t)| <= tau_max``, the objective per period) posed on
    the geometrically nonlinear tail (``GaitOCP(model='nonlinear')``: inextensible Kirchhoff filament,
    resistive-force drag, no small-deflection approximation; swimoc.physics.nonlinear):

    * ``thrust_eps10``, ``thrust_eps0p4``: external swimmer, rho = 0.15, the physical problem (torque bound
      only; phase transcription: piecewise-constant torque with free switch times, 2 stroke families, whose
      best member is the symmetric square wave for both models; ``thrust3_eps0p4``: 3 families, unequal
      strokes allowed);
    * ``lateral_eps0p4``: external swimmer, sideways displacement.  The problem with the torque bound alone
      has no optimum (its value grows as the torque may switch faster, results/external_lateral/
      bandwidth.json), so this is the bandwidth-limited problem the linear lateral uses: an actuator
      torque-rate limit, a full swing takes >= 0.05 of the period (``TorqueRate(ramp=0.05)``);
    * ``turn``: internal swimmer, rho = 0.2, eps = 0.7, net cargo rotation per cycle, under the default
      actuator rate limit ``TorqueRate()`` (ramp 0.05), |alpha| <= 1.2.

    tau_max is the peak torque of the reference sinusoid on the linear model (the CLI's default bound), the
    same for both models, so both optimise the same actuator.
Question
    What are the optima on the nonlinear tail, how do they compare with the best sinusoid of the nonlinear
    model and with the linear model's optimum re-simulated on the nonlinear tail (does the linear optimum
    stay optimal)?  Every optimum is re-simulated independently on the nonlinear tail (more modes; mapped or
    switch-aligned collocation) with its error estimate.
How to run
    PYTHONPATH=. python problems/nonlinear_optima.py [--only thrust_eps10,turn]   (~5 min on 2 cores)
    PYTHONPATH=. python problems/nonlinear_optima.py --plot-only
Output
    results/nonlinear/optima_<case>.{npz,json} (the problem solved, status, objective, re-simulation, best
    sinusoid, linear optimum on both models), optima_<case>.png (the optimal torques), optima.md (the table
    of every stored case).
What to expect
    At eps = 0.4 the nonlinear optima differ from the linear ones by about a per cent and the linear optima
    stay within a per cent of optimal on the nonlinear tail; at eps = 10 the deflections are large and the
    linear optimum loses more.  The internal turn is the most sensitive: the linear optimum keeps only
    about 60 % of its linear-model turn on the nonlinear tail (results/nonlinear/linear_optima.md).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from swimoc.io import load_arrays, save_arrays
from swimoc.ocp import GaitOCP
from swimoc.ocp.options import DirectCollocation, PhaseCollocation, TorqueRate
from swimoc.params import Params
from swimoc.plotting import new_figure, savefig
from swimoc.products import ProblemScript, Step, stored_text_report
from swimoc.registry import reference_torque

OUT = Path(__file__).resolve().parents[1] / "results" / "nonlinear"

#: Tail modes of the linear model's OCP (cheap; at eps = 10 its optimum needs more than 4 to re-simulate within
#: tolerance).
LINEAR_MODES = 8
#: (swimmer, objective, rho, eps, torque-rate ramp or None, modes of the nonlinear OCP)
CASES = {
    "thrust_eps0p4": ("external", "thrust", 0.15, 0.4, None, 4),
    "thrust_eps10": ("external", "thrust", 0.15, 10.0, None, 4),
    "thrust3_eps0p4": ("external", "thrust", 0.15, 0.4, None, 4),
    "lateral_eps0p4": ("external", "lateral", 0.15, 0.4, 0.05, 4),
    "turn": ("internal", "turn", 0.2, 0.7, 0.05, 4),
}


def method_for(name: str):
    """The transcription of case ``name`` (the same for both models)."""
    if CASES[name][4] is None:
        # 2 stroke families (square1, square2, mixed2); thrust3_: 3 families (mixed3 holds unequal strokes)
        return PhaseCollocation(strokes=3 if name.startswith("thrust3") else 2, per_phase=6, keep=1,
                                transitions=False)
    return DirectCollocation(intervals=40)


def problem(name: str, model: str) -> GaitOCP:
    """The OCP of case ``name`` on ``model`` (the linear model with :data:`LINEAR_MODES` modes)."""
    swimmer, objective, rho, eps, ramp, modes = CASES[name]
    modes = LINEAR_MODES if model == "linear" else modes
    p = Params.paper(rho, eps)
    return GaitOCP(swimmer, p, objective, tau_max=reference_torque(swimmer, p), nodes=modes, model=model,
                   torque_rate=None if ramp is None else TorqueRate(ramp=ramp))


def on_nonlinear(name: str, lin, nl_problem: GaitOCP) -> dict:
    """The linear optimum's torque re-simulated on the nonlinear tail (more modes, error estimate)."""
    from swimoc.ocp.switched_check import switched_check
    from swimoc.ocp.validate import resimulate

    modes = nl_problem.nodes + 4
    if CASES[name][4] is None:  # piecewise-constant torque: switch-aligned collocation
        orb = switched_check(nl_problem, lin.knots, lin.tau_knots, modes)
        est = orb.result.error_estimate
        return {"objective": orb.objective, "dQ": [float(v) for v in orb.dQ], "dphi": float(orb.result.dphi),
                "error_estimate": float(est), "modes": modes, "method": "switch-aligned collocation"}
    out = resimulate(nl_problem, method_for(name), lin.gait, dict(lin.samples), np.asarray(lin.t),
                     {"dQ": lin.dQ, "dphi": lin.dphi, "objective": lin.objective_value})
    if "objective" not in out:
        return {"objective": float("nan"), "status": out.get("status", "re-simulation failed")}
    return {"objective": float(out["objective"]), "dQ": out["dQ"], "dphi": out["dphi"],
            "error_estimate": out.get("orbit_error_estimate"), "modes": out.get("discretisation", {}).get("modes"),
            "method": out.get("method")}


def case(name: str) -> tuple[dict, dict]:
    """Solve case ``name`` on both models; re-simulate the linear optimum on the nonlinear tail."""
    print(f"[{name}] nonlinear OCP ...", file=sys.stderr, flush=True)
    nl_pr = problem(name, "nonlinear")
    nl = nl_pr.solve(method_for(name))
    print(f"[{name}] nonlinear: {nl.return_status} {nl.objective_value:.6g} ({nl.wall_s:.0f} s)", file=sys.stderr)
    lin = problem(name, "linear").solve(method_for(name))
    print(f"[{name}] linear: {lin.return_status} {lin.objective_value:.6g} ({lin.wall_s:.0f} s)", file=sys.stderr)
    d_nl, d_lin = nl.to_dict(), lin.to_dict()
    rec = {"problem_solved": d_nl["problem_solved"], "problem": d_nl["problem"], "method": d_nl["method"],
           "nonlinear": {"success": nl.success, "return_status": nl.return_status, "message": nl.message,
                         "objective": nl.objective_value, "iterations": nl.iterations, "wall_s": nl.wall_s,
                         "resimulated": d_nl.get("resimulated"), "baseline": d_nl.get("baseline"),
                         "ratio_vs_baseline": nl.ratio_vs_baseline, "start_used": nl.start_used},
           "linear": {"success": lin.success, "return_status": lin.return_status, "objective": lin.objective_value,
                      "modes": lin.problem.nodes, "message": lin.message,
                      "problem_solved": d_lin["problem_solved"], "baseline": d_lin.get("baseline")}}
    arrays = {}
    if nl.success:
        arrays[f"{name}_t_nonlinear"] = np.asarray(nl.t)
        arrays[f"{name}_tau_nonlinear"] = np.asarray(nl.samples["tau"])
    if lin.success:
        arrays[f"{name}_t_linear"] = np.asarray(lin.t)
        arrays[f"{name}_tau_linear"] = np.asarray(lin.samples["tau"])
        rec["linear_on_nonlinear"] = on_nonlinear(name, lin, nl_pr)
        if nl.success:
            rec["linear_optimum_fraction"] = rec["linear_on_nonlinear"]["objective"] / nl.objective_value
    return rec, arrays


def table(cases: dict) -> str:
    """The Markdown table of the stored cases."""
    rows = ["| case | eps | problem | modes nl/lin | nonlinear optimum | re-sim (error est.) | best sine (nonlinear) | "
            "ratio | linear optimum (linear model) | linear optimum on nonlinear (error est.) | fraction of optimum |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in cases.items():
        n, lo = r["nonlinear"], r.get("linear_on_nonlinear") or {}
        rs = n.get("resimulated") or {}
        base = (n.get("baseline") or {}).get("objective")
        prob = "torque bound only" if r["problem"]["torque_rate"] is None else \
            f"rate limit ramp {r['problem']['torque_rate']['ramp']:g}"
        opt = f"{n['objective']:.5g}" if n["success"] else f"FAILED ({n['return_status']})"
        est = rs.get("orbit_error_estimate")
        if est is None and "error estimate" in str(rs.get("method", "")):
            est = float(str(rs["method"]).split("error estimate ")[1].split(" ")[0])
        rsim = f"{rs['objective']:.5g} ({est if est is None else format(est, '.1g')})" \
            if rs.get("objective") is not None else "–"
        lon = f"{lo['objective']:.5g} ({lo.get('error_estimate') or float('nan'):.1g})" if lo else "–"
        frac = f"{r['linear_optimum_fraction']:.4f}" if "linear_optimum_fraction" in r else "–"
        lin_opt = f"{r['linear']['objective']:.5g}" if r["linear"]["success"] else \
            f"FAILED ({r['linear']['return_status']})"
        rows.append(f"| {name} | {r['problem']['params']['eps']:g} | {prob} | {r['problem']['nodes']}/"
                    f"{r['linear'].get('modes', '?')} | {opt} | {rsim} | "
                    f"{base if base is None else format(base, '.5g')} | {n['ratio_vs_baseline']:.3f} | "
                    f"{lin_opt} | {lon} | {frac} |")
    return "\n".join(rows) + "\n"


def _stem(args, name: str) -> Path:
    return args.out / f"optima_{name}"


def _write_table(out: Path) -> Path:
    cases = {}
    for name in CASES:
        path = out / f"optima_{name}.json"
        if path.exists():
            cases[name] = load_arrays(out / f"optima_{name}")[1]["case"]
    md = out / "optima.md"
    md.write_text("# Optimal gaits on the nonlinear tail (problems/nonlinear_optima.py)\n\n"
                  "Objective per period (thrust, lateral: tail lengths; turn: rad).  Local optima of the "
                  "discretised problems, the best of the starts tried; each JSON states the problem solved.\n\n"
                  + table(cases))
    return md


def compute(args, name: str) -> Path:
    """Solve case ``name`` (both models), store it, rewrite the table."""
    rec, arrays = case(name)
    rec = json.loads(json.dumps(rec, default=float))
    path = save_arrays(_stem(args, name), arrays or {"empty": np.zeros(0)}, {"case": rec, "name": name})
    _write_table(args.out)
    return path


def plot(args, name: str) -> Path:
    """The optimal torques of case ``name``, nonlinear and linear model (from the stored files)."""
    arrays, meta = load_arrays(_stem(args, name))
    fig = new_figure(5.0, 3.2)
    ax = fig.add_subplot(1, 1, 1)
    for model, style in (("nonlinear", "-"), ("linear", "--")):
        if f"{name}_t_{model}" in arrays:
            ax.plot(arrays[f"{name}_t_{model}"], arrays[f"{name}_tau_{model}"], style, label=f"{model} optimum")
    ax.set_title(f"{name}: optimal torque")
    ax.set_xlabel("t (periods)")
    ax.set_ylabel("tau~")
    ax.legend(fontsize=7)
    return savefig(fig, _stem(args, name).with_suffix(".png"))



def _step(name: str) -> Step:
    return Step(name, lambda a: compute(a, name), lambda a: plot(a, name))


#: The script: one step per case (solve both models, store; figure from the store), the table on stdout.
SCRIPT = ProblemScript(name="nonlinear_optima", description=__doc__.splitlines()[0],
                       steps=tuple(_step(n) for n in CASES), default_out=OUT, report=stored_text_report("optima.md"))


def main(argv=None) -> int:
    """Run the selected cases; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
