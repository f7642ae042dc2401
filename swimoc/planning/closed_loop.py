"""Receding-horizon control under Brownian noise: re-plan every k cycles from the measured pose.

The plant is the full model with cargo diffusion (:func:`swimoc.planning.execute.run_schedule`):
tail state, pose and random stream carry over between horizons.  Every ``k``
cycles the controller measures the pose (exactly) and the tail state, and
re-plans from there (:func:`swimoc.planning.plan`, warm-started from the rest
of the previous plan; the gait-change transient correction is left to the
feedback, ``transients=0``).  When a re-plan fails it keeps executing the
previous plan (counted in ``failed_replans``); when the target heading can no
longer be met it re-plans for the position alone (``free_heading_replans``);
when the target can no longer be reached without a loop (no plan, or one
longer than 1.3 x the remaining cycles + 3k) it aims for the closest approach
within 1.1 x the remaining cycles + k (``soft_replans``, ``terminal='soft'``).
The open-loop reference plays the initial plan under the same noise seed.

:func:`closed_loop_trials` also runs the cheaper pursuit feedback law of
:mod:`swimoc.planning.feedback` (``controller='pursuit'``: a choice among a few
gaits on their cycle maps every k cycles, stopping on arrival) over the same seeds.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from swimoc.planning.execute import Noise, ScheduleState, execute, pose_error, run_schedule
from swimoc.planning.plan import Plan, Run, plan
from swimoc.planning.problem import Target

__all__ = ["ClosedLoopRun", "receding_horizon", "closed_loop_trials", "head_of", "tail_of"]


def head_of(runs, k: int) -> list:
    """The first ``k`` cycles of a run-length schedule."""
    out, left = [], int(k)
    for r in runs:
        if left <= 0:
            break
        n = min(r.cycles, left)
        out.append(replace(r, cycles=n))
        left -= n
    return out


def tail_of(runs, k: int) -> list:
    """The schedule after its first ``k`` cycles."""
    out, skip = [], int(k)
    for r in runs:
        if skip >= r.cycles:
            skip -= r.cycles
            continue
        out.append(replace(r, cycles=r.cycles - skip))
        skip = 0
    return out


@dataclass(frozen=True)
class ClosedLoopRun:
    """One closed-loop trial: final pose and error, executed schedule, re-planning statistics, path samples."""

    seed: int
    final_pose: np.ndarray
    pose_error: dict
    success: bool
    cycles: int
    replans: int
    failed_replans: int
    free_heading_replans: int
    soft_replans: int
    executed: list
    path: np.ndarray
    wall_s: float

    def summary(self) -> dict:
        """JSON-ready summary (no path)."""
        return {"seed": self.seed, "final_pose": self.final_pose.tolist(), "pose_error": self.pose_error,
                "success": self.success, "cycles": self.cycles, "replans": self.replans,
                "failed_replans": self.failed_replans, "free_heading_replans": self.free_heading_replans,
                "soft_replans": self.soft_replans,
                "wall_s": self.wall_s}


def receding_horizon(initial: Plan, noise: Noise, k: int = 20, seed: int = 0, tol: float = 0.05,
                     steps_per_period: int = 32, max_factor: float = 1.5, sample_every: int = 32) -> ClosedLoopRun:
    """Run the receding-horizon controller from ``initial``'s start under ``noise``.

    Parameters
    ----------
    initial : Plan
        The open-loop plan (also the first horizon's schedule).
    noise : Noise
    k : int
        Cycles between re-plans (>= 1).
    seed : int
    tol : float
        Success radius around the target position (units of L).
    max_factor : float
        Stop after ``max_factor`` times the initial plan's cycles (reported as not successful).
    """
    if int(k) < 1:
        raise ValueError(f"closed-loop k must be a positive number of cycles, got {k!r}")
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    state = ScheduleState(c=None, pose=np.asarray(initial.start_pose, dtype=float), rng=rng)
    current, done, replans, failed, freed, softs = initial, 0, 0, 0, 0, 0
    executed, samples = [], [state.pose.copy()]
    limit = int(max_factor * max(initial.cycles, 1)) + k
    target = initial.target
    opts = replace(initial.options, transients=0)
    runs = list(initial.runs)
    while runs and done < limit:
        left = sum(r.cycles for r in runs)
        step = left if left <= k else k
        piece = head_of(runs, step)
        out = run_schedule(initial.swimmer, initial.params, piece, state, noise, steps_per_period,
                           initial.obstacles, sample_every)
        samples.extend(out["samples"][1:])
        executed.extend(r.to_dict() for r in piece)
        done += step
        runs = tail_of(runs, step)
        if not runs:
            break
        warm = replace(current, runs=tuple(runs))
        left = sum(r.cycles for r in runs)
        new = plan(initial.swimmer, initial.params, target, initial.obstacles, (), opts, initial.cycle_map,
                   start=state.pose, warm=warm, start_tail=state.c)
        replans += 1
        if not new.success and target.phi is not None:
            new = plan(initial.swimmer, initial.params, Target(target.x, target.y), initial.obstacles, (), opts,
                       initial.cycle_map, start=state.pose, warm=warm, start_tail=state.c)
            freed += int(new.success)
        if not new.success or new.cycles > 1.3 * left + 3 * k:
            # the target is no longer reachable without a loop: aim for the closest approach instead
            soft = plan(initial.swimmer, initial.params, target, initial.obstacles, (),
                        replace(opts, terminal="soft", cycles_max=1.1 * left + k), initial.cycle_map,
                        start=state.pose, warm=warm, start_tail=state.c)
            softs += 1
            if soft.success:
                new = soft
        if new.success and new.runs:
            current, runs = new, list(new.runs)
        else:
            failed += 1
    err = pose_error(state.pose, target)
    return ClosedLoopRun(seed=seed, final_pose=state.pose.copy(), pose_error=err, success=err["position"] <= tol,
                         cycles=done, replans=replans, failed_replans=failed, free_heading_replans=freed,
                         soft_replans=softs,
                         executed=executed, path=np.array(samples), wall_s=time.perf_counter() - t0)


def closed_loop_trials(initial: Plan, noise: Noise, k: int = 20, seeds=range(20), tol: float = 0.05,
                       steps_per_period: int = 32, open_loop: bool = True, controller: str = "replan",
                       library=None, pursuit_options=None) -> dict:
    """Closed loop over ``seeds`` (and the open-loop plan under the same noise): success rates and errors.

    Parameters
    ----------
    initial : Plan
        The open-loop plan (the receding horizon's first schedule; its target is the target).
    controller : {'replan', 'pursuit'}
        'replan': :func:`receding_horizon` (NLP re-plan every ``k`` cycles);
        'pursuit': the feedback law :func:`swimoc.planning.feedback.pursuit` on the
        cycle maps of ``library`` (default :func:`swimoc.planning.library.sine_library`),
        deciding every ``k`` cycles (``pursuit_options`` for the rest; its ``k`` is replaced by ``k``),
        stopping on arrival.

    Returns a dict with ``success_rate``, ``trials``, ``tol``, ``k``, per-trial
    summaries, and the same for the open loop (``open_loop``), plus the paths
    (``paths``, ``open_paths``: lists of (m, 3) arrays) for plotting; the pursuit
    adds ``controller``, ``arrived_rate``, ``cycles_median``, ``wait_cycles_median``,
    ``library`` and ``pursuit`` (its options).
    """
    if controller not in ("replan", "pursuit"):
        raise ValueError(f"closed-loop controller must be 'replan' or 'pursuit', got {controller!r}")
    closed, paths, open_s, open_paths = [], [], [], []
    extra = {"controller": controller}
    if controller == "pursuit":
        from swimoc.planning.feedback import PursuitOptions, pursuit
        from swimoc.planning.library import sine_library

        library = library or sine_library(initial.params, torque_max=initial.options.torque_max)
        popts = replace(pursuit_options or PursuitOptions(), k=int(k))
        extra.update(library=library.to_dict(), pursuit=popts.to_dict())
    for s in seeds:
        if controller == "pursuit":
            r = pursuit(library, initial.params, initial.target, noise, int(s), tol, popts, steps_per_period,
                        start_pose=initial.start_pose)
        else:
            r = receding_horizon(initial, noise, k, int(s), tol, steps_per_period)
        closed.append(r.summary())
        paths.append(r.path)
        if open_loop:
            ex = execute(initial, noise, int(s), steps_per_period, sample_every=32, reproduce=False)
            open_s.append({"seed": int(s), "pose_error": ex.pose_error,
                           "success": ex.pose_error["position"] <= tol, "final_pose": ex.simulated_pose.tolist()})
            open_paths.append(ex.path)
    n = len(closed)
    pos = np.array([c["pose_error"]["position"] for c in closed])
    out = {"success_rate": float(np.mean([c["success"] for c in closed])) if n else math.nan, "trials": n,
           "tol": tol, "k": int(k), "noise": noise.to_dict(), "position_error_median": float(np.median(pos)),
           "position_error_max": float(np.max(pos)), "runs": closed, "paths": paths}
    out.update(extra)
    if controller == "pursuit":
        out.update(arrived_rate=float(np.mean([c["arrived"] for c in closed])),
                   cycles_median=float(np.median([c["cycles"] for c in closed])),
                   wait_cycles_median=float(np.median([c["wait_cycles"] for c in closed])))
    if open_loop:
        opos = np.array([o["pose_error"]["position"] for o in open_s])
        out["open_loop"] = {"success_rate": float(np.mean([o["success"] for o in open_s])), "trials": n,
                            "position_error_median": float(np.median(opos)),
                            "position_error_max": float(np.max(opos)), "runs": open_s}
        out["open_paths"] = open_paths
    return out
