"""Motion planning of the internal swimmer to targets in several directions (issue #13's acceptance test).

Physics
-------
Internal swimmer (paper, Section 4), rho = 0.2, eps = 0.7, gaits
``alpha = s A + A sin(2 pi t - asin s)`` (alpha(0) = 0 at every cycle start,
so gait changes keep alpha continuous); beating about a negative offset turns
counter-clockwise.  Each cycle is a rigid motion (dQ_body, dphi) read from a
cycle map (B-spline over direct periodic-orbit solves, stated error ~1e-4);
the planner sequences a few gait runs (IPOPT, multiple shooting on the cycle
map) under the joint-torque bound of ``alpha = 0.8 sin 2 pi t`` (~0.303),
keep-out discs checked along the within-cycle path, and includes the measured
rigid offset of every gait change (transient).

Question
--------
Do the planned schedules, simulated as one continuous actuation by the full
model, reach targets ahead, to both sides, behind the swimmer and around an
obstacle -- within 2 % of the path length and 0.05 rad (issue #13)?  And does
re-simulating the schedule cycle by cycle from its own SPECs reproduce the
simulated pose (with and without the gait-change transients)?

Run (from the project root; a few minutes on 2 cores)::

    python problems/plan_targets.py
    python problems/plan_targets.py --plot-only

Writes ``results/planning/targets/<name>.{npz,json,png}`` and ``summary.json``.

Expect: five targets reached with position errors ~1e-4..1e-3 L (paths of
3.5-18 L, 2400-13000 cycles) and heading errors ~1e-5..1e-3 rad; the
periodic-orbit composition alone misses by the transient error (~0.03 rad,
~0.1 L), the composition with the measured transients agrees to ~1e-6;
the obstacle run keeps a positive clearance at every time step; planning
takes about a second per target (the ~1000-cycle target ~1 s).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from swimoc.io import load_arrays, read_json, save_arrays, write_json
from swimoc.params import Params
from swimoc.planning import plan
from swimoc.planning.plot import plot_plan
from swimoc.products import ProblemScript, Step, StepFailed, stderr_logger

ROOT = Path(__file__).resolve().parents[1]
TARGETS = {
    "ahead": ((-4.0, 0.5, 0.0), ()),
    "left": ((-3.0, -1.5, 0.6), ()),
    "right": ((-3.0, 1.5, -0.6), ()),
    "behind": ((4.0, 0.0, math.pi), ()),
    "obstacle": ((-6.0, 0.0, 0.0), ((-3.0, 0.05, 0.3),)),
}
TIMING_TARGET = (-1.5, 0.0)  # about 1000 cycles


def compute(name: str, out: Path, log) -> Path:
    """Plan, simulate and store one target."""
    P = Params.paper(0.2, 0.7)
    tgt, obs = TARGETS[name]
    pl = plan("internal", P, tgt, obstacles=obs)
    log(f"{name}: {pl.status}: {pl.message}; {pl.cycles} cycles, planned in {pl.wall_s:.2f} s")
    if not pl.success:
        raise RuntimeError(f"{name}: planner failed: {pl.message}")
    ex = pl.simulate()
    L = pl.path_length()
    reached = ex.pose_error["position"] <= 0.02 * L and (ex.pose_error["heading"] or 0.0) <= 0.05
    log(f"{name}: simulated error {ex.pose_error} over a {L:.2f} L path ({ex.wall_s:.1f} s); reached={reached}")
    meta = {"label": name, "target": pl.target.to_dict(), "obstacles_xyr": [list(o) for o in obs],
            "rho": P.rho, "gait_names": list(pl.cycle_map.family.names), "plan": pl.summary(),
            "execution": ex.summary(), "pose_error": ex.pose_error, "path_length": L, "reached": bool(reached),
            "tolerance": {"position": 0.02 * L, "heading": 0.05}}
    return save_arrays(out / f"{name}.npz", {"predicted": pl.predicted_path, "simulated": ex.path,
                                               "simulated_cycles": ex.cycle_poses, "gait": pl.gait_per_cycle()},
                       meta)


LOG = stderr_logger("plan_targets")


def compute_timing(args) -> Path:
    """Plan the ~1000-cycle timing target; its wall time goes into ``summary.json``."""
    t0 = time.perf_counter()
    timing = plan("internal", Params.paper(0.2, 0.7), TIMING_TARGET)
    LOG(f"timing: {timing.cycles}-cycle target planned in {timing.wall_s:.2f} s")
    return write_json(args.out / "timing.json", {"target": list(TIMING_TARGET), "cycles": timing.cycles,
                                                  "wall_s": timing.wall_s, "total_s": time.perf_counter() - t0,
                                                  "success": timing.success})


def _target_step(name: str) -> Step:
    def plot(args) -> Path:
        arrays, meta = load_arrays(args.out / f"{name}.npz")
        return plot_plan(arrays, meta, args.out / f"{name}.png")

    return Step(name, lambda args: compute(name, args.out, LOG), plot)


def write_summary(args) -> Path:
    """``summary.json`` from the stored targets (and the timing); a target not reached fails the run."""
    summary = {}
    if (args.out / "timing.json").exists():
        summary["timing"] = {k: v for k, v in read_json(args.out / "timing.json").items() if k != "provenance"}
    for n in TARGETS:
        if not (args.out / f"{n}.npz").exists():
            continue
        arrays, meta = load_arrays(args.out / f"{n}.npz")
        summary[n] = {"cycles": int(len(arrays["gait"])), "path_length": meta["path_length"],
                      "pose_error": meta["pose_error"], "reached": meta["reached"],
                      "min_obstacle_clearance": meta["execution"]["min_obstacle_clearance"],
                      "max_deviation": meta["execution"]["max_deviation"],
                      "reproduction": meta["execution"]["reproduction"],
                      "plan_wall_s": meta["plan"]["wall_s"]}
    path = write_json(args.out / "summary.json", summary)
    missed = [k for k, v in summary.items() if k != "timing" and not v.get("reached", True)]
    if missed:
        raise StepFailed(f"targets not reached: {', '.join(missed)}")
    return path


#: The script: the timing target, one step per target (plan + simulate -> store, figure from the store), then
#: ``summary.json`` (exit status 1 if a target is not reached).
SCRIPT = ProblemScript(
    name="plan_targets", description="Issue #13 acceptance: planned schedules to targets, validated by the full model.",
    steps=(Step("timing", compute_timing, None), *(_target_step(n) for n in TARGETS),
           Step("summary", write_summary, None)),
    default_out=ROOT / "results" / "planning" / "targets")


def main(argv=None) -> int:
    """Plan + simulate + store every target (unless --plot-only), then draw the figures; the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
