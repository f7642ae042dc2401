"""Geometrically nonlinear tails (issue #12): inextensible Kirchhoff filament, no small-deflection approximation.

``NonlinearExternalSwimmer`` (clamped joint) and ``NonlinearInternalSwimmer``
(hinged joint), each under a prescribed angle or torque, behind the same
:class:`~swimoc.physics.dae.SwimmerDAE` contract as the linear models, so
:func:`swimoc.solvers.periodic_orbit` (collocation) and
:func:`swimoc.solvers.simulate` serve them unchanged.
"""

from swimoc.physics.nonlinear.basis import AngleBasis, angle_basis
from swimoc.physics.nonlinear.external import NonlinearExternalSwimmer
from swimoc.physics.nonlinear.internal import NonlinearInternalSwimmer
from swimoc.physics.nonlinear.model import DEFAULT_MODES, NonlinearSwimmer

__all__ = ["NonlinearSwimmer", "NonlinearExternalSwimmer", "NonlinearInternalSwimmer", "AngleBasis",
           "angle_basis", "DEFAULT_MODES"]
