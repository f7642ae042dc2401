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
        """Accept any torque: a nonzero cycle mean turns the cargo by ``dphi`` per cycle (reported).

        The linear model's orientation obeys ``T0 phidot = tau~`` at leading order, so
        there a periodic orbit needs a zero-mean torque.  The nonlinear tail's
        rotational resistance depends on its shape: a zero-mean torque without
        time symmetry turns the swimmer (``tests/test_nonlinear_switching.py``) and
        zero net rotation needs a torque with a (small) nonzero mean.  The orbit
        solvers fix the cycle mean of phi and return the rotation per cycle
        ``dphi``, which is then nonzero; a steady torque mean ``m`` gives
        ``dphi -> m / T0`` as eps -> 0 (``tests/test_nonlinear_model.py``).
        """
        return None
