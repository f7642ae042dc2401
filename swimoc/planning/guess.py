"""Initial guesses for the planner: characteristic gaits and Dubins-like turn/straight runs.

The guess treats the swimmer as a car of bounded curvature: it turns on the
fastest-turning admissible gait until its direction of travel points at the
next via point, then swims straight on the fastest straight gait (for a
target heading, a last turn).  Via points around obstacles give the
left/right detours among the planner's starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swimoc.planning.cyclemap import CycleMap
from swimoc.planning.motion import repeat_pose_np

__all__ = ["Characteristic", "characteristic_gaits", "leg_guess", "cs_path", "csc_path", "wrap"]


def wrap(a: float) -> float:
    """Angle wrapped into (-pi, pi]."""
    return float(math.pi - (math.pi - a) % (2.0 * math.pi))


@dataclass(frozen=True)
class Characteristic:
    """The straight gait (largest |dQ| with dphi = 0) and the fastest left/right turns under a torque bound."""

    straight: np.ndarray
    left: np.ndarray
    right: np.ndarray
    beta: float  # direction of travel of the straight gait in the body frame
    speed: float  # |dQ| of the straight gait per cycle

    def outputs(self, cmap: CycleMap, p):
        """``(dQ, dphi)`` of parameters ``p`` from the map."""
        v = np.array(cmap(p)).ravel()
        return v[:2], float(v[2])


def characteristic_gaits(cmap: CycleMap, torque_max: float, n: int = 41) -> Characteristic:
    """Search the map on an ``n``-point-per-axis grid for the characteristic gaits (torque <= bound).

    Raises
    ------
    ValueError
        If no gait of the family satisfies the torque bound.
    """
    fam = cmap.family
    axes = [np.linspace(lo, hi, n) for lo, hi in zip(fam.lower, fam.upper)]
    mesh = np.meshgrid(*axes, indexing="ij")
    pts = np.column_stack([m.ravel() for m in mesh])
    vals = np.array(cmap.function.map(pts.shape[0])(pts.T))
    ok = vals[3] <= torque_max * (1.0 - 1e-6)
    if not np.any(ok):
        raise ValueError(f"torque_max = {torque_max:.4g} is below the torque of every gait of the family "
                         f"(min {np.min(vals[3]):.4g})")
    speed = np.hypot(vals[0], vals[1])
    dphi = vals[2]
    if fam.heading_control:
        i = int(np.argmax(np.where(ok, speed, -np.inf)))
        s = pts[i]
        return Characteristic(s, s, s, float(math.atan2(vals[1, i], vals[0, i])), float(speed[i]))
    small = np.abs(dphi) <= 1e-3 * max(np.max(np.abs(dphi[ok])), 1e-300)
    i = int(np.argmax(np.where(ok & small, speed, -np.inf)))
    il = int(np.argmax(np.where(ok, dphi, -np.inf)))
    ir = int(np.argmin(np.where(ok, dphi, np.inf)))
    return Characteristic(pts[i], pts[il], pts[ir], float(math.atan2(vals[1, i], vals[0, i])), float(speed[i]))


def _mod2pi(a: float) -> float:
    return float(a % (2.0 * math.pi))


def _turn(d0: float, d1: float, side: int) -> float:
    """Signed turn from direction d0 to d1: side +1 counter-clockwise (>= 0), -1 clockwise (<= 0)."""
    return _mod2pi(d1 - d0) if side > 0 else -_mod2pi(d0 - d1)


def _perp(psi: float, side: int) -> np.ndarray:
    """Unit vector from a turning circle's centre to the point of travel direction ``psi`` on it."""
    return side * np.array([math.sin(psi), -math.cos(psi)])


def cs_path(x0, psi0, target, r: float, side: int):
    """Turn (side +1 left / -1 right, radius r) then straight to ``target``: ``(turn, length)`` or None."""
    c = np.asarray(x0) - r * _perp(psi0, side)
    v = np.asarray(target) - c
    D = float(np.hypot(*v))
    if D <= r:
        return None
    ell = math.sqrt(D * D - r * r)
    psi = math.atan2(v[1], v[0]) + side * math.atan2(r, ell)
    return _turn(psi0, psi, side), ell


def csc_path(x0, psi0, x1, psi1, r: float, s1: int, s2: int):
    """Dubins CSC word (turn s1, straight, turn s2; radius r): ``(turn1, length, turn2)`` or None."""
    c1 = np.asarray(x0) - r * _perp(psi0, s1)
    c2 = np.asarray(x1) - r * _perp(psi1, s2)
    v = c2 - c1
    D = float(np.hypot(*v))
    ang = math.atan2(v[1], v[0])
    if s1 == s2:
        psi, ell = ang, D
    else:
        if D < 2.0 * r:
            return None
        ell = math.sqrt(D * D - 4.0 * r * r)
        psi = ang + s1 * math.atan2(2.0 * r, ell)
    return _turn(psi0, psi, s1), ell, _turn(psi, psi1, s2)


def leg_guess(cmap: CycleMap, ch: Characteristic, pose, point, heading=None, direction: int = 0,
              final_direction: int = 0):
    """Dubins-like runs ``[(p, n, heading)]`` from ``pose`` to ``point`` (and heading, if given).

    The swimmer is treated as a car travelling in direction ``phi + beta``
    (``beta``: the straight gait's body-frame direction of travel) with the
    turning radius of the fastest turning gait.  ``direction`` (+1/-1/0) picks
    the first turn's side (0: the shorter path), ``final_direction`` the last
    turn's.  Returns the runs and the end pose the guess predicts.
    """
    pose = np.asarray(pose, dtype=float)
    point = np.asarray(point, dtype=float)
    dQs, dphis = ch.outputs(cmap, ch.straight)
    if cmap.family.heading_control:
        dist = np.hypot(*(point - pose[:2]))
        th = math.atan2(*(point - pose[:2])[::-1]) - ch.beta
        n = dist / np.hypot(*dQs)
        return [(ch.straight, n, th)], repeat_pose_np(pose, dQs, 0.0, n, heading=th)
    dQl, dphil = ch.outputs(cmap, ch.left)
    r = float(np.hypot(*dQl) / abs(dphil))
    psi0 = pose[2] + ch.beta
    sides = (direction,) if direction else (1, -1)
    best = None
    if heading is None:
        for s in sides:
            w = cs_path(pose[:2], psi0, point, r, s)
            if w is not None and (best is None or r * abs(w[0]) + w[1] < best[0]):
                best = (r * abs(w[0]) + w[1], [(s, w[0]), (0, w[1])])
    else:
        finals = (final_direction,) if final_direction else (1, -1)
        for s1 in sides:
            for s2 in finals:
                w = csc_path(pose[:2], psi0, point, heading + ch.beta, r, s1, s2)
                if w is not None:
                    length = r * (abs(w[0]) + abs(w[2])) + w[1]
                    if best is None or length < best[0]:
                        best = (length, [(s1, w[0]), (0, w[1]), (s2, w[2])])
    if best is None:  # too close to turn onto the point: swim straight away first, then retry
        n = 2.0 * r / np.hypot(*dQs)
        mid = repeat_pose_np(pose, dQs, dphis, n)
        runs, end = leg_guess(cmap, ch, mid, point, heading, direction, final_direction)
        return [(ch.straight, n, None)] + runs, end
    runs, cur = [], pose
    for side, amount in best[1]:
        if side == 0:
            p, n = ch.straight, amount / np.hypot(*dQs)
        else:
            p = ch.left if side > 0 else ch.right
            n = abs(amount) / abs(ch.outputs(cmap, p)[1])
        dQ, dphi = ch.outputs(cmap, p)
        cur = repeat_pose_np(cur, dQ, dphi, n)
        runs.append((p, float(n), None))
    return runs, cur
