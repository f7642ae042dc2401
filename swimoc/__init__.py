"""swimoc: optimal control of elastic flagellar microswimmers on CasADi.

Physics: Cicconofri & DeSimone, "Motion planning and motility maps for
flagellar microswimmers" (``shared/paper/motility-maps.tex``).

Layers: :mod:`swimoc.params` and :mod:`swimoc.physics` (model equations),
:mod:`swimoc.physics.tail` (method-of-lines discretisation),
:mod:`swimoc.solvers` (time stepping, periodic orbits), :mod:`swimoc.theory`
(first-order small-eps theory), :mod:`swimoc.ocp` (optimal control).
"""

from swimoc.gaits import Expression, Fourier, Gait, PeriodicSpline, Sinusoid, parse_gait_spec, velocity_modulated
from swimoc.params import Params
from swimoc.physics.external import ExternalSwimmer
from swimoc.physics.internal import InternalSwimmer
from swimoc.solvers import OrbitResult, Simulation, SolverError, periodic_orbit, simulate

__version__ = "0.1.0"

__all__ = [
    "Params", "ExternalSwimmer", "InternalSwimmer", "periodic_orbit", "simulate", "OrbitResult", "Simulation",
    "SolverError", "Gait", "Sinusoid", "Fourier", "PeriodicSpline", "Expression", "parse_gait_spec",
    "velocity_modulated", "__version__",
]
