"""Externally actuated swimmer with a geometrically nonlinear tail clamped to the cargo.

The tail's base direction is the cargo axis, ``beta = phi`` (clamped joint).
Drives: ``angle`` (phi(t) prescribed, inputs ``(phi, phidot)``, the torque
tau~ = tau_ext / eps is an output) and ``torque`` (tau~(t) prescribed, phi a
state, phidot algebraic).  Equations: :mod:`swimoc.physics.nonlinear.model`.
"""

from __future__ import annotations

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
