"""Solvers: time integration, periodic orbits (spectral, collocation), Floquet multipliers.

The public names are imported on first access (so that the spectral orbit of
``swimoc simulate external`` does not load the collocation and time-stepping solvers).
"""

import importlib

#: public name -> module that defines it
_LAZY = {
    "periodic_orbit": "swimoc.solvers.orbit",
    "periodic_orbits": "swimoc.solvers.orbit",
    "OrbitResult": "swimoc.solvers.result",
    "SolverError": "swimoc.solvers.result",
    "Trajectory": "swimoc.solvers.result",
    "OrbitBatch": "swimoc.solvers.spectral_batch",
    "Simulation": "swimoc.solvers.timestep",
    "simulate": "swimoc.solvers.timestep",
}

__all__ = ["periodic_orbit", "periodic_orbits", "simulate", "OrbitResult", "OrbitBatch", "Simulation", "Trajectory",
           "SolverError"]


def __getattr__(name: str):
    """Import a public name's module on first access."""
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'swimoc.solvers' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
