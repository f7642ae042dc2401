"""Torque-bounded gaits optimised on the geometrically nonlinear tail, in a restricted 3-parameter family.

Physics
    External swimmer (rho = 0.15) driven by the external torque tau~(t) (torque / eps), bound
    |tau~| <= tau_max (tau_max: the peak torque of phi = sin 2 pi t on the linear model, the OCP default);
    the tail is swimoc.physics.nonlinear's geometrically exact one.
Problem solved (stated plainly)
    NOT the optimal-control problem of results/external_*: swimoc's GaitOCP does not yet take registry
    models.  Instead the torque is restricted to the family
        tau~(t) = tau_max * g(t) / max|g|,   g(t) = tanh(k (sin(2 pi t) + b sin(4 pi t + c)))
    (k: from sinusoidal (k -> 0) to square (k large) torque; b, c: a second harmonic that breaks the time
    symmetry), shifted to zero cycle mean and scaled to peak |tau~| = tau_max exactly, with the OCPs' torque-rate
    bound (a full swing in 5 % of the period) as a constraint, and the objective (thrust -dQ_x, or lateral dQ_y) is
    maximised over (log k, b, c) by Nelder-Mead from several starts: a local optimum of a restricted
    family.  Each optimum is compared with the best sinusoidal angle gait of the same peak torque on the
    nonlinear tail (bisection in the amplitude) and with the linear model's optimal torque gait
    re-simulated on the nonlinear tail (eps = 0.4: results/external_*; eps = 10: solved here with GaitOCP).
How to run
    PYTHONPATH=. python problems/nonlinear_restricted_optima.py     (~10 min on 2 cores)
Output
    results/nonlinear/restricted_optima.{json,md}
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from swimoc.gaits.expression import Expression
from swimoc.gaits.sinusoid import Sinusoid
from swimoc.gaits.spec import gait_from_dict
from swimoc.io import write_json
from swimoc.products import ProblemScript, Step, stored_text_report
from swimoc.params import Params
from swimoc.physics.nonlinear import NonlinearExternalSwimmer
from swimoc.physics.nonlinear.orbit import nonlinear_orbit
from swimoc.registry import reference_torque
from swimoc.solvers import SolverError

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "nonlinear" / "restricted_optima"
CASES = (("thrust", 10.0), ("thrust", 0.4), ("lateral", 0.4))
MODES, K = 8, 32


#: torque-rate bound of the OCPs (TorqueRate(ramp=0.05)): a full swing 2 tau_max in 5 % of the period
RAMP = 0.05


def torque_gait(tau_max: float, k: float, b: float, c: float) -> tuple[Expression, float]:
    """The restricted family (see module docs): zero cycle mean, peak |tau~| = tau_max (fine grid).

    Returns the gait and its peak rate over the OCPs' rate bound ``2 tau_max / RAMP`` (must be <= 1).
    """
    t = np.linspace(0.0, 1.0, 8001)[:-1]
    g = np.tanh(k * (np.sin(2 * np.pi * t) + b * np.sin(4 * np.pi * t + c)))
    mean = float(np.mean(g))
    scale = tau_max / float(np.max(np.abs(g - mean)))
    rate = float(np.max(np.abs(np.diff(np.append(g, g[0]))))) * t.size * scale
    text = f"({scale!r})*(tanh(({k!r})*(sin(2*pi*t) + ({b!r})*sin(4*pi*t + ({c!r})))) - ({mean!r}))"
    return Expression(text), rate / (2.0 * tau_max / RAMP)


def value(objective: str, dQ) -> float:
    """Thrust (head first, -dQ_x) or lateral displacement (+dQ_y) per period."""
    return float(-dQ[0]) if objective == "thrust" else float(dQ[1])


def best_sine(model_angle, tau_max: float, objective: str) -> dict:
    """Largest A with nonlinear peak torque <= tau_max (bisection), phi = A sin 2 pi t (thrust).

    For the lateral objective the sinusoid has no lateral displacement (symmetry): its value is 0.
    """
    lo, hi = 0.0, 4.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        o = nonlinear_orbit(model_angle, Sinusoid(mid), intervals=K, estimate_error=False)
        lo, hi = (mid, hi) if o.torque_max <= tau_max else (lo, mid)
    o = nonlinear_orbit(model_angle, Sinusoid(lo), intervals=K)
    return {"amplitude": lo, "objective": value(objective, o.dQ), "dQ": [float(v) for v in o.dQ],
            "torque_max": float(o.torque_max), "error_estimate": float(o.convergence["error_estimate"])}


def linear_optimum(objective: str, eps: float, p: Params, tau_max: float):
    """The linear model's optimal torque gait: stored (eps = 0.4) or solved now with GaitOCP."""
    if eps == 0.4:
        s = json.loads((ROOT / "results" / f"external_{objective}" / "summary.json").read_text())
        return gait_from_dict(s["gait"]), float(s["objective_value"]), "results/external_" + objective
    from swimoc.ocp import GaitOCP

    res = GaitOCP("external", p, objective=objective, tau_max=tau_max).solve()
    res.raise_for_status() if hasattr(res, "raise_for_status") else None
    return res.gait, float(res.objective_value), f"GaitOCP (linear), {res.return_status}"


def case(objective: str, eps: float) -> dict:
    """Restricted optimum on the nonlinear tail + both baselines."""
    p = Params.paper(0.15, eps)
    tau_max = reference_torque("external", p)
    mt = NonlinearExternalSwimmer(p, "torque", modes=MODES)
    ma = NonlinearExternalSwimmer(p, "angle", modes=MODES)
    evals, last = [], {"orbit": nonlinear_orbit(ma, Sinusoid(1.0), intervals=K, estimate_error=False)}

    def neg(x):
        gait, rate = torque_gait(tau_max, float(np.exp(x[0])), float(x[1]), float(x[2]))
        if rate > 1.0:  # the OCPs' torque-rate bound
            return 1.0 + rate
        try:  # warm start: the previous evaluation's orbit
            o = nonlinear_orbit(mt, gait, intervals=K, estimate_error=False, guess=last.get("orbit"))
        except (SolverError, ValueError):
            return 1.0
        last["orbit"] = o
        v = value(objective, o.dQ)
        evals.append(v)
        return -v

    starts = [(1.0, 0.4, 1.0), (1.0, -0.4, 1.0)] if objective == "lateral" else [(0.0, 0.0, 0.0), (1.5, 0.0, 0.0)]
    best = None
    for x0 in starts:
        r = minimize(neg, np.array(x0), method="Nelder-Mead", options={"xatol": 1e-3, "fatol": 1e-7, "maxfev": 60})
        if best is None or r.fun < best.fun:
            best = r
    k, b, c = float(np.exp(best.x[0])), float(best.x[1]), float(best.x[2])
    opt_gait, opt_rate = torque_gait(tau_max, k, b, c)
    opt = nonlinear_orbit(mt, opt_gait, intervals=K, guess=last.get("orbit"))
    sine = best_sine(ma, tau_max, objective)
    lin_gait, lin_value, lin_source = linear_optimum(objective, eps, p, tau_max)
    lin_on_nl = nonlinear_orbit(mt, lin_gait, intervals=80, guess=opt)
    return {
        "objective": objective, "eps": eps, "rho": 0.15, "tau_max": tau_max,
        "restricted_optimum": {"k": k, "b": b, "c": c, "objective": value(objective, opt.dQ), "rate_over_bound": opt_rate,
                               "dQ": [float(v) for v in opt.dQ], "torque_max": float(opt.torque_max),
                               "error_estimate": float(opt.convergence["error_estimate"]),
                               "nelder_mead": {"message": str(best.message), "evaluations": len(evals)}},
        "best_sine_nonlinear": sine,
        "linear_optimum": {"source": lin_source, "objective_on_linear": lin_value,
                           "objective_on_nonlinear": value(objective, lin_on_nl.dQ),
                           "torque_max_on_nonlinear": float(lin_on_nl.torque_max),
                           "error_estimate": float(lin_on_nl.convergence["error_estimate"])},
    }


def compute(args) -> Path:
    """All cases; JSON + markdown."""
    stem = args.out / OUT.name  # <out>/restricted_optima.json, .md
    rows = [case(o, e) for o, e in CASES]
    write_json(stem.with_suffix(".json"), {"cases": rows, "problem": "restricted 3-parameter torque family, "
                                          "Nelder-Mead local optimum; see the script's docstring"})
    lines = ["# Torque gaits optimised on the nonlinear tail (restricted family, local optima)", "",
             "tau~ = tau_max g / max|g|, g = tanh(k (sin 2 pi t + b sin(4 pi t + c))); Nelder-Mead over (log k, b, c). "
             "Not the optimal-control optimum: for that see optima.md (problems/nonlinear_optima.py, GaitOCP with model='nonlinear').", "",
             "| objective | eps | tau_max | restricted optimum (nonlinear) | k, b, c | best sine (nonlinear) | "
             "linear optimum on linear | linear optimum on nonlinear |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        o, s, lo = r["restricted_optimum"], r["best_sine_nonlinear"], r["linear_optimum"]
        lines.append(f"| {r['objective']} | {r['eps']:g} | {r['tau_max']:.4g} | {o['objective']:.5g} | "
                     f"{o['k']:.3g}, {o['b']:.3g}, {o['c']:.3g} | {s['objective']:.5g} (A = {s['amplitude']:.3g}) | "
                     f"{lo['objective_on_linear']:.5g} | {lo['objective_on_nonlinear']:.5g} |")
    stem.with_suffix(".md").write_text("\n".join(lines) + "\n")
    return stem.with_suffix(".md")



#: The script: one product (JSON + markdown table, no figure), the table on stdout.
SCRIPT = ProblemScript(name="nonlinear_restricted_optima", description=__doc__.split("\n")[0],
                       steps=(Step("restricted_optima", compute, None),),
                       default_out=OUT.parent, report=stored_text_report(OUT.with_suffix(".md").name))


def main(argv=None) -> int:
    """All cases; JSON + markdown. Returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
