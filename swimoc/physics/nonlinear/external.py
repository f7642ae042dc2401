"""Externally actuated swimmer with a geometrically nonlinear tail clamped to the cargo.

The tail's base direction is the cargo axis, ``beta = phi`` (clamped joint).
Drives: ``angle`` (phi(t) prescribed, inputs ``(phi, phidot)``, the torque
tau~ = tau_ext / eps is an output) and ``torque`` (tau~(t) prescribed, phi a
state, phidot algebraic).  Equations: :mod:`swimoc.physics.nonlinear.model`.
"""

from __future__ import annotations

import numpy as np

from swimoc.physics.dae import SwimmerDAE
from swimoc.physics.nonlinear.model import NonlinearSwimmer

__all__ = ["NonlinearExternalSwimmer"]


class NonlinearExternalSwimmer(NonlinearSwimmer):
    """Externally actuated swimmer, geometrically nonlinear tail (see module docs).

    Same constructor and DAE contract as :class:`swimoc.physics.external.ExternalSwimmer`
    (states ``c, [phi], Qx, Qy``; algebraics ``ux, uy, [phidot], cdot...``); the
    periodic orbit is found by the collocation solver (there is no linear core).
    """

    kind = "external"
    angle = "phi"

    def _build(self) -> SwimmerDAE:
        return self._assemble(internal=False)

    def check_orbit(self, orbit) -> None:
        """Torque drive: reject torques with a nonzero cycle mean (the cargo spins: no periodic orbit).

        The orbit solvers fix the cycle mean of phi instead of its periodicity (phi is
        defined up to a constant), so such a torque would otherwise come back as a
        "periodic" orbit whose phi drifts by ``phi(1) - phi(0)`` per cycle.
        """
        if self.drive != "torque":
            return
        phi = orbit.sample("phi")
        drift = abs(float(phi[-1] - phi[0]))
        if drift > 1e-6 * max(1.0, float(np.ptp(phi))):
            raise ValueError(f"tau: the torque has a nonzero cycle mean; phi drifts by {drift:.3g} rad per cycle "
                             "(the cargo spins) and there is no periodic orbit: give a zero-mean torque")
