"""A cheap feedback law on the cycle map: turn-then-cruise pursuit, waiting near the target, stop on arrival.

Instead of re-solving the planning NLP, the controller decides every ``k``
cycles (``k_near`` within ``r_near`` of the target) from the measured pose,
using only the per-cycle rigid motions of a :class:`~swimoc.planning.library.GaitLibrary`:

* candidates are "entry g for j cycles, then the cruise entry" for every
  entry and ``j`` in ``k * turn_steps`` (and cruise alone), composed in closed
  form (:func:`swimoc.planning.motion.repeat_pose_np`);
* each candidate's cost is the cycle at which its predicted path (sampled
  every ``aim / (2 |dQ|max)`` cycles, the entry interpolated) first comes
  within ``aim`` of the target, or, if it never does, a large constant plus its
  closest approach; the first ``k`` cycles of the cheapest are executed;
* within ``r_near`` of the target, when no candidate comes within ``wait_miss``,
  and anywhere outside ``aim`` when no candidate comes closer by ``aim / 2``, the
  actuation is switched off for the next piece (:data:`~swimoc.planning.library.REST_SPEC`):
  the cargo's rotational diffusion turns it for free while the turning gaits'
  radius (|dQ| / |dphi| ~ 2-3 L) is far larger than the remaining distance;
* with ``stop`` the actuation stops (the trial ends) at the first decision at
  which the measured position is within ``tol`` of the target -- a real
  controller stops on arrival.

The plant is the full model with cargo noise (:func:`swimoc.planning.execute.run_schedule`),
tail state, pose and random stream carried across decisions.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from swimoc.planning.execute import Noise, ScheduleState, pose_error, run_schedule
from swimoc.planning.library import REST_SPEC, GaitLibrary
from swimoc.planning.motion import repeat_pose_np
from swimoc.planning.result import Run

__all__ = ["PursuitOptions", "choose", "FeedbackRun", "pursuit", "cycle_map_plant"]

#: Cost offset of a candidate that never comes within ``aim`` of the target.
_MISS = 1e9


@dataclass(frozen=True)
class PursuitOptions:
    """Options of the pursuit law (lengths in L, times in cycles).

    Attributes
    ----------
    k, k_near : int
        Cycles between decisions, far from / within ``r_near`` of the target.
    r_near : float
        Radius of the near zone (decisions every ``k_near`` cycles, waiting allowed).
    aim : float
        A predicted closest approach within ``aim`` counts as a hit.
    wait_miss : float
        Near the target, wait when the best candidate's closest approach exceeds this
        (``inf``: never wait).
    turn_steps : tuple of int
        Turn durations, in units of ``k``, tried before cruising.
    stop : bool
        Stop on arrival (measured position within ``tol``).
    max_factor : float
        Give up after ``max_factor`` times the nominal cycles (straight-line distance / cruise speed).
    """

    k: int = 5
    k_near: int = 1
    r_near: float = 0.3
    aim: float = 0.02
    wait_miss: float = 0.03
    turn_steps: tuple = (1, 2, 4, 8, 16, 32, 64)
    stop: bool = True
    max_factor: float = 2.0

    def __post_init__(self) -> None:
        for name in ("k", "k_near"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"pursuit {name} must be a positive number of cycles, got {getattr(self, name)!r}")
        for name in ("r_near", "aim", "max_factor"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"pursuit {name} must be a positive finite number, got {v!r}")
        if not self.wait_miss > 0:
            raise ValueError(f"pursuit wait_miss must be positive (inf: never wait), got {self.wait_miss!r}")
        if not self.turn_steps or min(self.turn_steps) < 1:
            raise ValueError(f"pursuit turn_steps must be positive integers, got {self.turn_steps!r}")

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"k": self.k, "k_near": self.k_near, "r_near": self.r_near, "aim": self.aim,
                "wait_miss": self.wait_miss if math.isfinite(self.wait_miss) else "inf",
                "turn_steps": list(self.turn_steps), "stop": self.stop, "max_factor": self.max_factor}


def _positions(starts, dQ, dphi, n) -> np.ndarray:
    """Positions after ``n`` (array) repeated cycles from each pose of ``starts`` (m, 3): shape (m, len(n), 2)."""
    n = np.asarray(n, dtype=float)[None, :]
    S = n * np.sinc(n * dphi / (2.0 * np.pi)) / np.sinc(dphi / (2.0 * np.pi))
    ang = starts[:, 2:3] + (n - 1.0) * dphi / 2.0
    c, s = np.cos(ang), np.sin(ang)
    return np.stack([starts[:, 0:1] + S * (c * dQ[0] - s * dQ[1]), starts[:, 1:2] + S * (s * dQ[0] + c * dQ[1])],
                    axis=-1)


def choose(lib: GaitLibrary, pose, target_xy, k: int, options: PursuitOptions) -> tuple[int, float]:
    """The library entry to play for the next ``k`` cycles and its candidate's predicted closest approach.

    Parameters
    ----------
    lib : GaitLibrary
    pose : (3,) array
        Measured pose (x, y, phi) at the decision.
    target_xy : (2,) sequence
    k : int
        Cycles until the next decision (the unit of the turn durations).
    options : PursuitOptions

    Returns
    -------
    (index, miss) : int, float
        Entry index (the cruise entry when cruising is best) and the closest
        predicted approach of the chosen candidate.
    """
    pose = np.asarray(pose, dtype=float)
    tgt = np.array([float(target_xy[0]), float(target_xy[1])])
    c = lib.cruise
    dist = float(np.hypot(*(pose[:2] - tgt)))
    # predicted paths are sampled every `stride` cycles: the closest approach is then
    # found to within half a stride's travel, a quarter of `aim`
    vmax = float(np.max(lib.speed))
    stride = max(1, int(options.aim / (2.0 * vmax)))
    horizon = int(1.5 * dist / lib.speed[c]) + 2 * int(k) + 20
    ns = np.arange(stride, horizon + stride, stride, dtype=float)
    js = np.array([int(k) * m for m in options.turn_steps], dtype=float)
    best = (math.inf, c, math.inf)
    for g in range(len(lib)):
        if g == c:
            cand_j, starts = np.zeros(1), pose[None]
            turn_d = np.full((1, 1), math.inf)
            turn_t = np.zeros((1, 1))
        else:
            cand_j = js
            grid = np.unique(np.concatenate([np.arange(stride, js.max(), stride), js]))
            tp = _positions(pose[None], lib.dQ[g], lib.dphi[g], grid)[0]          # (G, 2)
            ends = repeat_pose_np(pose, lib.dQ[g], lib.dphi[g], js)                # (J, 3)
            starts = ends
            valid = grid[None, :] <= js[:, None]                                   # (J, G)
            turn_d = np.where(valid, np.hypot(*(tp - tgt).T)[None, :], math.inf)
            turn_t = np.broadcast_to(grid[None, :], turn_d.shape)
        cp = _positions(starts, lib.dQ[c], lib.dphi[c], ns)                        # (J, N, 2)
        cruise_d = np.hypot(cp[..., 0] - tgt[0], cp[..., 1] - tgt[1])
        d = np.concatenate([np.full((len(cand_j), 1), dist), turn_d, cruise_d], axis=1)
        t = np.concatenate([np.zeros((len(cand_j), 1)), turn_t, cand_j[:, None] + ns[None, :]], axis=1)
        inside = d <= options.aim
        first = np.argmax(inside, axis=1)
        rows = np.arange(len(cand_j))
        # entry time into the aim disc, interpolated between samples (sampling does not alias)
        cost = np.where(inside[rows, first], t[rows, first] - (options.aim - d[rows, first]) / vmax,
                        _MISS + d.min(axis=1))
        i = int(np.argmin(cost))
        if cost[i] < best[0]:
            best = (float(cost[i]), g, float(d[i].min()))
    return best[1], best[2]


@dataclass(frozen=True)
class FeedbackRun:
    """One trial of the pursuit law: final pose and error, arrival, decisions, waiting, path samples."""

    seed: int
    final_pose: np.ndarray
    pose_error: dict
    success: bool
    arrived: bool
    cycles: int
    decisions: int
    wait_cycles: int
    entry_cycles: dict
    torque_peak: float
    path: np.ndarray
    wall_s: float

    def summary(self) -> dict:
        """JSON-ready summary (no path)."""
        return {"seed": self.seed, "final_pose": self.final_pose.tolist(), "pose_error": self.pose_error,
                "success": self.success, "arrived": self.arrived, "cycles": self.cycles,
                "decisions": self.decisions, "wait_cycles": self.wait_cycles, "entry_cycles": self.entry_cycles,
                "torque_peak": self.torque_peak, "wall_s": self.wall_s}


def cycle_map_plant(lib: GaitLibrary, noise: Noise):
    """A cheap plant for budget studies: the library's own rigid motion per cycle plus cargo noise.

    One Euler-Maruyama step per period on the pose,

        X <- X + R(phi) dQ_g + sqrt(2 D_t) eta,    phi <- phi + dphi_g + sqrt(2 D_r) xi,

    with no gait-change transients and no within-cycle noise/rotation coupling
    (the full model, :func:`run_schedule`, has both); :data:`REST_SPEC` moves only
    by the noise.  Returns ``plant(spec, cycles, state)`` for :func:`pursuit`;
    ``state.rng`` supplies the noise.
    """
    index = {s: i for i, s in enumerate(lib.specs)}
    s_r, s_t = math.sqrt(2.0 * noise.D_r), math.sqrt(2.0 * noise.D_t)

    def plant(spec, n, state):
        dQ, dphi = ((0.0, 0.0), 0.0) if spec == REST_SPEC else (lib.dQ[index[spec]], lib.dphi[index[spec]])
        xi = state.rng.standard_normal((int(n), 3)) * (s_t, s_t, s_r)
        poses = np.empty((int(n) + 1, 3))
        poses[0] = state.pose
        for i in range(int(n)):
            x, y, phi = poses[i]
            c, s = math.cos(phi), math.sin(phi)
            poses[i + 1] = (x + c * dQ[0] - s * dQ[1] + xi[i, 0], y + s * dQ[0] + c * dQ[1] + xi[i, 1],
                            phi + dphi + xi[i, 2])
        state.pose = poses[-1].copy()
        return {"cycle_poses": poses, "samples": poses}

    return plant


def pursuit(lib: GaitLibrary, params, target, noise: Noise, seed: int = 0, tol: float = 0.05,
            options: PursuitOptions | None = None, steps_per_period: int = 16, start_pose=(0.0, 0.0, 0.0),
            sample_every: int = 16, plant=None) -> FeedbackRun:
    """Run the pursuit law from ``start_pose`` to ``target`` under ``noise`` (one seed).

    Parameters
    ----------
    lib : GaitLibrary
    params : Params
    target : Target
        Target position (its heading, if any, is not controlled by this law).
    noise : Noise
    seed : int
        Seed of the noise stream (``numpy.random.default_rng``).
    tol : float
        Success radius [L]; with ``options.stop`` also the arrival radius.
    steps_per_period : int
        Radau steps per period of the plant.
    plant : callable, optional
        ``plant(entry_spec, cycles, state) -> dict`` replacing the full model (tests);
        default :func:`run_schedule` on ``lib.swimmer``.
    """
    options = options or PursuitOptions()
    t0 = time.perf_counter()
    state = ScheduleState(c=None, pose=np.asarray(start_pose, dtype=float), rng=np.random.default_rng(seed))
    if plant is None:
        def plant(spec, n, st):
            return run_schedule(lib.swimmer, params, [Run((), int(n), spec)], st, noise, steps_per_period, (),
                                sample_every)
    txy = (float(target.x), float(target.y))
    nominal = math.hypot(state.pose[0] - txy[0], state.pose[1] - txy[1]) / lib.speed[lib.cruise]
    limit = int(options.max_factor * nominal) + options.k
    done, decisions, waited, torque_peak, arrived = 0, 0, 0, 0.0, False
    counts = {n: 0 for n in lib.names}
    samples = [state.pose.copy()]
    while done < limit:
        r = math.hypot(state.pose[0] - txy[0], state.pose[1] - txy[1])
        if options.stop and r <= tol:
            arrived = True
            break
        near = r < options.r_near
        k = min(options.k_near if near else options.k, limit - done)
        g, miss = choose(lib, state.pose, txy, k, options)
        decisions += 1
        # wait when near and nothing comes within wait_miss, or anywhere outside the aim disc
        # when no candidate gets closer by aim / 2 (the sampled miss is good to aim / 4)
        wait = (near and miss > options.wait_miss) or (r > options.aim and miss > r - 0.5 * options.aim)
        spec = REST_SPEC if wait else lib.specs[g]
        out = plant(spec, k, state)
        samples.extend(out["samples"][1:])
        torque_peak = max(torque_peak, float(out.get("torque_peak", 0.0)))
        if wait:
            waited += k
        else:
            counts[lib.names[g]] += k
        done += k
    err = pose_error(state.pose, target)
    arrived = arrived or (options.stop and err["position"] <= tol)
    return FeedbackRun(seed=int(seed), final_pose=state.pose.copy(), pose_error=err, success=err["position"] <= tol,
                       arrived=arrived, cycles=done, decisions=decisions, wait_cycles=waited, entry_cycles=counts,
                       torque_peak=torque_peak, path=np.array(samples), wall_s=time.perf_counter() - t0)
