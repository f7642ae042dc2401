"""Solvers: time integration, periodic orbits (spectral, collocation), Floquet multipliers."""

from swimoc.solvers.orbit import periodic_orbit, periodic_orbits
from swimoc.solvers.result import OrbitResult, SolverError, Trajectory
from swimoc.solvers.spectral_batch import OrbitBatch
from swimoc.solvers.timestep import Simulation, simulate

__all__ = ["periodic_orbit", "periodic_orbits", "simulate", "OrbitResult", "OrbitBatch", "Simulation", "Trajectory",
           "SolverError"]
