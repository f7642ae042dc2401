"""``plan(swimmer, params, target, ...) -> Plan``: gait schedules that take a swimmer to a target pose.

Method (see :mod:`swimoc.planning.nlp`): a run-length multiple-shooting NLP on
the cycle map, solved by IPOPT from a few Dubins-like starts (left/right
first turn, left/right detour around each blocking obstacle, left/right last
turn); the relaxed problem has continuous cycle counts, the final one fixes
them to integers and re-solves for the gait parameters.  What is solved is a
*local* optimum of the relaxed problem over at most ``segments`` runs per leg,
restricted to the gait family's box and the torque bound; the result says so.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from functools import lru_cache
from itertools import product
from typing import Any

import numpy as np

from swimoc.params import Params
from swimoc.planning.cyclemap import CycleMap, make_model, orbit_cycle_map
from swimoc.planning.family import PLANNING_FAMILIES, family_for
from swimoc.planning.guess import characteristic_gaits, leg_guess, wrap
from swimoc.planning.motion import cycle_poses, repeat_pose_np
from swimoc.planning.nlp import RunNLP
from swimoc.planning.problem import Obstacle, PlanOptions, Target
from swimoc.planning.result import Plan, Run, problem_statement  # noqa: F401 - re-exported

__all__ = ["plan", "Plan", "Run", "default_cycle_map", "default_torque_bound", "REFERENCE_GAITS"]

#: The gait whose peak torque is the default bound: internal alpha = 0.8 sin 2 pi t, external phi = sin 2 pi t.
REFERENCE_GAITS = {"internal": "sine:amplitude=0.8", "external": "sine:amplitude=1"}


@lru_cache(maxsize=8)
def _torque_bound(swimmer: str, params: Params) -> float:
    from swimoc.gaits import parse_gait_spec
    from swimoc.registry import REFERENCE_MODES, make_model as registry_model
    from swimoc.solvers import periodic_orbit

    model = registry_model(swimmer, params, "angle", REFERENCE_MODES)
    return float(periodic_orbit(model, parse_gait_spec(REFERENCE_GAITS[swimmer])).torque_max)


def default_torque_bound(swimmer: str, params: Params) -> float:
    """Peak |tau~| of the reference gait :data:`REFERENCE_GAITS` with the angle drive.

    Computed like :func:`swimoc.registry.reference_torque` (periodic orbit,
    ``REFERENCE_MODES`` tail modes), but for the gait issue #13 names for the
    internal swimmer, ``alpha = 0.8 sin 2 pi t`` (the registry's internal
    reference is the OCP's ``0.3 + 0.8 sin 2 pi t``); external: ``phi = sin 2 pi t``,
    the registry's own.
    """
    return _torque_bound(swimmer, params)


@lru_cache(maxsize=8)
def default_cycle_map(swimmer: str, params: Params) -> CycleMap:
    """The orbit-grid cycle map of ``swimmer``'s default family (cached per process; stored maps reused).

    A stored map ``results/planning/cyclemaps/<swimmer>_rho<rho>_eps<eps>.npz``
    is used when its parameters equal ``params``; otherwise the map is built
    by direct orbit solves (a few seconds) with 3 off-grid error points.
    """
    from pathlib import Path

    stored = Path(__file__).resolve().parents[2] / "results" / "planning" / "cyclemaps" / \
        f"{swimmer}_rho{params.rho:g}_eps{params.eps:g}.npz"
    if stored.exists():
        cmap = CycleMap.load(stored)
        if cmap.params == params.to_dict():
            return cmap
    sizes = {1: (12,), 2: (8, 11)}[family_for(swimmer).dim]  # grid points per family parameter
    return orbit_cycle_map(params, swimmer, sizes=sizes, check_points=3)


def _via_points(pose_xy, point, obstacles, side, margin):
    """Detour via points around obstacles that block the segment pose->point (side +1 left, -1 right)."""
    vias = []
    a = np.asarray(pose_xy, dtype=float)
    b = np.asarray(point, dtype=float)
    d = b - a
    L2 = float(d @ d)
    for o in obstacles:
        c = np.array([o.x, o.y])
        t = float(np.clip((c - a) @ d / L2, 0.0, 1.0)) if L2 > 0 else 0.0
        dist = np.hypot(*(a + t * d - c))
        if dist < o.radius + margin and 0.0 < t < 1.0:
            nrm = np.array([-d[1], d[0]]) / math.sqrt(L2)
            vias.append((t, c + side * nrm * (o.radius + 1.5 * margin)))
    return [v for _, v in sorted(vias, key=lambda q: q[0])]


def _guess(cmap, ch, start, legs_pts, target_phi, obstacles, margin, turn_dir, side, final_dir):
    runs_per_leg, runs = [], []
    pose = np.asarray(start, dtype=float)
    for li, pt in enumerate(legs_pts):
        last = li == len(legs_pts) - 1
        leg_runs = []
        pts = _via_points(pose[:2], pt, obstacles, side, margin) + [np.asarray(pt, dtype=float)]
        for k, via in enumerate(pts):
            if k < len(pts) - 1:  # pass a detour point heading for the next point (smooth S-shaped guess)
                nxt = pts[k + 1] - via
                heading = math.atan2(nxt[1], nxt[0]) - ch.beta
            else:
                heading = target_phi if last else None
            r, pose = leg_guess(cmap, ch, pose, via, heading, turn_dir if (li == 0 and k == 0) else 0,
                                final_dir if k == len(pts) - 1 else 0)
            leg_runs.extend(r)
        runs_per_leg.append(leg_runs)
    return runs_per_leg, pose


def _pad(leg_runs, minimum):
    runs = list(leg_runs)
    while len(runs) < minimum:
        i = int(np.argmax([r[1] for r in runs]))
        p, n, h = runs[i]
        runs[i:i + 1] = [(p, n / 2.0, h), (p, n / 2.0, h)]
    return runs


def _round_counts(n, total=None):
    n = np.maximum(np.asarray(n, dtype=float), 0.0)
    r = np.floor(n + 0.5)
    if total is not None:
        r = np.floor(n)
        short = int(total - r.sum())
        order = np.argsort(-(n - np.floor(n)))
        r[order[:short]] += 1
    return r


_NLP_CACHE: dict = {}


def _nlp(cmap, legs, heading_fixed, n_obs, options) -> RunNLP:
    key = (id(cmap), tuple(legs), heading_fixed, n_obs, options.samples, options.objective, options.tol,
           options.max_iter, options.print_level, options.terminal)
    if key not in _NLP_CACHE:
        if len(_NLP_CACHE) > 64:
            _NLP_CACHE.clear()
        _NLP_CACHE[key] = (cmap, RunNLP(cmap, legs, heading_fixed, n_obs, options.samples, options.objective,
                                        options.tol, options.max_iter, options.print_level,
                                        options.terminal == "soft"))
    return _NLP_CACHE[key][1]


def plan(swimmer: str, params: Params, target, obstacles=(), waypoints=(), options: PlanOptions | None = None,
         cycle_map: CycleMap | None = None, start=(0.0, 0.0, 0.0), warm: Plan | None = None,
         start_tail=None, **kw: Any) -> Plan:
    """Plan a gait schedule that takes ``swimmer`` from ``start`` to ``target``.

    Parameters
    ----------
    swimmer : {'internal', 'external'}
    params : Params
    target : Target or sequence
        ``(x, y)`` (free heading) or ``(x, y, phi)`` in the lab frame, units of L.
    obstacles : sequence of Obstacle or (x, y, R)
        Keep-out discs for the cargo.
    waypoints : sequence of (x, y)
        Positions to pass through (cycle starts), in order.
    options : PlanOptions, optional
        Objective, torque bound, runs per leg, ...; keyword arguments ``kw``
        override its fields.
    cycle_map : CycleMap, optional
        Default :func:`default_cycle_map`.
    start : (3,) sequence
        Initial pose (default the origin, phi = 0).
    warm : Plan, optional
        Previous plan (receding horizon): its remaining runs are tried first as a start.
    start_tail : array, optional
        Tail modes at the start (default: straight tail); the first run's transient starts from it.

    Returns
    -------
    Plan
        ``success`` is False (with the IPOPT status in ``status``/``message``)
        when no start gave a feasible integer schedule; the best attempt is
        still returned for inspection.
    """
    t0 = time.perf_counter()
    PLANNING_FAMILIES.check(swimmer, "swimmer")  # one-line ValueError naming the planning swimmers
    options = options or PlanOptions()
    if kw:
        options = replace(options, **kw)
    if not isinstance(target, Target):
        target = Target(*target)
    obstacles = tuple(o if isinstance(o, Obstacle) else Obstacle(*o) for o in obstacles)
    waypoints = tuple(tuple(map(float, w)) for w in waypoints)
    cmap = cycle_map or default_cycle_map(swimmer, params)
    fam = cmap.family
    tau = options.torque_max if options.torque_max is not None else default_torque_bound(swimmer, params)
    ch = characteristic_gaits(cmap, tau)
    start = np.asarray(start, dtype=float)
    legs_pts = [np.asarray(w) for w in waypoints] + [np.array([target.x, target.y])]
    heading_fixed = target.phi is not None and not fam.heading_control
    margin = params.rho + options.clearance + float(np.max(cmap.values[4]))
    for o in obstacles:
        if math.hypot(start[0] - o.x, start[1] - o.y) < o.radius + params.rho + options.clearance:
            raise ValueError(f"the start pose lies inside the keep-out disc {o.to_dict()}")
    # ---- starts
    turn_dirs = (0,) if fam.heading_control else (0, 1, -1)
    sides = (1, -1) if obstacles else (1,)
    finals = (0, 1, -1) if heading_fixed else (0,)
    cand = []
    for td, sd, fd in product(turn_dirs, sides, finals):
        runs_per_leg, end = _guess(cmap, ch, start, legs_pts, target.phi if heading_fixed else None, obstacles,
                                   margin, td, sd, fd)
        cand.append((f"turn{td:+d}/side{sd:+d}/final{fd:+d}", runs_per_leg, end))
    # straight line: one straight run per leg, as long as the leg (IPOPT bends it)
    pose_xy, straight_legs = start[:2], []
    for pt in legs_pts:
        straight_legs.append([(ch.straight, float(np.hypot(*(pt - pose_xy))) / ch.speed,
                               math.atan2(*(pt - pose_xy)[::-1]) - ch.beta if fam.heading_control else None)])
        pose_xy = pt
    cand.append(("straight-line", straight_legs, None))
    if obstacles and warm is None:
        # the obstacle-free optimum, pushed off the discs by IPOPT, is a far better start than detour guesses
        free = plan(swimmer, params, target, (), waypoints, replace(options, transients=0), cmap, start)
        if free.success:
            cand.insert(0, ("obstacle-free", [[(np.asarray(r.p), float(r.cycles), r.heading) for r in free.runs]],
                            None))
    if warm is not None and warm.runs:
        cand.insert(0, ("warm", [[(np.asarray(r.p), float(r.cycles), r.heading) for r in warm.runs]], None))
    seen, starts_log, best = set(), [], None
    for label, runs_per_leg, end in cand:
        if label in ("warm", "obstacle-free") and len(legs_pts) > 1:
            continue
        if best is not None and best[5] in ("warm", "obstacle-free"):
            break  # a warm / obstacle-free start succeeded: the guesses are slower and (measured) not better
        legs = tuple(max(len(r), options.segments) for r in runs_per_leg)
        padded = [_pad(r, m) for r, m in zip(runs_per_leg, legs)]
        flat = [r for leg in padded for r in leg]
        p0 = np.array([fam.check(np.clip(r[0], fam.lower, fam.upper)) for r in flat])
        n0 = np.array([max(r[1], 1.0) for r in flat])
        h0 = np.array([r[2] if r[2] is not None else 0.0 for r in flat]) if fam.heading_control else None
        key = (legs, tuple(np.round(n0, 3)), tuple(np.round(p0.ravel(), 4)))
        if key in seen:
            continue
        seen.add(key)
        poses = cycle_poses_runs(cmap, start, p0, n0, h0)
        phi_t = 0.0
        if heading_fixed:
            guess_phi = poses[-1][2]
            phi_t = target.phi + 2.0 * math.pi * round((guess_phi - target.phi) / (2.0 * math.pi))
        nlp = _nlp(cmap, legs, heading_fixed, len(obstacles), options)
        scale = max(float(np.sum(n0)), 1.0)
        if options.objective == "energy":
            n0 = n0 * options.cycles / np.sum(n0)
            scale = float(options.cycles)
        wscale = abs(cmap.evaluate(ch.straight)["work"]) * scale + 1e-12
        par = dict(start=start, target=[target.x, target.y, phi_t],
                   wp=np.array(waypoints).T if waypoints else None,
                   obs=np.array([[o.x, o.y, o.radius] for o in obstacles]).T if obstacles else None,
                   tau_max=tau, M=options.cycles or 0.0, scale=scale, margin=params.rho + options.clearance,
                   pref=p0.T, wref=1e-4, wscale=wscale, nmax=options.cycles_max or 0.0, dscale=0.01)
        x0 = nlp.pack_x(p0, n0, scale, h0, poses[1:-1])
        nb = np.full(nlp.S, options.max_cycles)
        sol = nlp.solve(x0, nlp.pack_params(**par), scale, n_bounds=nb)
        starts_log.append({"start": label, "status": sol.status, "objective": sol.objective * (
            scale if options.objective == "cycles" else 1.0), "iterations": sol.iterations})
        if not sol.success:
            continue
        obj = starts_log[-1]["objective"]
        if best is None or obj < best[0]:
            best = (obj, sol, nlp, par, scale, label)
    if best is None:
        return Plan(swimmer, params, cmap, target, obstacles, waypoints, options, tau, (), start[None, :], False,
                    "relaxed_failed", "no start converged: " + "; ".join(f"{s['start']}: {s['status']}"
                                                                        for s in starts_log),
                    {}, starts_log, time.perf_counter() - t0, tuple(start))
    _, sol, nlp, par, scale, label = best
    relaxed = {"cycles": float(np.sum(sol.n)), "counts": sol.n.tolist(), "objective": sol.objective,
               "status": sol.status, "start": label}
    # ---- integer stage (then the transient correction: relaxed + integer again with the measured offsets)
    par_i = dict(par, pref=sol.p.T, wref=1.0)
    final = _integer_stage(nlp, sol.x, par_i, _count_tries(sol.n, nlp.S, options), scale)
    deltas = np.zeros((nlp.S, 3))
    n_transient = 0
    if final is not None and options.transients:
        from swimoc.planning.transients import transient_offsets

        model = _transient_model(swimmer, params)
        for _ in range(int(options.transients)):
            s2, fixed = final
            active = [j for j in range(nlp.S) if fixed[j] > 0]
            d = transient_offsets(model, [fam.gait(np.clip(s2.p[j], fam.lower, fam.upper), 0.0) for j in active],
                                  start_tail)
            trial = np.zeros((nlp.S, 3))
            trial[active] = d
            # the offsets are a small perturbation: keep the counts first, re-relax them only if that fails
            again = _integer_stage(nlp, s2.x, dict(par_i, delta=trial.T), [fixed], scale)
            if again is None:
                rel = nlp.solve(s2.x, nlp.pack_params(**dict(par, delta=trial.T)), scale,
                                n_bounds=np.where(fixed > 0, options.max_cycles, 0.0))
                if not rel.success:
                    break
                again = _integer_stage(nlp, rel.x, dict(par_i, pref=rel.p.T, delta=trial.T),
                                       _count_tries(rel.n, nlp.S, options), scale)
                if again is None:
                    break
                sol = rel
            final, deltas = again, trial
            n_transient += 1
    if final is None:
        fixed = _round_counts(sol.n)
        s2 = nlp.solve(sol.x, nlp.pack_params(**par_i), scale, fixed_n=fixed)
        ok, status, msg = False, "integer_failed", f"integer stage did not converge ({s2.status})"
    else:
        s2, fixed = final
        ok, status = True, s2.status
        msg = ("closest approach within the cycle bound (soft terminal)" if options.terminal == "soft" else
               "target reached by the cycle map (integer cycle counts)") + (
            f", gait-change transients included ({n_transient} correction iterations)" if n_transient else "")
    runs, run_deltas = [], []
    for j in range(nlp.S):
        nj = int(round(fixed[j]))
        if nj <= 0:
            continue
        run_deltas.append(deltas[j])
        pj = fam.check(np.clip(s2.p[j], fam.lower, fam.upper))
        hj = float(s2.heading[j]) if s2.heading is not None else None
        runs.append(Run(tuple(map(float, pj)), nj, fam.spec(pj, hj or 0.0), hj, fam.describe(pj, hj or 0.0)))
    path = cycle_poses_runs(cmap, start, [r.p for r in runs], [r.cycles for r in runs],
                            [r.heading for r in runs] if fam.heading_control else None, full=True,
                            deltas=run_deltas)
    return Plan(swimmer, params, cmap, target, obstacles, waypoints, options, tau, tuple(runs), path, ok, status,
                msg, relaxed, starts_log, time.perf_counter() - t0, tuple(map(float, start)),
                np.array(run_deltas).reshape(-1, 3), start_tail)


def _count_tries(n, S, options):
    """Integer count vectors to try for relaxed counts ``n``: rounded, rounded up, and the longest run +-1..3."""
    base = _round_counts(n, options.cycles if options.objective == "energy" else None)
    tries = [base]
    if options.objective != "energy":  # rounding up leaves slack for gaits pinned at the box or torque bound
        up = np.ceil(n - 1e-9)
        tries += [up, up + (n > 0.5)]
    big = int(np.argmax(n))
    for dn in (1, -1, 2, -2, 3, -3):
        t = base.copy()
        t[big] = max(t[big] + dn, 0.0)
        if options.objective == "energy":
            other = int(np.argsort(-n)[1]) if S > 1 else big
            t[other] = max(t[other] - dn, 0.0)
        tries.append(t)
    return tries


def _integer_stage(nlp, x0, par, tries, scale):
    """First of the integer count vectors ``tries`` for which the NLP (counts fixed) converges."""
    for fixed in tries:
        s2 = nlp.solve(x0, nlp.pack_params(**par), scale, fixed_n=fixed)
        if s2.success and s2.violation < 1e-7:
            return s2, fixed
    return None


@lru_cache(maxsize=4)
def _transient_model(swimmer: str, params: Params):
    return make_model(swimmer, params)


def cycle_poses_runs(cmap: CycleMap, start, p, n, heading=None, full: bool = False, deltas=None) -> np.ndarray:
    """Poses at run boundaries (``full=False``) or at every cycle start (``full=True``, integer n).

    ``deltas`` (one rigid motion per run, see :mod:`swimoc.planning.transients`)
    is applied at the start of each run; the first cycle start of a run is then
    the pose after its transient.
    """
    from swimoc.planning.transients import compose

    pose = np.asarray(start, dtype=float)
    out = [pose]
    for j, (pj, nj) in enumerate(zip(p, n)):
        v = np.array(cmap(np.asarray(pj, dtype=float))).ravel()
        hj = None if heading is None else heading[j]
        if deltas is not None and len(deltas):
            if hj is None:
                pose = compose(pose, deltas[j])
            else:  # external: the offset is measured at axis 0, rotated onto the run's axis
                pose = compose(np.array([pose[0], pose[1], hj]), deltas[j])
        if full:
            seg = cycle_poses(pose, [(v[:2], float(v[2]), int(nj), hj)])
            out.extend(seg[1:])
            pose = seg[-1]
        else:
            pose = repeat_pose_np(pose, v[:2], float(v[2]), float(nj), hj)
            out.append(pose)
    return np.array(out)
