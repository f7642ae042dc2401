"""Rigid motion of n repeated cycles in closed form (numpy and CasADi), n continuous.

Repeating one cycle of body-frame displacement ``dQ`` and rotation ``d`` n
times from the pose ``(X, phi)`` gives (paper, eq. delta_n)

    phi_n = phi + n d
    X_n   = X + R(phi) sum_{i<n} R(i d) dQ = X + S(n, d) R(phi + (n - 1) d / 2) dQ

with ``S(n, d) = sin(n d / 2) / sin(d / 2) = n sinc(n d / 2) / sinc(d / 2)`` --
smooth in ``n`` and ``d`` (the removable singularity at d = 0 is taken by a
series), so the cycle count of a run can be a continuous NLP variable.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["sinc", "repeat_pose", "repeat_pose_np", "cycle_poses"]

_SERIES = 1e-3


def sinc(u):
    """``sin(u) / u`` (1 at u = 0), smooth for CasADi and numpy arguments."""
    if isinstance(u, (ca.SX, ca.MX, ca.DM)):
        u2 = u * u
        return ca.if_else(ca.fabs(u) < _SERIES, 1.0 - u2 / 6.0 + u2 * u2 / 120.0, ca.sin(u) / (u + (u == 0)))
    u = np.asarray(u, dtype=float)
    return np.sinc(u / np.pi)


def repeat_pose(pose, dQ, dphi, n, heading=None):
    """Pose after ``n`` cycles (CasADi): ``pose = [x, y, phi]``, ``dQ`` body frame, ``dphi`` per cycle.

    With ``heading`` given (external swimmer: the mean beat axis), the run starts
    by setting phi to it (and ``dphi`` is expected to be 0).
    """
    phi0 = pose[2] if heading is None else heading
    S = n * sinc(n * dphi / 2.0) / sinc(dphi / 2.0)
    ang = phi0 + (n - 1.0) * dphi / 2.0
    c, s = ca.cos(ang), ca.sin(ang)
    x = pose[0] + S * (c * dQ[0] - s * dQ[1])
    y = pose[1] + S * (s * dQ[0] + c * dQ[1])
    return ca.vertcat(x, y, phi0 + n * dphi)


def repeat_pose_np(pose, dQ, dphi, n, heading=None) -> np.ndarray:
    """:func:`repeat_pose` in numpy (``n`` may be an array: one pose per entry, shape (len(n), 3))."""
    pose = np.asarray(pose, dtype=float)
    n = np.asarray(n, dtype=float)
    phi0 = pose[2] if heading is None else float(heading)
    S = n * sinc(n * dphi / 2.0) / sinc(dphi / 2.0)
    ang = phi0 + (n - 1.0) * dphi / 2.0
    c, s = np.cos(ang), np.sin(ang)
    out = np.stack([pose[0] + S * (c * dQ[0] - s * dQ[1]), pose[1] + S * (s * dQ[0] + c * dQ[1]),
                    phi0 + n * dphi + 0.0 * S], axis=-1)
    return out


def cycle_poses(start, runs) -> np.ndarray:
    """Cycle-start poses of a run-length schedule, shape (total + 1, 3).

    Parameters
    ----------
    start : (3,) array
        Initial pose.
    runs : iterable of (dQ, dphi, cycles, heading)
        Per run: body-frame dQ, dphi, integer cycle count, heading (None unless
        the family sets it).
    """
    poses = [np.asarray(start, dtype=float)]
    for dQ, dphi, n, heading in runs:
        k = np.arange(1, int(n) + 1)
        if k.size:
            poses.extend(repeat_pose_np(poses[-1], dQ, dphi, k, heading))
    return np.array(poses)
