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

    def check_gait(self, gait) -> None:
        """Torque drive: reject torques with a nonzero cycle mean (the cargo would spin: no periodic orbit).

        The orbit solvers fix the cycle mean of phi instead of its periodicity (phi is
        defined up to a constant), so such a torque would otherwise come back as a
        "periodic" orbit whose phi drifts every cycle.
        """
        if self.drive != "torque":
            return
        t = np.arange(8192) / 8192.0
        tau = np.asarray(gait(t), dtype=float)
        mean = float(np.mean(tau))
        if abs(mean) > 1e-6 * max(float(np.max(np.abs(tau))), 1e-300):
            raise ValueError(f"tau: the torque has a nonzero cycle mean ({mean:.3g}): the cargo would spin and "
                             "there is no periodic orbit; give a zero-mean torque")
