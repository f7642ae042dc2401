"""Solvers: time integration, periodic orbits (spectral, collocation)."""

from swimoc.solvers.orbit import periodic_orbit
from swimoc.solvers.result import OrbitResult, SolverError, Trajectory
from swimoc.solvers.timestep import Simulation, simulate

__all__ = ["periodic_orbit", "simulate", "OrbitResult", "Simulation", "Trajectory", "SolverError"]
