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
  of the same nominal trips: the torque factor is 1/sqrt(kappa);
* ``policy``: the DP policy of ``--policy-set`` (sine or union) on the cycle-map
  plant (Monte Carlo) and, with ``--full-seeds N``, on the full model
  (Euler-Maruyama, ``--steps-per-period``) over N seeds;
* ``radius``: the relaxed bound for computational discs of radius 2.4 ... 4.2;
* ``budget``: union and relaxed values up to 20320 cycles (where 90 % is reached);
* ``long``: a set's DP (``--long-set``, h = 0.04, step 16, radius 3.6) to 50800
  (sine) / 20320 (union) cycles, its budget for 90 % ``B90`` and the policy at
  ``B`` = the first recorded budget >= (1 + ``--long-margin``) B90, played on the
  cycle-map plant and on the full model for ``--full-seeds`` seeds, split over
  processes by ``--part K/N``, stored after every seed; ``long_merge`` joins the
  parts into ``policy_long.json`` (sine) / ``policy_long_union.json``, with
  ``complete`` false while seeds are missing;
* ``summary``: the headline numbers from the stored files (bound with error,
  90 % thresholds, the policies' and the pursuit law's rates).

Run (from the project root; ``bound`` + ``convergence`` + ``sweep`` ~40 min on
a shared core, ``policy`` with 20 full-model seeds ~30 min; run them side by side)::

    nice python problems/plan_reachability.py --only bound,sweep
    nice python problems/plan_reachability.py --only convergence
    nice python problems/plan_reachability.py --only radius,budget
    nice python problems/plan_reachability.py --only policy --policy-set sine --full-seeds 20
    nice python problems/plan_reachability.py --only policy --policy-set union --steps-per-period 128 --full-seeds 20
    nice python problems/plan_reachability.py --only long --no-plot --full-seeds 20 --part 0/2   # and --part 1/2 beside it
    nice python problems/plan_reachability.py --only long --no-plot --long-set union --steps-per-period 128 --full-seeds 20 --part 0/2
    python problems/plan_reachability.py --only long_merge --full-seeds 20 [--long-set union]
    python problems/plan_reachability.py --only summary && python problems/plan_reachability.py --only bound --plot-only

The OCP gaits need 128 time steps per period in the full model (at 16 the
thrust optimum swims backwards and the turn optimum turns 25x too fast the
wrong way: ``time_step_check`` in ``policy_union.json`` holds the check).

Writes ``results/planning/reachability/{bound.npz,bound.json,convergence.json,summary.json,
sweep.json,policy_{sine,union}.json,policy_long[_union][.partKofN].json,reachability.png}``
(``summary`` reads the others).

Expect (measured; ``summary.json``): within 2540 cycles the DP value is 0.42 (sine), 0.65 (union),
0.725 (relaxed; bound with its discretisation error 0.735); 90 % needs noise x <= 0.38, or ~15000
cycles (union), 33024 (sine); the DP policy in the full model ends within 0.05 L in 11/20 (sine) and
13/20 (union) at 2540 cycles, and in 20/20 (sine, 16 steps/period) at 40640 cycles (B90 + 23 %; ~6 min on
two processes; arrival median 4062 cycles, max 22425); union at 19056 cycles (B90 15248 + 25 %): 18/20
(128 steps/period, ~22 min on two processes).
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
    files = [ROOT / "results" / "planning" / "library_gaits" / f"internal_{k}_rate_limited.npz"
             for k in ("thrust", "turn")]  # pinned (why: plan_closed_loop._ocp_library)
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
    out = {}
    for name, o in cases.items():
        R = solve_reachability(ctl, noise, o)
        out[name] = {"probability": _p(R, R.budgets[-1]), "options": o.to_dict(), "wall_s": R.wall_s}
        log(f"convergence {name}: {out[name]['probability']:.4f} ({R.wall_s:.0f} s)")
    return write_json(args.out / "convergence.json", {"set": "relaxed", "budget": BUDGET, "cases": out})


def _geometric_tail(values) -> float:
    """What a converging sequence still adds after its last value: ``d q / (1 - q)``, ``q`` the ratio of its last two changes.

    ``2 |d|`` when the changes do not shrink (q >= 1 or of mixed sign).
    """
    d1, d2 = values[-2] - values[-3], values[-1] - values[-2]
    q = d2 / d1 if d1 != 0 else math.inf
    return d2 * q / (1 - q) if 0 <= q < 1 else 2 * abs(d2)


def bound_with_error(cases: dict, radius: dict | None = None) -> dict:
    """The relaxed bound and its discretisation error from the convergence cases (and the radius study).

    Decisions every 16, 8, 4 cycles: the value grows as they get more frequent;
    the geometric continuation of the changes is added (two more halvings reach one
    cycle; the whole geometric tail is added).  The domain radius (2.4 ... 4.2,
    ``radius.json``): the value grows with it; the change from 2.4 to the largest
    radius plus its geometric tail is added.  Grid spacing (h halved) and
    quadrature (5 instead of 3 nodes) changes are added in absolute value.  The
    boundary value 1 is not used: with it the controller "succeeds" by leaving
    the domain (the value is ~1), so it brackets nothing.
    """
    c = {k: v["probability"] for k, v in cases.items()}
    steps = [c["step=16"], c["main"], c["step=4"]]
    err = {"step_4_to_1_extrapolated": _geometric_tail(steps), "grid_h": abs(c["h=0.01"] - c["main"]),
           "rot_nodes": abs(c["h=0.04,rot_nodes=5"] - c["h=0.04"])}
    if radius:
        p = radius["probability"]
        err["radius"] = abs(p[-1] - p[0]) + abs(_geometric_tail(p))
    else:
        err["radius"] = abs(c["h=0.04,radius=3.0"] - c["h=0.04"])
    return {"main": c["main"], "step=4": c["step=4"], "errors": err, "bound": c["step=4"] + sum(err.values()),
            "boundary_1_value_h0.04": c.get("h=0.04,boundary=1"),
            "note": "bound = value at decisions every 4 cycles + the listed errors (each in the unfavourable sense)"}


def compute_sweep(args) -> Path:
    """The relaxed bound (h = 0.04, step 16) vs noise scale factors, at 2540 cycles."""
    _, noise, sets, _ = _setup()
    ctl = sets["relaxed"]
    o = replace(MAIN, h=0.04, step=16)
    kappas = (0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 1.0)
    out = {"kappa": list(kappas), "options": o.to_dict(), "set": "relaxed", "budget": BUDGET,
           "note": "both: D_r and D_t times kappa; D_r_only: D_r times kappa, D_t as is; D_t_only: D_t times kappa"}
    for label in ("both", "D_r_only", "D_t_only"):
        vals = []
        for k in kappas:
            nz = Noise(noise.D_r * (k if label != "D_t_only" else 1.0), noise.D_t * (k if label != "D_r_only" else 1.0))
            R = solve_reachability(ctl, nz, o)
            vals.append(_p(R, R.budgets[-1]))
            log(f"sweep {label} kappa={k}: {vals[-1]:.3f}")
        out[label] = vals
    return write_json(args.out / "sweep.json", out)


def _time_step_check(P, ctl, steps_per_period: int, cycles: int = 24) -> dict:
    """Per-cycle motion of each control by the time stepper (last cycle of ``cycles``) vs its periodic orbit."""
    from swimoc.planning.execute import ScheduleState, run_schedule
    from swimoc.planning.result import Run

    out = {}
    for name, spec, q, dp in zip(ctl.names, ctl.specs, ctl.dQ, ctl.dphi):
        st = ScheduleState(c=None, pose=np.zeros(3), rng=None)
        cp = run_schedule("internal", P, [Run((), int(cycles), spec)], st, None, steps_per_period, (), steps_per_period)
        a, b = cp["cycle_poses"][-2], cp["cycle_poses"][-1]
        c, s = math.cos(a[2]), math.sin(a[2])
        d = b - a
        body = [c * d[0] + s * d[1], -s * d[0] + c * d[1]]
        out[name] = {"stepper_dQ": body, "stepper_dphi": float(d[2]), "orbit_dQ": q.tolist(), "orbit_dphi": float(dp),
                     "dQ_rel_error": float(np.hypot(*(np.array(body) - q)) / max(np.hypot(*q), 1e-300))}
    return out


def compute_budget(args) -> Path:
    """How long a budget 90 % would need: union and relaxed sets to 8 nominal trips (h = 0.04, step 16, radius 3.6)."""
    _, noise, sets, _ = _setup()
    budgets = tuple(range(1270, 20321, 1270))
    o = replace(MAIN, h=0.04, step=16, budget=20320, radius=3.6, record=budgets)
    out = {"budgets": list(budgets), "options": o.to_dict()}
    for name in ("union", "relaxed"):
        R = solve_reachability(sets[name], noise, o)
        out[name] = [_p(R, b) for b in budgets]
        log(f"budget {name}: {np.round(out[name], 3).tolist()} ({R.wall_s:.0f} s)")
    return write_json(args.out / "budget.json", out)


def compute_radius(args) -> Path:
    """Truncation of the domain: the relaxed bound at 2540 cycles for radius 2.4 ... 4.2 (h = 0.04, step 8)."""
    _, noise, sets, _ = _setup()
    out = {"radius": [2.4, 3.0, 3.6, 4.2], "options": replace(MAIN, h=0.04).to_dict(), "probability": []}
    for rad in out["radius"]:
        R = solve_reachability(sets["relaxed"], noise, replace(MAIN, h=0.04, radius=rad))
        out["probability"].append(_p(R))
        log(f"radius {rad}: {out['probability'][-1]:.4f} ({R.wall_s:.0f} s)")
    return write_json(args.out / "radius.json", out)


def compute_policy(args) -> Path:
    """A set's DP policy: Monte Carlo on the cycle-map plant, and on the full model (``--full-seeds``)."""
    P, noise, sets, _ = _setup()
    name = args.policy_set
    ctl = sets[name]
    if name == "relaxed":
        raise ValueError("policy-set: the relaxed set has fictitious controls that cannot be played")
    path = args.out / f"policy_{name}.json"
    R = solve_reachability(ctl, noise, replace(MAIN, keep_policy=True))
    out = {"set": name, "dp_value": _p(R), "options": R.options.to_dict(), "noise": noise.to_dict(),
           **ctl.to_dict()}
    out["cycle_map_plant"] = policy_monte_carlo(R, TARGET, trials=2000, seed=0)
    log(f"policy {name}: DP {out['dp_value']:.3f}, cycle-map plant {out['cycle_map_plant']}")
    out["time_step_check"] = _time_step_check(P, ctl, args.steps_per_period)
    log(f"time stepper at {args.steps_per_period} steps/period vs orbits: "
        f"{ {k: round(v['dQ_rel_error'], 4) for k, v in out['time_step_check'].items()} }")
    runs = []
    for s in range(args.full_seeds):
        t0 = time.perf_counter()
        r = policy_run(R, P, Target(*TARGET), noise, seed=s, steps_per_period=args.steps_per_period)
        runs.append(r.summary())
        log(f"full model seed {s}: success {r.success}, error {r.pose_error['position']:.3f} L, "
            f"{r.cycles} cycles ({time.perf_counter() - t0:.0f} s)")
        pos = np.array([q["pose_error"]["position"] for q in runs])
        out["full_model"] = {"success_rate": float(np.mean([q["success"] for q in runs])), "trials": len(runs),
                             "steps_per_period": args.steps_per_period, "position_error_median": float(np.median(pos)),
                             "runs": runs}
        write_json(path, out)  # after every seed: a long run can be inspected
    return write_json(path, out)


LONG_MAX = {"sine": 50800, "union": 20320}


def _long_dp(sets, noise, name: str):
    """The set's DP (h = 0.04, step 16, radius 3.6) to ``LONG_MAX`` cycles with its policy, and the budget for 90 %."""
    budgets = tuple(range(1270, LONG_MAX[name] + 1, 1270))
    o = replace(MAIN, h=0.04, step=16, radius=3.6, budget=LONG_MAX[name], record=budgets, keep_policy=True)
    R = solve_reachability(sets[name], noise, o)
    curve = [(int(b), _p(R, int(b))) for b in R.budgets]
    b90 = next((b for b, p in curve if p >= 0.9), None)
    return R, curve, b90


def _truncate(R, budget: int):
    """The time-dependent DP policy restricted to ``budget`` cycles (a whole number of steps): its first steps."""
    m = R.options.step
    if budget % m:
        raise ValueError(f"budget {budget!r} must be a multiple of the DP step {m}")
    return replace(R, options=replace(R.options, budget=int(budget)), policy=R.policy[: budget // m])


def _long_stem(name: str) -> str:
    """File stem of step 'long' for a control set: ``policy_long`` (sine), ``policy_long_union``."""
    return "policy_long" if name == "sine" else f"policy_long_{name}"


def _part(arg: str) -> tuple[int, int]:
    k, n = (int(v) for v in arg.split("/"))
    if not (n >= 1 and 0 <= k < n):
        raise ValueError(f"part must be K/N with 0 <= K < N, got {arg!r}")
    return k, n


def compute_long(args) -> Path:
    """The DP policy of ``--long-set`` at the budget where its DP value first reaches 0.9, plus ``--long-margin``.

    The DP (h = 0.04, step 16, radius 3.6) is solved to ``LONG_MAX`` cycles; its
    value vs budget is stored; the budget ``B`` is the first recorded budget at or
    above ``(1 + margin) B90``; the policy (time-dependent on the remaining budget)
    is played on the cycle-map plant (2000 trials) and on the full model for the
    seeds ``s < --full-seeds`` with ``s % N == K`` (``--part K/N``), written after
    every seed to ``policy_long.partKofN.json`` (``long_merge`` joins the parts).
    """
    P, noise, sets, _ = _setup()
    name = args.long_set
    k, n = _part(args.part)
    path = args.out / f"{_long_stem(name)}.part{k}of{n}.json"
    t0 = time.perf_counter()
    R, curve, b90 = _long_dp(sets, noise, name)
    if b90 is None:
        raise ValueError(f"long: the {name} DP value stays below 0.9 up to {LONG_MAX[name]} cycles")
    B = next(b for b, _ in curve if b >= (1 + args.long_margin) * b90)
    Rt = _truncate(R, B)
    out = {"set": name, "budget_for_90": b90, "margin": args.long_margin, "budget": B, "dp_value": _p(R, B),
           "dp_value_vs_budget": {"budgets": [b for b, _ in curve], "probability": [p for _, p in curve]},
           "dp_wall_s": R.wall_s, "options": R.options.to_dict(), "noise": noise.to_dict(), **sets[name].to_dict(),
           "part": [k, n], "seeds": [s for s in range(args.full_seeds) if s % n == k]}
    out["cycle_map_plant"] = policy_monte_carlo(Rt, TARGET, trials=2000, seed=0)
    log(f"long {name}: B90 {b90}, budget {B}, DP {out['dp_value']:.3f}, cycle-map plant {out['cycle_map_plant']}")
    out["time_step_check"] = _time_step_check(P, sets[name], args.steps_per_period)
    runs = []
    for s in out["seeds"]:
        t1 = time.perf_counter()
        r = policy_run(Rt, P, Target(*TARGET), noise, seed=s, steps_per_period=args.steps_per_period)
        runs.append(r.summary())
        log(f"long seed {s}: success {r.success}, error {r.pose_error['position']:.3f} L, "
            f"{r.cycles} cycles ({time.perf_counter() - t1:.0f} s)")
        out["full_model"] = {"steps_per_period": args.steps_per_period, "runs": runs,
                             "wall_s": time.perf_counter() - t0}
        write_json(path, out)  # after every seed: partial results survive
    return write_json(path, out)


def long_result(parts: list[dict], seeds: int) -> dict:
    """Join the parts of ``long``: success count, arrival cycles (median, max) of the successes, wall time."""
    runs = sorted((r for p in parts for r in p.get("full_model", {}).get("runs", [])), key=lambda r: r["seed"])
    ok = [r["cycles"] for r in runs if r["success"]]
    walls = [p.get("full_model", {}).get("wall_s", 0.0) for p in parts]
    return {"successes": len(ok), "finished": len(runs), "seeds": seeds, "complete": len(runs) == seeds,
            "success_rate": len(ok) / len(runs) if runs else None,
            "arrival_cycles_median": float(np.median(ok)) if ok else None,
            "arrival_cycles_max": int(max(ok)) if ok else None,
            "failed_cycles": [r["cycles"] for r in runs if not r["success"]],
            "position_error_median": float(np.median([r["pose_error"]["position"] for r in runs])) if runs else None,
            "wall_s_parts": walls, "wall_s_cpu_total": float(sum(r["wall_s"] for r in runs)), "runs": runs}


def compute_long_merge(args) -> Path:
    """``policy_long[_SET].json`` from the stored parts of ``long`` (whatever has finished: ``complete`` says if all)."""
    stem = _long_stem(args.long_set)
    files = sorted(args.out.glob(f"{stem}.part*of*.json"))
    if not files:
        raise ValueError(f"long_merge: no {stem}.part*.json files (run step 'long' with --long-set {args.long_set} first)")
    parts = [json.loads(f.read_text()) for f in files]
    head = {k: v for k, v in parts[0].items() if k not in ("full_model", "part", "seeds", "provenance")}
    head["parts"] = [str(f.name) for f in files]
    head["part_provenance"] = [p.get("provenance") for p in parts]
    head["full_model"] = {"steps_per_period": parts[0].get("full_model", {}).get("steps_per_period"),
                          **long_result(parts, args.full_seeds)}
    return write_json(args.out / f"{stem}.json", head)


def _crossing(x, y, level=0.9):
    """The first x (log-interpolated) where y falls below ``level`` going up in x (None if never)."""
    for i in range(1, len(x)):
        if y[i - 1] >= level > y[i]:
            t = (y[i - 1] - level) / (y[i - 1] - y[i])
            return float(math.exp(math.log(x[i - 1]) + t * (math.log(x[i]) - math.log(x[i - 1]))))
    return None


def compute_summary(args) -> Path:
    """Headline numbers from the stored products (no solves): bound with error, 90 % thresholds, policy rates."""
    def read(name):
        f = args.out / name
        return json.loads(f.read_text()) if f.exists() else None

    bound, conv, sweep = read("bound.json"), read("convergence.json"), read("sweep.json")
    out = {"target": TARGET, "budget": BUDGET, "tol": MAIN.tol}
    if bound:
        first = {k: int(np.flatnonzero(np.array(v["budgets"]) >= BUDGET)[0]) for k, v in bound["sets"].items()}
        out["dp_value"] = {k: v["probability"][first[k]] for k, v in bound["sets"].items()}
        out["dp_budget"] = {k: v["budgets"][first[k]] for k, v in bound["sets"].items()}
        out["dp_value_at_5080"] = {k: v["probability"][-1] for k, v in bound["sets"].items()}
    if (args.out / "bound.npz").exists():
        arrays, _ = load_arrays(args.out / "bound.npz")
        d = arrays["dist"]
        out["distance_for_90_ahead"] = {}
        for name in ("sine", "union", "relaxed"):
            p = arrays[f"{name}_dist_0"]
            below = np.flatnonzero(p < 0.9)
            out["distance_for_90_ahead"][name] = float(np.interp(0.9, [p[below[0]], p[below[0] - 1]],
                                                                 [d[below[0]], d[below[0] - 1]])) if below.size and below[0] > 0 else None
    if conv and all(k in conv["cases"] for k in ("step=4", "h=0.01", "step=16")):
        out["relaxed_bound"] = bound_with_error(conv["cases"], read("radius.json"))
    budget = read("budget.json")
    if budget:
        out["budget_for_90"] = {k: next((b for b, p in zip(budget["budgets"], budget[k]) if p >= 0.9), None)
                                for k in ("union", "relaxed")}
        out["budget_options"] = budget["options"]
    if sweep:
        k = sweep["kappa"]
        out["kappa_for_90"] = {lab: _crossing(k, sweep[lab]) for lab in ("both", "D_r_only", "D_t_only")}
        kb = out["kappa_for_90"]["both"]
        out["torque_factor_for_90_first_order"] = 1.0 / math.sqrt(kb) if kb else None
        out["sweep_options"] = sweep["options"]
    for name in ("sine", "union"):
        pol = read(f"policy_{name}.json")
        if pol:
            out[f"policy_{name}"] = {"dp_value": pol["dp_value"], "cycle_map_plant": pol["cycle_map_plant"],
                                     "full_model": {k: v for k, v in pol.get("full_model", {}).items() if k != "runs"}}
    lg = read("policy_long.json")
    if lg:
        out["budget_for_90_sine"] = {"cycles": lg["budget_for_90"], "options": lg["options"]}
    for name in ("sine", "union"):
        lg = read(f"{_long_stem(name)}.json")
        if lg:
            out[_long_stem(name)] = {"set": lg["set"], "budget_for_90": lg["budget_for_90"], "budget": lg["budget"],
                                     "dp_value": lg["dp_value"], "cycle_map_plant": lg["cycle_map_plant"],
                                     "full_model": {k: v for k, v in lg["full_model"].items() if k != "runs"}}
    sur = read("../closed_loop/surrogate.json")
    cl = read("../closed_loop/closed_loop.json")
    if sur and cl:
        out["pursuit"] = {"cycle_map_plant": sur["both"], "cycle_map_plant_seeds": sur["seeds"],
                          "full_model": cl["results"]["success_rate"], "full_model_seeds": cl["results"]["trials"],
                          "ocp_library_cycle_map_plant": sur.get("ocp_optimal", {}).get("both")}
    return write_json(args.out / "summary.json", out)


def plot(args) -> Path:
    """Four panels: P vs budget, the P map, P vs start distance, P vs noise scale."""
    from swimoc.plotting.style import new_figure, savefig

    arrays, meta = load_arrays(args.out / "bound.npz")
    sweep = json.loads((args.out / "sweep.json").read_text()) if (args.out / "sweep.json").exists() else None
    fig = new_figure(11, 8.5)
    ax = fig.subplots(2, 2)
    for name, s in meta["sets"].items():
        ax[0, 0].plot(s["budgets"], s["probability"], "o-", ms=3, label=name)
    if (args.out / "budget.json").exists():  # long budgets (coarser grid, radius 3.6)
        long = json.loads((args.out / "budget.json").read_text())
        for name, col in (("union", "C1"), ("relaxed", "C2")):
            ax[0, 0].plot(long["budgets"], long[name], "--", color=col, lw=1, label=f"{name}, h = 0.04, step 16")
        ax[0, 0].set_xscale("log")
    summ = json.loads((args.out / "summary.json").read_text()) if (args.out / "summary.json").exists() else {}
    marks = [("pursuit (sine), full model", summ.get("pursuit", {}).get("full_model"),
              summ.get("pursuit", {}).get("full_model_seeds"), "C0", "s")]
    for name, col in (("sine", "C0"), ("union", "C1")):
        fm = summ.get(f"policy_{name}", {}).get("full_model", {})
        marks.append((f"DP policy ({name}), full model", fm.get("success_rate"), fm.get("trials"), col, "D"))
    for i, (lab, p, n, col, mk) in enumerate(marks):
        if p is not None and n:
            se = math.sqrt(max(p * (1 - p), 0.25 / n) / n)
            ax[0, 0].errorbar(BUDGET + 150 * (i - 1), p, yerr=se, fmt=mk, color=col, mfc="none", ms=6, label=f"{lab}, {n} seeds")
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
        for label, text in (("both", "D_r and D_t scaled"), ("D_r_only", "D_r scaled, D_t as is"),
                            ("D_t_only", "D_t scaled, D_r as is")):
            ax[1, 1].semilogx(k, sweep[label], "o-", ms=3, label=text)
        ax[1, 1].axhline(0.9, color="k", ls=":", lw=1)
        ax[1, 1].set(xlabel="noise scale kappa (1 = 5 um cargo, 298 K)", ylabel="relaxed bound, 2540 cycles",
                     ylim=(0, 1.02), title="torque factor for kappa (first order): 1/sqrt(kappa)")
        ax[1, 1].legend(fontsize=8)
    return savefig(fig, args.out / "reachability.png")


def _add_arguments(ap) -> None:
    ap.add_argument("--full-seeds", type=int, default=0, help="full-model seeds of the DP policy (step 'policy')")
    ap.add_argument("--steps-per-period", type=int, default=16,
                    help="time steps per period of the full model (the OCP gaits need 128: see time_step_check)")
    ap.add_argument("--policy-set", default="sine", choices=("sine", "union"), help="control set of step 'policy'")
    ap.add_argument("--long-set", default="sine", choices=("sine", "union"), help="control set of step 'long'")
    ap.add_argument("--long-margin", type=float, default=0.2, help="step 'long': budget = (1 + margin) x budget for 90 %%")
    ap.add_argument("--part", default="0/1", help="step 'long': run the seeds s with s %% N == K (K/N)")


#: The script's steps (the plot reads bound.npz and, when present, sweep.json).
SCRIPT = ProblemScript(name="plan_reachability", description="DP upper bound on closed-loop success under noise.",
                       steps=(Step("bound", compute_bound, plot), Step("convergence", compute_convergence, None),
                              Step("sweep", compute_sweep, None), Step("policy", compute_policy, None),
                              Step("budget", compute_budget, None), Step("radius", compute_radius, None),
                              Step("long", compute_long, None), Step("long_merge", compute_long_merge, None),
                              Step("summary", compute_summary, None)),
                       default_out=ROOT / "results" / "planning" / "reachability", add_arguments=_add_arguments)


def main(argv=None) -> int:
    """Compute (unless --plot-only), store and draw; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
