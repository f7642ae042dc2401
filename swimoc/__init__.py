"""swimoc: optimal control of elastic flagellar microswimmers on CasADi.

Physics: Cicconofri & DeSimone, "Motion planning and motility maps for
flagellar microswimmers" (``shared/paper/motility-maps.tex``).

Layers: :mod:`swimoc.params` and :mod:`swimoc.physics` (model equations),
:mod:`swimoc.physics.tail` (method-of-lines discretisation),
:mod:`swimoc.solvers` (time stepping, periodic orbits), :mod:`swimoc.theory`
(first-order small-eps theory), :mod:`swimoc.ocp` (optimal control).

The names below are imported on first use (PEP 562), so ``import swimoc``
loads neither CasADi nor SciPy, matplotlib or the atlas machinery
(``tests/test_startup.py``).
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: public name -> module that defines it
_LAZY = {
    "Params": "swimoc.params",
    "ExternalSwimmer": "swimoc.physics.external",
    "InternalSwimmer": "swimoc.physics.internal",
    "periodic_orbit": "swimoc.solvers.orbit",
    "periodic_orbits": "swimoc.solvers.orbit",
    "simulate": "swimoc.solvers.timestep",
    "OrbitResult": "swimoc.solvers.result",
    "OrbitBatch": "swimoc.solvers.spectral_batch",
    "Simulation": "swimoc.solvers.timestep",
    "SolverError": "swimoc.solvers.result",
    "Gait": "swimoc.gaits",
    "Sinusoid": "swimoc.gaits",
    "Fourier": "swimoc.gaits",
    "PeriodicSpline": "swimoc.gaits",
    "Expression": "swimoc.gaits",
    "parse_gait_spec": "swimoc.gaits",
    "velocity_modulated": "swimoc.gaits",
}

__all__ = [
    "Params", "ExternalSwimmer", "InternalSwimmer", "periodic_orbit", "periodic_orbits", "simulate", "OrbitResult",
    "OrbitBatch", "Simulation", "SolverError", "Gait", "Sinusoid", "Fourier", "PeriodicSpline", "Expression",
    "parse_gait_spec", "velocity_modulated", "__version__",
]


def __getattr__(name: str):
    """Import a public name's module on first access."""
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'swimoc' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
