"""The rigid motion by which a gait change displaces the swimmer beyond its periodic motion.

When run j starts, the tail is in the periodic state of the previous gait (or
straight, at the start), not in the new gait's: it relaxes within a fraction of
a period (rate ~ beta_1^4 / eps), but the cargo's rotation and displacement
during that transient leave a permanent offset.  Measured by the time stepper
over ``cycles`` cycles of the new gait from the old state and compared with
the same number of periodic cycles:

    g_actual = delta (+) g_periodic^cycles   =>   delta = g_actual (+) (g_periodic^cycles)^-1

(rigid motions composed in the frame of the run start).  At rho = 0.2,
eps = 0.7 a start from the straight tail turns the swimmer by up to ~0.03 rad
and a switch between the extreme turning gaits by ~0.005-0.02 rad, i.e. tens
of cycles' worth of turning: the planner accounts for them.
"""

from __future__ import annotations

import numpy as np

__all__ = ["compose", "inverse", "transient_offsets", "periodic_tail_state"]


def compose(a, b) -> np.ndarray:
    """Rigid motion ``a (+) b``: first a, then b expressed in a's end frame; poses as (x, y, phi)."""
    c, s = np.cos(a[2]), np.sin(a[2])
    return np.array([a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2]])


def inverse(a) -> np.ndarray:
    """Inverse rigid motion of ``a``."""
    c, s = np.cos(a[2]), np.sin(a[2])
    return np.array([-(c * a[0] + s * a[1]), -(-s * a[0] + c * a[1]), -a[2]])


def periodic_tail_state(model, gait) -> np.ndarray:
    """Tail modes of ``gait``'s periodic orbit at the cycle start (t = 0)."""
    from swimoc.solvers import periodic_orbit

    orb = periodic_orbit(model, gait)
    return np.asarray(orb.trajectory.x[: model.nodes, 0], dtype=float), orb


def transient_offsets(model, gaits, c_start=None, cycles: int = 2, steps_per_period: int = 32) -> np.ndarray:
    """``delta_j`` (shape (len(gaits), 3)) of a sequence of gaits played back to back.

    Parameters
    ----------
    model : SwimmerModel
        Angle-driven internal swimmer.
    gaits : sequence of Gait
        One per run, in order.
    c_start : array, optional
        Tail modes at the start of the first run (default: straight tail).
    cycles : int
        Cycles over which the transient is measured (it decays within a fraction of one).
    """
    from swimoc.solvers import simulate

    out = np.zeros((len(gaits), 3))
    c_prev = None if c_start is None else np.asarray(c_start, dtype=float)
    for j, g in enumerate(gaits):
        c_per, orb = periodic_tail_state(model, g)
        sim = simulate(model, g, periods=cycles, steps_per_period=steps_per_period, c0=c_prev)
        tr = sim.trajectory
        actual = np.array([tr["Qx"][-1], tr["Qy"][-1], tr.outputs["phi"][-1] - tr.outputs["phi"][0]])
        one = np.array([orb.dQ[0], orb.dQ[1], orb.dphi])
        per = one
        for _ in range(cycles - 1):
            per = compose(per, one)
        out[j] = compose(actual, inverse(per))
        c_prev = c_per
    return out
