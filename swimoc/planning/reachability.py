"""Stochastic dynamic programming: the best achievable probability of reaching a target disc under noise.

Problem (the cheap cycle-map plant of :func:`swimoc.planning.feedback.cycle_map_plant`).
Let ``r`` be the target position relative to the swimmer, in the body frame of
its heading at a cycle start.  A cycle of control ``c`` (a gait's periodic
rigid motion ``dQ_c``, ``dphi_c``; idle is ``dQ = 0, dphi = 0``) under cargo
noise maps it to

    r' = R(-(dphi_c + xi)) (r - dQ_c - eta),   xi ~ N(0, 2 D_r),  eta ~ N(0, 2 D_t I)

(``eta`` is isotropic, so its lab- and body-frame laws agree: the state is
two-dimensional, whatever the lab pose).  The value

    V_n(r) = max over feedback laws of P(|r_j| <= tol for some j <= n)

(stop on arrival, cycle budget ``n``) obeys ``V_n = 1`` in the disc and
``V_n(r) = max_c E V_{n-1}(r')`` outside.  It is an upper bound for every
controller that chooses among the same controls on this plant, whatever its
design, up to the discretisation error below.

Discretisation (all measured by :func:`convergence`, never assumed):

* decisions every ``step`` cycles, one control held per step, its ``step``
  cycles composed in closed form (:func:`swimoc.planning.motion.repeat_pose_np`);
  arrival is checked at decision times.  Both restrict the controller, so the
  value grows as ``step`` -> 1; the study reports the trend;
* translational noise over a step: the exact Gaussian heat kernel applied to
  ``V`` by FFT (it commutes with the rigid motions, so ``E_eta V(R(-psi)(s - eta))
  = (G * V)(R(-psi) s)``);
* heading noise over a step (``N(step dphi_c, 2 D_r step)``): Gauss-Hermite
  quadrature with ``rot_nodes`` nodes (the within-step coupling of the heading
  noise and the displacement is neglected: a displacement error of
  ``|dQ| step sqrt(2 D_r step / 3)``, 3e-4 L at step 8);
* ``V`` on a Cartesian grid of spacing ``h`` over the disc ``|r| <= radius``,
  semi-Lagrangian foot points interpolated by cubic splines (clipped to [0, 1]);
  outside the disc ``V = boundary`` -- 0 and 1 bracket the truncation error;
* the target disc is the set of grid points with ``|r| <= tol`` (staircase error O(h)).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Controls", "ReachOptions", "Reachability", "solve_reachability", "policy_run", "policy_monte_carlo"]


@dataclass(frozen=True)
class Controls:
    """Per-cycle rigid motions a controller may choose from.

    Attributes
    ----------
    names : tuple of str
    dQ : (m, 2) array
        Body-frame displacement per cycle [L].
    dphi : (m,) array
        Rotation per cycle [rad].
    specs : tuple of str
        Gait SPEC of each control ('' where none, e.g. fictitious controls); the idle
        control has :data:`swimoc.planning.library.REST_SPEC`.
    """

    names: tuple
    dQ: np.ndarray
    dphi: np.ndarray
    specs: tuple = ()

    def __post_init__(self) -> None:
        dQ = np.asarray(self.dQ, dtype=float).reshape(-1, 2)
        dphi = np.asarray(self.dphi, dtype=float).reshape(-1)
        if not (len(self.names) == dQ.shape[0] == dphi.shape[0]) or not len(self.names):
            raise ValueError("Controls: names, dQ (m, 2) and dphi (m,) must describe the same m >= 1 controls")
        if not (np.all(np.isfinite(dQ)) and np.all(np.isfinite(dphi))):
            raise ValueError("Controls: dQ and dphi must be finite")
        object.__setattr__(self, "dQ", dQ)
        object.__setattr__(self, "dphi", dphi)
        specs = tuple(self.specs) if self.specs else ("",) * len(self.names)
        if len(specs) != len(self.names):
            raise ValueError("Controls: specs must have one entry per control")
        object.__setattr__(self, "specs", specs)

    def __len__(self) -> int:
        return len(self.names)

    @classmethod
    def from_library(cls, lib, idle: bool = True, prefix: str = "") -> "Controls":
        """The entries of a :class:`~swimoc.planning.library.GaitLibrary` (and the idle control)."""
        from swimoc.planning.library import REST_SPEC

        names = [prefix + n for n in lib.names]
        dQ, dphi, specs = [q for q in lib.dQ], list(lib.dphi), list(lib.specs)
        if idle:
            names.append("idle")
            dQ.append(np.zeros(2))
            dphi.append(0.0)
            specs.append(REST_SPEC)
        return cls(tuple(names), np.array(dQ), np.array(dphi), tuple(specs))

    def union(self, other: "Controls") -> "Controls":
        """Both sets (duplicate names of ``other`` dropped)."""
        keep = [i for i, n in enumerate(other.names) if n not in self.names]
        return Controls(self.names + tuple(other.names[i] for i in keep),
                        np.vstack([self.dQ, other.dQ[keep]]), np.concatenate([self.dphi, other.dphi[keep]]),
                        self.specs + tuple(other.specs[i] for i in keep))

    def scaled(self, factor: float) -> "Controls":
        """Every motion times ``factor`` (e.g. the first-order ``torque^2`` scaling of the internal swimmer)."""
        return Controls(self.names, self.dQ * factor, self.dphi * factor, self.specs)

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"controls": [{"name": n, "dQ": q.tolist(), "dphi": float(d), "gait": s}
                             for n, q, d, s in zip(self.names, self.dQ, self.dphi, self.specs)]}


@dataclass(frozen=True)
class ReachOptions:
    """Discretisation of the value iteration (lengths in L, times in cycles).

    Attributes
    ----------
    tol : float
        Radius of the target disc.
    budget : int
        Cycle budget (rounded up to whole steps).
    step : int
        Cycles per decision.
    h : float
        Grid spacing.
    radius : float
        Radius of the computational disc (``V = boundary`` outside).
    boundary : float
        Value outside the disc, in [0, 1] (0 under-, 1 over-estimates the truncation).
    rot_nodes : int
        Gauss-Hermite nodes of the heading noise per step.
    record : tuple of int
        Budgets [cycles] at which the value is stored (the final budget always is).
    keep_policy : bool
        Store the greedy control of every step (needed by :func:`policy_run`).
    """

    tol: float = 0.05
    budget: int = 2540
    step: int = 8
    h: float = 0.02
    radius: float = 2.4
    boundary: float = 0.0
    rot_nodes: int = 3
    record: tuple = ()
    keep_policy: bool = False

    def __post_init__(self) -> None:
        for name in ("tol", "h", "radius"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"reachability {name} must be a positive finite number, got {v!r}")
        for name in ("budget", "step", "rot_nodes"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"reachability {name} must be a positive integer, got {getattr(self, name)!r}")
        if not 0.0 <= self.boundary <= 1.0:
            raise ValueError(f"reachability boundary must lie in [0, 1], got {self.boundary!r}")
        if self.radius <= self.tol + 2 * self.h:
            raise ValueError(f"reachability radius {self.radius!r} must exceed tol + 2 h")

    @property
    def steps(self) -> int:
        """Decision steps of the budget."""
        return -(-int(self.budget) // int(self.step))

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"tol": self.tol, "budget": int(self.budget), "step": int(self.step), "h": self.h,
                "radius": self.radius, "boundary": self.boundary, "rot_nodes": int(self.rot_nodes),
                "record": [int(b) for b in self.record]}


@dataclass(frozen=True)
class Reachability:
    """Result of :func:`solve_reachability`.

    Attributes
    ----------
    x : (n,) array
        Grid coordinates (both axes) [L]; ``values[..., i, j]`` is at ``r = (x[i], x[j])``.
    budgets : (b,) int array
        Budgets [cycles] of the stored values.
    values : (b, n, n) array
        ``V`` at each budget.
    policy : (steps, n, n) int8 array or None
        ``policy[s]``: the control to hold for the next ``step`` cycles with ``s + 1`` steps left.
    controls : Controls
    noise : Noise
    options : ReachOptions
    wall_s : float
    """

    x: np.ndarray
    budgets: np.ndarray
    values: np.ndarray
    policy: np.ndarray | None
    controls: Controls
    noise: object
    options: ReachOptions
    wall_s: float = field(default=0.0)

    def probability(self, r, budget: int | None = None) -> np.ndarray:
        """``V`` at body-frame target positions ``r`` (..., 2) by bilinear interpolation.

        ``budget`` [cycles]: the first stored budget at or above it (default the last).
        """
        from scipy.ndimage import map_coordinates

        b = len(self.budgets) - 1
        if budget is not None:
            ok = np.flatnonzero(self.budgets >= int(budget))
            if not ok.size:
                raise ValueError(f"budget {budget!r} exceeds the largest stored budget {int(self.budgets[-1])}")
            b = int(ok[0])
        r = np.asarray(r, dtype=float)
        idx = (r - self.x[0]) / (self.x[1] - self.x[0])
        flat = idx.reshape(-1, 2).T
        out = map_coordinates(self.values[b], flat, order=1, mode="constant", cval=self.options.boundary)
        return out.reshape(r.shape[:-1])

    def action(self, r, steps_left: int) -> int:
        """The stored control for body-frame target position ``r`` with ``steps_left`` (>= 1) steps left."""
        if self.policy is None:
            raise ValueError("this Reachability was solved without keep_policy")
        s = min(max(int(steps_left), 1), self.policy.shape[0]) - 1
        i, j = np.rint((np.asarray(r, dtype=float) - self.x[0]) / (self.x[1] - self.x[0])).astype(int)
        n = self.x.size
        if not (0 <= i < n and 0 <= j < n):
            return int(np.argmax(np.hypot(*self.controls.dQ.T)))  # off the grid: the fastest control
        return int(self.policy[s, i, j])

    def summary(self, start) -> dict:
        """JSON-ready: the value at ``start`` for every stored budget, with options, controls and noise."""
        p = [float(self.probability(np.asarray(start, dtype=float), int(b))) for b in self.budgets]
        return {"start": list(map(float, start)), "budgets": [int(b) for b in self.budgets], "probability": p,
                "options": self.options.to_dict(), "noise": self.noise.to_dict(), **self.controls.to_dict(),
                "grid_points": int(self.x.size) ** 2, "wall_s": self.wall_s}


def _heat(V: np.ndarray, sigma_px: float, cval: float) -> np.ndarray:
    """``V`` convolved with the Gaussian of standard deviation ``sigma_px`` grid cells per axis (FFT, padded by cval)."""
    if sigma_px <= 0:
        return V
    pad = int(math.ceil(6 * sigma_px)) + 2
    P = np.pad(V, pad, constant_values=cval)
    F = np.fft.rfft2(P)
    ky = np.fft.rfftfreq(P.shape[1]) * 2 * np.pi
    kx = np.fft.fftfreq(P.shape[0]) * 2 * np.pi
    F *= np.exp(-0.5 * sigma_px**2 * (kx[:, None] ** 2 + ky[None, :] ** 2))
    return np.fft.irfft2(F, s=P.shape)[pad:-pad, pad:-pad]


def _step_motion(dQ: np.ndarray, dphi: float, m: int) -> tuple[np.ndarray, float]:
    """Displacement (frame of the step start) and rotation of ``m`` repeated cycles."""
    from swimoc.planning.motion import repeat_pose_np

    end = repeat_pose_np(np.zeros(3), dQ, dphi, np.array([float(m)]))[0]
    return end[:2], float(end[2])


def solve_reachability(controls: Controls, noise, options: ReachOptions | None = None) -> Reachability:
    """Value iteration for the largest probability of reaching the target disc within the budget.

    Parameters
    ----------
    controls : Controls
    noise : Noise
        ``D_r`` [rad^2 / cycle] and ``D_t`` [L^2 / cycle].
    options : ReachOptions

    Returns
    -------
    Reachability
    """
    from scipy.ndimage import map_coordinates, spline_filter

    o = options or ReachOptions()
    t0 = time.perf_counter()
    m, h = int(o.step), float(o.h)
    half = int(math.ceil(o.radius / h)) + 2
    x = h * np.arange(-half, half + 1)
    X, Y = np.meshgrid(x, x, indexing="ij")
    rr = np.hypot(X, Y)
    inside, outside = rr <= o.tol, rr > o.radius
    live = ~(inside | outside)
    pts = np.vstack([X[live], Y[live]])                                  # (2, P)
    gh_t, gh_w = np.polynomial.hermite_e.hermegauss(int(o.rot_nodes))
    gh_w = gh_w / gh_w.sum()
    sig_r = math.sqrt(2.0 * noise.D_r * m)
    feet = []                                                           # per control: list of (coords, weight)
    for q, dp in zip(controls.dQ, controls.dphi):
        S, th = _step_motion(q, float(dp), m)
        d = pts - S[:, None]
        nodes = [(th + sig_r * t, w) for t, w in zip(gh_t, gh_w)] if sig_r > 0 else [(th, 1.0)]
        fc = []
        for a, w in nodes:
            c, s = math.cos(a), math.sin(a)
            foot = np.vstack([c * d[0] + s * d[1], -s * d[0] + c * d[1]])  # R(-a) (r - S)
            fc.append(((foot - x[0]) / h, float(w)))
        feet.append(fc)
    sigma_px = math.sqrt(2.0 * noise.D_t * m) / h
    V = np.where(inside, 1.0, np.where(outside, o.boundary, 0.0))
    rec_steps = {min(o.steps, -(-int(b) // m)) - 1 for b in o.record if int(b) > 0} | {o.steps - 1}
    budgets, values = [], []
    policy = np.zeros((o.steps,) + V.shape, dtype=np.int8) if o.keep_policy else None
    if len(controls) > 127:
        raise ValueError("reachability: at most 127 controls")
    for s in range(o.steps):
        U = _heat(V, sigma_px, o.boundary)
        coef = spline_filter(U, order=3, mode="mirror")
        Q = np.empty((len(controls), pts.shape[1]))
        for i, fc in enumerate(feet):
            acc = np.zeros(pts.shape[1])
            for coords, w in fc:
                acc += w * map_coordinates(coef, coords, order=3, prefilter=False, mode="mirror")
            Q[i] = acc
        np.clip(Q, 0.0, 1.0, out=Q)
        best = np.argmax(Q, axis=0)
        V = np.where(inside, 1.0, np.where(outside, o.boundary, 0.0))
        V[live] = Q[best, np.arange(best.size)]
        if policy is not None:
            pol = np.zeros(V.shape, dtype=np.int8)
            pol[live] = best
            policy[s] = pol
        if s in rec_steps:
            budgets.append((s + 1) * m)
            values.append(V.copy())
    return Reachability(x=x, budgets=np.array(budgets, dtype=int), values=np.array(values), policy=policy,
                        controls=controls, noise=noise, options=o, wall_s=time.perf_counter() - t0)


def _body(pose, target_xy) -> np.ndarray:
    """Target position relative to ``pose`` (..., 3) in its body frame."""
    pose = np.asarray(pose, dtype=float)
    dx, dy = target_xy[0] - pose[..., 0], target_xy[1] - pose[..., 1]
    c, s = np.cos(pose[..., 2]), np.sin(pose[..., 2])
    return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)


def policy_monte_carlo(reach: Reachability, target_xy, trials: int = 400, seed: int = 0,
                       start_pose=(0.0, 0.0, 0.0), noise=None) -> dict:
    """The stored policy on the cycle-map plant (one noise step per cycle), ``trials`` runs at once.

    Decisions at the DP's step boundaries (the control held ``step`` cycles, as in
    the DP); arrival (stop) is checked after every cycle.  ``noise`` defaults to
    the DP's.  Returns ``success_rate``, its binomial standard error, ``trials``
    and the median arrival cycle of the successes.
    """
    if reach.policy is None:
        raise ValueError("policy_monte_carlo needs a Reachability solved with keep_policy=True")
    noise = noise or reach.noise
    o, ctl = reach.options, reach.controls
    rng = np.random.default_rng(seed)
    n = int(trials)
    pose = np.tile(np.asarray(start_pose, dtype=float), (n, 1))
    alive = np.ones(n, dtype=bool)
    arrived_at = np.full(n, -1)
    s_r, s_t = math.sqrt(2.0 * noise.D_r), math.sqrt(2.0 * noise.D_t)
    h, x0, N = reach.x[1] - reach.x[0], reach.x[0], reach.x.size
    fastest = int(np.argmax(np.hypot(*ctl.dQ.T)))
    g = np.zeros(n, dtype=int)
    tgt = (float(target_xy[0]), float(target_xy[1]))
    rel = _body(pose, tgt)
    alive &= np.hypot(rel[:, 0], rel[:, 1]) > o.tol
    arrived_at[~alive] = 0
    for cyc in range(o.steps * o.step):
        if cyc % o.step == 0:
            left = o.steps - cyc // o.step
            ij = np.rint((rel - x0) / h).astype(int)
            ok = np.all((ij >= 0) & (ij < N), axis=1)
            g[:] = fastest
            g[ok] = reach.policy[left - 1, ij[ok, 0], ij[ok, 1]]
        xi = rng.standard_normal((n, 3)) * (s_t, s_t, s_r)
        c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
        q, dp = ctl.dQ[g], ctl.dphi[g]
        new = pose + np.column_stack([c * q[:, 0] - s * q[:, 1] + xi[:, 0], s * q[:, 0] + c * q[:, 1] + xi[:, 1],
                                      dp + xi[:, 2]])
        pose[alive] = new[alive]
        rel = _body(pose, tgt)
        hit = alive & (np.hypot(rel[:, 0], rel[:, 1]) <= o.tol)
        arrived_at[hit] = cyc + 1
        alive &= ~hit
        if not alive.any():
            break
    ok = arrived_at >= 0
    p = float(ok.mean())
    return {"success_rate": p, "stderr": math.sqrt(max(p * (1 - p), 1e-300) / n), "trials": n,
            "arrival_median": float(np.median(arrived_at[ok])) if ok.any() else math.nan}


def policy_run(reach: Reachability, params, target, noise, seed: int = 0, steps_per_period: int = 16,
               start_pose=(0.0, 0.0, 0.0), r_near: float = 0.3, swimmer: str = "internal", plant=None,
               sample_every: int = 16):
    """The stored DP policy as a feedback law on the full model (or on ``plant``), one seed.

    Every ``step`` cycles (every cycle within ``r_near`` of the target) the
    measured pose gives the body-frame target position, whose stored control
    (at the number of steps left of the DP budget) is played; the trial stops on
    arrival (measured position within ``tol``) or at the budget.  Every control
    must have a gait SPEC.  Returns a :class:`~swimoc.planning.feedback.FeedbackRun`.
    """
    from swimoc.planning.execute import ScheduleState, pose_error, run_schedule
    from swimoc.planning.feedback import FeedbackRun
    from swimoc.planning.result import Run

    ctl, o = reach.controls, reach.options
    if any(not s for s in ctl.specs):
        raise ValueError("policy_run: every control needs a gait SPEC (fictitious controls cannot be played)")
    t0 = time.perf_counter()
    state = ScheduleState(c=None, pose=np.asarray(start_pose, dtype=float), rng=np.random.default_rng(seed))

    if plant is None:
        def plant(spec, n, st):
            return run_schedule(swimmer, params, [Run((), int(n), spec)], st, noise, steps_per_period, (), sample_every)
    txy = (float(target.x), float(target.y))
    limit = o.steps * o.step
    done, decisions, arrived, peak = 0, 0, False, 0.0
    counts = {n: 0 for n in ctl.names}
    samples = [state.pose.copy()]
    while done < limit:
        rel = _body(state.pose, txy)
        r = float(np.hypot(*rel))
        if r <= o.tol:
            arrived = True
            break
        left = -(-(limit - done) // o.step)
        g = reach.action(rel, left)
        n = 1 if r < r_near else min(o.step - done % o.step, limit - done)
        out = plant(ctl.specs[g], n, state)
        samples.extend(out["samples"][1:])
        peak = max(peak, float(out.get("torque_peak", 0.0)))
        counts[ctl.names[g]] += n
        done += n
        decisions += 1
    err = pose_error(state.pose, target)
    return FeedbackRun(seed=int(seed), final_pose=state.pose.copy(), pose_error=err, success=err["position"] <= o.tol,
                       arrived=arrived or err["position"] <= o.tol, cycles=done, decisions=decisions, wait_cycles=counts.get("idle", 0),
                       entry_cycles=counts, torque_peak=peak, path=np.array(samples), wall_s=time.perf_counter() - t0)
