"""Upper bound on the closed-loop success probability under cargo noise, by stochastic dynamic programming (#13).

Physics
-------
Internal swimmer, rho = 0.2, eps = 0.7, joint-torque bound = peak torque of
alpha = 0.8 sin 2 pi t; cargo a = 5 um (L = 25 um) in water at 298.15 K beating
at 10 Hz: D_r = 1.47e-4 rad^2 and D_t = 7.9e-6 L^2 per period.  Target
(-2, 0.2) L (ahead), success = ending within 0.05 L, stopping on arrival.

Question
--------
What is the largest probability with which ANY feedback law can bring the
swimmer into the 0.05 L disc within a cycle budget, choosing each cycle among
the gaits at the torque bound?  Value iteration on the cycle-map plant
(``swimoc.planning.reachability``; state = target position in the body frame)
for three control sets, each with the idle control (actuation off):

* ``sine``: the planning family's extremes (straight, ccw, cw; the pursuit law's set);
* ``union``: those plus the OCP optima (thrust 2.5e-3 L/cycle, turn 7.1e-4 rad/cycle);
* ``relaxed``: ``union`` plus a fictitious gait that swims at the thrust optimum's
  speed AND turns at the turn optimum's rate (either sense) -- no gait does both,
  so this bounds every gait mix of the bound.

The headline budget is 2540 cycles (twice the straight sine gait's nominal
trip, the pursuit law's give-up limit).  Steps:

* ``bound``: the three sets at h = 0.02 L, decisions every 8 cycles, budgets to
  5080 cycles; maps of P over start positions;
* ``convergence``: the relaxed set under grid spacing, decision interval,
  quadrature nodes, domain radius and boundary value changes;
* ``sweep``: the relaxed bound vs a noise scale factor (both noises, D_r alone,
  D_t alone): where 90 % becomes reachable.  At first order the internal
  swimmer's per-cycle motion scales with torque^2, and (time rescaling)
  scaling the motion by s is the same as scaling the noise by 1/s at a budget
  of the same nominal trips: the top axis gives the torque factor 1/sqrt(kappa);
* ``policy``: the union set's DP policy on the cycle-map plant (Monte Carlo)
  and, with ``--full-seeds N``, on the full model (Euler-Maruyama, 16 steps per
  period) over N seeds.

Run (from the project root; ``bound`` + ``convergence`` + ``sweep`` ~40 min on
a shared core, ``policy`` with 20 full-model seeds ~30 min; run them side by side)::

    nice python problems/plan_reachability.py --only bound convergence sweep
    nice python problems/plan_reachability.py --only policy --full-seeds 20
    python problems/plan_reachability.py --plot-only

Writes ``results/planning/reachability/{bound.npz,bound.json,convergence.json,
sweep.json,policy.json,reachability.png}``.

Expect: see ``results/planning/reachability/*.json`` and results/README.md; the
bound at 2540 cycles is far below 90 % for every set.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from swimoc.params import Params
from swimoc.planning.execute import Noise
from swimoc.planning.problem import Target
from swimoc.planning.reachability import Controls, ReachOptions, policy_monte_carlo, policy_run, solve_reachability
from swimoc.products import ProblemScript, Step, stderr_logger
from swimoc.products.store import load_arrays, save_arrays, write_json

ROOT = Path(__file__).resolve().parents[1]
TARGET = (-2.0, 0.2)
BUDGET = 2540
MAIN = ReachOptions(tol=0.05, budget=BUDGET, step=8, h=0.02, radius=2.4)

log = stderr_logger("plan_reachability")


def _setup():
    """Parameters, noise and the three control sets (each with idle)."""
    from swimoc.planning.library import ocp_library, sine_library

    P = Params.paper(0.2, 0.7)
    noise = Noise.from_cargo(5e-6, 25e-6, 10.0, 298.15)
    sine = Controls.from_library(sine_library(P))
    files = [ROOT / "results" / f"internal_{k}" / "optimal_gait.npz" for k in ("thrust", "turn")]
    ocp = Controls.from_library(ocp_library(P, *files), idle=False, prefix="ocp_")
    union = sine.union(ocp)
    th = list(ocp.names).index("ocp_thrust")
    u = float(np.max(np.abs(ocp.dphi)))
    fict = Controls(("fictitious_thrust_ccw", "fictitious_thrust_cw"), np.array([ocp.dQ[th], ocp.dQ[th]]),
                    np.array([u, -u]))
    return P, noise, {"sine": sine, "union": union, "relaxed": union.union(fict)}, files


def _p(R, budget=BUDGET) -> float:
    return float(R.probability(np.array(TARGET), budget))


def compute_bound(args) -> Path:
    """The three sets at the main discretisation: P at the start vs budget, and P maps at 1270/2540/5080."""
    P, noise, sets, files = _setup()
    budgets = tuple(range(254, 5081, 254))
    arrays, meta = {}, {"target": TARGET, "budget": BUDGET, "noise": noise.to_dict(), "sets": {},
                        "ocp_source": [str(f.relative_to(ROOT)) for f in files]}
    for name, ctl in sets.items():
        R = solve_reachability(ctl, noise, replace(MAIN, budget=5080, record=budgets))
        s = R.summary(TARGET)
        meta["sets"][name] = s
        log(f"{name}: P(start) = {dict(zip(s['budgets'], np.round(s['probability'], 3)))} ({R.wall_s:.0f} s)")
        for b in (1270, 2540, 5080):
            i = int(np.flatnonzero(R.budgets >= b)[0])
            arrays[f"{name}_V{b}"] = R.values[i].astype(np.float32)
        arrays["x"] = R.x
        # P vs start distance for bearings of the target 0 (ahead), 30, 60, 90, 180 deg from the direction of travel
        d = np.linspace(0.05, 2.3, 46)
        for deg in (0, 30, 60, 90, 180):
            a = math.radians(deg)
            r = np.column_stack([-d * math.cos(a), d * math.sin(a)])
            arrays[f"{name}_dist_{deg}"] = R.probability(r, int(R.budgets[int(np.flatnonzero(R.budgets >= BUDGET)[0])]))
        arrays["dist"] = d
    return save_arrays(args.out / "bound.npz", arrays, meta)


def compute_convergence(args) -> Path:
    """The relaxed bound at 2540 cycles under changes of each discretisation parameter."""
    _, noise, sets, _ = _setup()
    ctl = sets["relaxed"]
    cases = {"main": MAIN, "h=0.04": replace(MAIN, h=0.04), "h=0.01": replace(MAIN, h=0.01),
             "step=16": replace(MAIN, step=16), "step=4": replace(MAIN, step=4),
             "h=0.04,rot_nodes=5": replace(MAIN, h=0.04, rot_nodes=5),
             "h=0.04,radius=3.0": replace(MAIN, h=0.04, radius=3.0),
             "h=0.04,boundary=1": replace(MAIN, h=0.04, boundary=1.0)}
    if args.quick_convergence:
        cases = {k: v for k, v in cases.items() if "0.01" not in k and "step=4" not in k}
    out = {}
    for name, o in cases.items():
        R = solve_reachability(ctl, noise, o)
        out[name] = {"probability": _p(R, R.budgets[-1]), "options": o.to_dict(), "wall_s": R.wall_s}
        log(f"convergence {name}: {out[name]['probability']:.4f} ({R.wall_s:.0f} s)")
    c = {k: v["probability"] for k, v in out.items()}
    est = {"grid_h": abs(c.get("h=0.01", c["main"]) - c["main"]),
           "step": abs(c.get("step=4", c["main"]) - c["main"]),
           "rot_nodes": abs(c["h=0.04,rot_nodes=5"] - c["h=0.04"]),
           "radius": abs(c["h=0.04,radius=3.0"] - c["h=0.04"]),
           "boundary": abs(c["h=0.04,boundary=1"] - c["h=0.04"])}
    # the bound: the main value plus every measured change (each taken in the unfavourable sense)
    # plus the decision-interval trend extrapolated to one cycle (the step halving's change once more)
    bound = c["main"] + sum(est.values()) + est["step"]
    return write_json(args.out / "convergence.json",
                      {"set": "relaxed", "budget": BUDGET, "cases": out, "changes": est,
                       "bound_with_error": bound,
                       "note": "bound_with_error = main + the sum of every measured change (unfavourable sense) "
                               "+ the step-halving change once more (decisions every cycle)"})


def compute_sweep(args) -> Path:
    """The relaxed bound (h = 0.04, step 16) vs noise scale factors, at 2540 cycles."""
    _, noise, sets, _ = _setup()
    ctl = sets["relaxed"]
    o = replace(MAIN, h=0.04, step=16)
    kappas = (0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 1.0)
    out = {"kappa": list(kappas), "options": o.to_dict(), "set": "relaxed", "budget": BUDGET}
    for label in ("both", "D_r_only", "D_t_only"):
        vals = []
        for k in kappas:
            nz = Noise(noise.D_r * (k if label != "D_t_only" else 1.0), noise.D_t * (k if label != "D_r_only" else 1.0))
            R = solve_reachability(ctl, nz, o)
            vals.append(_p(R, R.budgets[-1]))
            log(f"sweep {label} kappa={k}: {vals[-1]:.3f}")
        out[label] = vals
    return write_json(args.out / "sweep.json", out)


def compute_policy(args) -> Path:
    """The union set's DP policy: Monte Carlo on the cycle-map plant, and on the full model (``--full-seeds``)."""
    P, noise, sets, _ = _setup()
    ctl = sets["union"]
    R = solve_reachability(ctl, noise, replace(MAIN, keep_policy=True))
    out = {"set": "union", "dp_value": _p(R), "options": R.options.to_dict(), "noise": noise.to_dict(),
           **ctl.to_dict()}
    out["cycle_map_plant"] = policy_monte_carlo(R, TARGET, trials=2000, seed=0)
    log(f"policy: DP {out['dp_value']:.3f}, cycle-map plant {out['cycle_map_plant']}")
    runs = []
    for s in range(args.full_seeds):
        t0 = time.perf_counter()
        r = policy_run(R, P, Target(*TARGET), noise, seed=s, steps_per_period=args.steps_per_period)
        runs.append(r.summary())
        log(f"full model seed {s}: success {r.success}, error {r.pose_error['position']:.3f} L, "
            f"{r.cycles} cycles ({time.perf_counter() - t0:.0f} s)")
        out["full_model"] = {"success_rate": float(np.mean([q["success"] for q in runs])), "trials": len(runs),
                             "steps_per_period": args.steps_per_period, "runs": runs}
        write_json(args.out / "policy.json", out)  # after every seed: a long run can be inspected
    return write_json(args.out / "policy.json", out)


def plot(args) -> Path:
    """Four panels: P vs budget, the P map, P vs start distance, P vs noise scale."""
    from swimoc.plotting.style import new_figure, savefig

    arrays, meta = load_arrays(args.out / "bound.npz")
    sweep = json.loads((args.out / "sweep.json").read_text()) if (args.out / "sweep.json").exists() else None
    fig = new_figure(11, 8.5)
    ax = fig.subplots(2, 2)
    for name, s in meta["sets"].items():
        ax[0, 0].plot(s["budgets"], s["probability"], "o-", ms=3, label=name)
    ax[0, 0].axhline(0.9, color="k", ls=":", lw=1)
    ax[0, 0].axvline(BUDGET, color="0.6", lw=1)
    ax[0, 0].set(xlabel="cycle budget", ylabel="max P(reach 0.05 L disc)", ylim=(0, 1),
                 title=f"DP bound from target {TARGET} (body frame)")
    ax[0, 0].legend(fontsize=8)
    x = arrays["x"]
    im = ax[0, 1].pcolormesh(x, x, arrays["relaxed_V2540"].T, vmin=0, vmax=1, shading="auto", cmap="viridis")
    ax[0, 1].contour(x, x, arrays["relaxed_V2540"].T, levels=[0.5, 0.9], colors=["w", "r"], linewidths=1)
    ax[0, 1].plot(*TARGET, "r*", ms=10)
    ax[0, 1].set(aspect="equal", xlabel="target x (body frame) [L]", ylabel="target y [L]",
                 title="relaxed set, 2540 cycles (contours 0.5, 0.9); swims to -x")
    fig.colorbar(im, ax=ax[0, 1])
    for deg, ls in zip((0, 30, 60, 90, 180), ("-", "--", "-.", ":", (0, (1, 3)))):
        ax[1, 0].plot(arrays["dist"], arrays[f"relaxed_dist_{deg}"], ls=ls, color="C2", label=f"relaxed {deg} deg")
        ax[1, 0].plot(arrays["dist"], arrays[f"sine_dist_{deg}"], ls=ls, color="C0", label=f"sine {deg} deg")
    ax[1, 0].axhline(0.9, color="k", ls=":", lw=1)
    ax[1, 0].set(xlabel="start distance to the target [L]", ylabel="P within 2540 cycles", ylim=(0, 1.02),
                 title="by bearing of the target from the direction of travel")
    ax[1, 0].legend(fontsize=6, ncol=2)
    if sweep:
        k = np.array(sweep["kappa"])
        for label in ("both", "D_r_only", "D_t_only"):
            ax[1, 1].semilogx(k, sweep[label], "o-", ms=3, label=label)
        ax[1, 1].axhline(0.9, color="k", ls=":", lw=1)
        ax[1, 1].set(xlabel="noise scale kappa (1 = 5 um cargo, 298 K)", ylabel="relaxed bound, 2540 cycles",
                     ylim=(0, 1.02), title="torque factor for kappa (first order): 1/sqrt(kappa)")
        ax[1, 1].legend(fontsize=8)
    return savefig(fig, args.out / "reachability.png")


def _add_arguments(ap) -> None:
    ap.add_argument("--full-seeds", type=int, default=0, help="full-model seeds of the DP policy (step 'policy')")
    ap.add_argument("--steps-per-period", type=int, default=16)
    ap.add_argument("--quick-convergence", action="store_true", help="skip the h = 0.01 and step = 4 cases")


#: The script's steps (the plot reads bound.npz and, when present, sweep.json).
SCRIPT = ProblemScript(name="plan_reachability", description="DP upper bound on closed-loop success under noise.",
                       steps=(Step("bound", compute_bound, plot), Step("convergence", compute_convergence, None),
                              Step("sweep", compute_sweep, None), Step("policy", compute_policy, None)),
                       default_out=ROOT / "results" / "planning" / "reachability", add_arguments=_add_arguments)


def main(argv=None) -> int:
    """Compute (unless --plot-only), store and draw; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
