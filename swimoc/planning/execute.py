"""Execute a schedule with the full model: one continuous actuation, optional Brownian noise.

The schedule's gaits are played back to back (tail state carried across every
gait change, so the transients are included) by the Radau time stepper
(:func:`swimoc.solvers.simulate`), in chunks of at most 64 cycles.

Brownian noise (Euler–Maruyama on the pose).  The tail dynamics do not depend
on the pose (rigid-motion invariance of Stokes flow), so the deterministic
motion over one time step h is a rigid motion expressed in the frame of the
heading at the step start: ``(dQ_body_k, dphi_k)``.  With noise the pose is
advanced by

    phi_{k+1} = phi_k + dphi_k + sqrt(2 D_r h) xi_k
    Q_{k+1}   = Q_k + R(phi_k) dQ_body_k + sqrt(2 D_t h) eta_k

(xi, eta standard normal, seeded by ``numpy.random.default_rng(seed)``), the
Euler–Maruyama scheme of the cargo's free diffusion added to the swimmer's
deterministic motion (without noise it reproduces the time stepper exactly).
For the external swimmer the orientation is prescribed by the field: only the
translational noise applies.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from swimoc.params import Params
from swimoc.planning.cyclemap import make_model
from swimoc.registry import swimmer as family_of

__all__ = ["Noise", "Execution", "execute", "run_schedule", "ScheduleState", "TIME_STEP_WARN"]

#: Relative time-step error (the stepper's Richardson estimate on the per-cycle motion) above which
#: :func:`run_schedule` warns that its poses are not trustworthy.
TIME_STEP_WARN = 1e-2
_IDLE_MOTION = 1e-9

#: Largest chunk of cycles per time-stepper call.
CHUNK = 64


@dataclass(frozen=True)
class Noise:
    """Cargo diffusion in swimoc units: ``D_r`` [rad^2 per period], ``D_t`` [L^2 per period]."""

    D_r: float = 0.0
    D_t: float = 0.0

    def __post_init__(self) -> None:
        for name in ("D_r", "D_t"):
            v = getattr(self, name)
            if not (v >= 0 and math.isfinite(v)):
                raise ValueError(f"noise {name} must be a finite number >= 0, got {v!r}")

    @classmethod
    def from_cargo(cls, a: float, L: float, frequency: float, temperature: float = 298.15,
                   mu: float | None = None) -> "Noise":
        """Noise of a cargo of radius ``a`` [m] on a tail of length ``L`` [m] beating at ``frequency`` [Hz]."""
        from swimoc.physics.brownian import WATER_VISCOSITY_298K, cargo_diffusion

        d = cargo_diffusion(a, L, frequency, temperature, WATER_VISCOSITY_298K if mu is None else mu)
        return cls(D_r=d.D_r_nd, D_t=d.D_t_nd)

    @property
    def active(self) -> bool:
        """True if any coefficient is positive."""
        return self.D_r > 0 or self.D_t > 0

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"D_r": self.D_r, "D_t": self.D_t}


@lru_cache(maxsize=4)
def _model(swimmer: str, params: Params):
    return make_model(swimmer, params)


@dataclass
class ScheduleState:
    """What carries over between executed pieces: tail modes, pose, time-step counter, RNG."""

    c: np.ndarray | None
    pose: np.ndarray
    rng: np.random.Generator | None = None


def _chunks(n: int) -> list[int]:
    out = [CHUNK] * (n // CHUNK)
    r = n % CHUNK
    b = 1 << 6
    while r:
        b >>= 1
        if r >= b:
            out.append(b)
            r -= b
    return out


def run_schedule(swimmer: str, params: Params, runs, state: ScheduleState, noise: Noise | None = None,
                 steps_per_period: int = 32, obstacles=(), sample_every: int = 4) -> dict:
    """Play ``runs`` (objects with ``.spec`` and ``.cycles``) from ``state`` (updated in place).

    Returns cycle-start poses (cycles + 1, 3), a pose sample every
    ``sample_every`` steps, the minimum obstacle clearance over every time step
    (cargo disc of radius rho), the peak |torque| and ``time_step_error``: the
    time stepper's largest error estimate on a chunk's last-cycle motion
    (:func:`swimoc.solvers.simulate`, max of its dQ and dphi parts relative to that
    motion) over every actuated chunk played (idle chunks, whose motion per cycle is
    below 1e-9, are left out: their relative error is meaningless).
    It does not cover the transient cycles after a start from rest or a gait change,
    whose time-step error can be larger (at 16 steps per period, 5e-3 against
    1e-4 in the first cycle from rest of ``sine:amplitude=0.8``, measured).  Above
    :data:`TIME_STEP_WARN` a ``RuntimeWarning`` names ``steps_per_period``: gaits
    with kinks (e.g. bang-bang OCP optima) need far more steps than sinusoids.
    """
    from swimoc.gaits import parse_gait_spec
    from swimoc.solvers import simulate

    model = _model(swimmer, params)
    N = model.nodes
    h = 1.0 / steps_per_period
    noise = noise or Noise()
    hinged = family_of(swimmer).hinged  # clamped tail: the gait prescribes the heading, no rotational noise
    Dr = noise.D_r if hinged else 0.0
    s_r, s_t = math.sqrt(2.0 * Dr * h), math.sqrt(2.0 * noise.D_t * h)
    pose = np.array(state.pose, dtype=float)
    cyc, samples = [pose.copy()], [pose.copy()]
    clearance, torque_peak, step_error = math.inf, 0.0, 0.0
    obs = np.array([[o.x, o.y, o.radius] for o in obstacles]) if obstacles else None
    for run in runs:
        gait = parse_gait_spec(run.spec)
        for n in _chunks(int(run.cycles)):
            sim = simulate(model, gait, periods=n, steps_per_period=steps_per_period, c0=state.c)
            tr = sim.trajectory
            motion = max(float(np.linalg.norm(sim.dQ_per_cycle[-1])), abs(float(sim.dphi_per_cycle[-1])))
            if motion > _IDLE_MOTION:  # an actuated chunk (idle ones move by round-off only)
                step_error = max(step_error, float(sim.error_estimate))
            state.c = np.asarray(tr.x[:N, -1], dtype=float)
            phi = np.asarray(tr.outputs["phi"], dtype=float)
            Q = np.vstack([tr["Qx"], tr["Qy"]])
            torque_peak = max(torque_peak, float(np.max(np.abs(tr.outputs["torque"]))))
            dphi = np.diff(phi)
            dQ = np.diff(Q, axis=1)
            c0, s0 = np.cos(phi[:-1]), np.sin(phi[:-1])
            bx, by = c0 * dQ[0] + s0 * dQ[1], -s0 * dQ[0] + c0 * dQ[1]
            m = dphi.size
            if not hinged:  # orientation prescribed (absolute) by the gait
                head = phi
            else:
                xi = state.rng.standard_normal(m) * s_r if (state.rng is not None and s_r) else np.zeros(m)
                head = pose[2] + np.concatenate([[0.0], np.cumsum(dphi + xi)])
            eta = state.rng.standard_normal((2, m)) * s_t if (state.rng is not None and s_t) else np.zeros((2, m))
            ch, sh = np.cos(head[:-1]), np.sin(head[:-1])
            x = pose[0] + np.concatenate([[0.0], np.cumsum(ch * bx - sh * by + eta[0])])
            y = pose[1] + np.concatenate([[0.0], np.cumsum(sh * bx + ch * by + eta[1])])
            if obs is not None:
                d = np.hypot(x[:, None] - obs[None, :, 0], y[:, None] - obs[None, :, 1]) - obs[None, :, 2] - params.rho
                clearance = min(clearance, float(np.min(d)))
            traj = np.column_stack([x, y, head])
            cyc.extend(traj[steps_per_period::steps_per_period])
            samples.extend(traj[sample_every::sample_every])
            pose = traj[-1].copy()
    state.pose = pose
    if step_error > TIME_STEP_WARN:
        warnings.warn(f"steps_per_period={steps_per_period}: the time stepper's error estimate is {step_error:.2g} "
                      f"of the per-cycle motion (> {TIME_STEP_WARN:g}), so the simulated poses are not trustworthy; "
                      "use more steps per period", RuntimeWarning, stacklevel=2)
    return {"cycle_poses": np.array(cyc), "samples": np.array(samples), "clearance": clearance,
            "torque_peak": torque_peak, "time_step_error": step_error}


@dataclass(frozen=True)
class Execution:
    """A schedule simulated by the full model.

    Attributes
    ----------
    cycle_poses : (cycles + 1, 3) array
        Simulated poses at cycle starts.
    path : (m, 3) array
        Pose samples along the whole run (every ``sample_every`` time steps).
    simulated_pose : (3,) array
    pose_error : dict
        ``position`` (|X - target|) and ``heading`` (wrapped, None for a free heading).
    max_deviation : float
        max over cycle starts of |X_simulated - X_planned| (the cycle map's prediction).
    min_obstacle_clearance : float
        min over every time step of |Q - c| - R - rho (inf without obstacles).
    reproduction : dict
        The schedule re-simulated cycle by cycle from its SPECs (periodic orbit of
        each SPEC, rigid motions composed): that pose, and its difference from
        ``simulated_pose`` (``transient_error``: the effect of the transients at
        gait changes and at the start, plus the two solvers' discretisation
        difference ``step_error``).
    time_step_error : float or None
        The time stepper's largest error estimate over the run (relative, on the
        per-cycle motion; see :func:`run_schedule`).
    """

    cycle_poses: np.ndarray
    path: np.ndarray
    simulated_pose: np.ndarray
    pose_error: dict
    max_deviation: float
    min_obstacle_clearance: float
    torque_peak: float
    noise: dict
    seed: int | None
    steps_per_period: int
    wall_s: float
    reproduction: dict = field(default_factory=dict)
    time_step_error: float | None = None

    def summary(self) -> dict:
        """JSON-ready summary (no arrays)."""
        return {"simulated_pose": self.simulated_pose.tolist(), "pose_error": self.pose_error,
                "max_deviation": self.max_deviation, "min_obstacle_clearance": self.min_obstacle_clearance,
                "torque_peak": self.torque_peak, "noise": self.noise, "seed": self.seed,
                "steps_per_period": self.steps_per_period, "wall_s": self.wall_s, "reproduction": self.reproduction,
                "time_step_error": self.time_step_error}


def pose_error(pose, target) -> dict:
    """``{'position': |X - target|, 'heading': |wrapped phi - phi_target| or None}``."""
    pos = float(math.hypot(pose[0] - target.x, pose[1] - target.y))
    head = None
    if target.phi is not None:
        head = float(abs(math.remainder(pose[2] - target.phi, 2.0 * math.pi)))
    return {"position": pos, "heading": head}


def reproduce_by_orbits(plan, transients: bool = False) -> np.ndarray:
    """Final pose of ``plan`` composed cycle by cycle from the periodic orbit of each run's SPEC.

    With ``transients``, the offset of every gait change (and of the start) is
    re-measured from the SPECs by :func:`swimoc.planning.transients.transient_offsets`
    and composed in at the start of each run.
    """
    from swimoc.gaits import parse_gait_spec
    from swimoc.planning.motion import repeat_pose_np
    from swimoc.planning.transients import compose, transient_offsets
    from swimoc.solvers import periodic_orbit

    model = _model(plan.swimmer, plan.params)
    gaits = [parse_gait_spec(r.spec) for r in plan.runs]
    deltas = transient_offsets(model, gaits, plan.start_tail) if transients else np.zeros((len(gaits), 3))
    pose = np.asarray(plan.start_pose, dtype=float)
    for r, g, d in zip(plan.runs, gaits, deltas):
        orb = periodic_orbit(model, g)
        if not family_of(plan.swimmer).hinged:  # dQ is in the lab frame, phi prescribed
            pose = np.array([pose[0] + d[0] + r.cycles * orb.dQ[0], pose[1] + d[1] + r.cycles * orb.dQ[1],
                             r.heading or 0.0])
        else:
            pose = repeat_pose_np(compose(pose, d), orb.dQ, orb.dphi, r.cycles)
    return pose


def execute(plan, noise: Noise | None = None, seed: int | None = 0, steps_per_period: int = 32,
            sample_every: int = 4, reproduce: bool = True) -> Execution:
    """Simulate ``plan``'s whole schedule as one continuous actuation (see the module docstring).

    Parameters
    ----------
    plan : Plan
    noise : Noise, optional
        Cargo diffusion (default none).
    seed : int
        Seed of the noise.
    steps_per_period : int
        Radau steps per period (32: time-step error ~1e-6 of |dQ| per cycle, measured).
    reproduce : bool
        Also compose the schedule cycle by cycle from periodic orbits of its SPECs.
    """
    t0 = time.perf_counter()
    noise = noise or Noise()
    rng = np.random.default_rng(seed) if noise.active else None
    state = ScheduleState(c=None, pose=np.asarray(plan.start_pose, dtype=float), rng=rng)
    out = run_schedule(plan.swimmer, plan.params, plan.runs, state, noise, steps_per_period, plan.obstacles,
                       sample_every)
    cp = out["cycle_poses"]
    pred = plan.predicted_path
    k = min(len(cp), len(pred))
    dev = float(np.max(np.hypot(*(cp[:k, :2] - pred[:k, :2]).T))) if k else 0.0
    final = cp[-1]
    rep = {}
    if reproduce and plan.runs:
        periodic = reproduce_by_orbits(plan)
        with_tr = reproduce_by_orbits(plan, transients=True)

        def diff(a):
            return {"position": float(np.hypot(*(a[:2] - final[:2]))), "heading": float(abs(a[2] - final[2]))}

        rep = {"pose": periodic.tolist(), "transient_error": diff(periodic),
               "pose_with_transients": with_tr.tolist(), "residual_with_transients": diff(with_tr),
               "note": "the schedule re-simulated cycle by cycle from its SPECs: periodic orbits composed "
                       "('pose'; its distance to the simulated pose is the transient error), and the same with "
                       "the measured offset of every gait change composed in ('pose_with_transients')"}
    return Execution(cycle_poses=cp, path=out["samples"], simulated_pose=final.copy(),
                     pose_error=pose_error(final, plan.target), max_deviation=dev,
                     min_obstacle_clearance=out["clearance"], torque_peak=out["torque_peak"],
                     noise=noise.to_dict(), seed=seed if noise.active else None,
                     steps_per_period=steps_per_period, wall_s=time.perf_counter() - t0, reproduction=rep,
                     time_step_error=out["time_step_error"])
