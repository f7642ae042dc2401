"""Internally actuated swimmer with a geometrically nonlinear tail hinged to the cargo.

The tail's base direction is ``beta = phi + alpha``: the hinge fixes the
tangent at the joint at the angle alpha to the cargo axis, and the joint
torque tau_int = eps tau~ (acting on the tail, the opposite one on the
cargo) does the work ``eps tau~ alphadot``.  Drives: ``angle`` (alpha(t)
prescribed, inputs ``(alpha, alphadot)``) and ``torque`` (tau~(t) prescribed,
alpha a state).  Equations: :mod:`swimoc.physics.nonlinear.model`.
"""

from __future__ import annotations

import numpy as np

from swimoc.physics.dae import SwimmerDAE
from swimoc.physics.internal import ALPHA_LIMIT
from swimoc.physics.nonlinear.model import NonlinearSwimmer

__all__ = ["NonlinearInternalSwimmer"]


class NonlinearInternalSwimmer(NonlinearSwimmer):
    """Internally actuated swimmer, geometrically nonlinear tail (see module docs).

    States ``c, [alpha], phi, Qx, Qy``; algebraics ``ux, uy, phidot, [alphadot], cdot...``.
    As for the linear model, |alpha| must stay below pi/2 (the tail's base
    would point into the cargo).
    """

    kind = "internal"
    angle = "alpha"
    default_intervals = 32
    angle_limit = ALPHA_LIMIT

    def _build(self) -> SwimmerDAE:
        return self._assemble(internal=True)

    def check_gait(self, gait) -> None:
        """Angle drive: reject gaits with max |alpha| >= pi/2 (ValueError naming alpha)."""
        if self.drive == "angle":
            amax = float(np.max(np.abs(gait(np.linspace(0.0, 1.0, 2049)))))
            if amax >= ALPHA_LIMIT:
                raise ValueError(f"alpha must stay in |alpha| < pi/2 for the internal swimmer; "
                                 f"the gait reaches |alpha| = {amax:.4g}")

    def check_orbit(self, orbit) -> None:
        """Torque drive: the realised alpha(t) must stay in |alpha| < pi/2."""
        amax = float(np.max(np.abs(orbit.sample("alpha"))))
        if amax >= ALPHA_LIMIT:
            raise ValueError(f"alpha must stay in |alpha| < pi/2 for the internal swimmer; the torque "
                             f"drives it to |alpha| = {amax:.4g}: lower the torque")

    def inputs(self, gait, t: np.ndarray) -> np.ndarray:
        """Drive inputs at times ``t`` (checks |alpha| < pi/2 for the angle drive)."""
        u = super().inputs(gait, t)
        if self.drive == "angle" and np.max(np.abs(u[0])) >= ALPHA_LIMIT:
            raise ValueError(f"alpha must stay in |alpha| < pi/2 for the internal swimmer; "
                             f"the gait reaches |alpha| = {np.max(np.abs(u[0])):.4g}")
        return u
