"""Brownian diffusion of the spherical cargo (Stokes-Einstein-Debye).

A sphere of radius ``a`` in a fluid of viscosity ``mu`` at temperature ``T``
diffuses with

* rotational diffusion coefficient ``D_r = k_B T / (8 pi mu a^3)`` [rad^2/s],
* translational diffusion coefficient ``D_t = k_B T / (6 pi mu a)`` [m^2/s],

the inverse of the cargo's rotational / translational Stokes drag (the same
``8 pi mu a^3`` and ``6 pi mu a`` that enter ``eta_rot`` and ``eta``).  The tail's
own drag is neglected here: these are the cargo's coefficients, an upper bound
for the swimmer's.  All inputs and outputs are SI.
"""

from __future__ import annotations

import math

from swimoc.params import check_positive

__all__ = ["BOLTZMANN", "rotational_diffusion", "translational_diffusion", "thermal_energy"]

#: Boltzmann's constant [J/K] (exact in the 2019 SI).
BOLTZMANN = 1.380649e-23


def thermal_energy(temperature: float) -> float:
    """``k_B T`` [J] for a temperature in kelvin."""
    return BOLTZMANN * check_positive("temperature", temperature)


def rotational_diffusion(temperature: float, viscosity: float, radius: float) -> float:
    """``D_r = k_B T / (8 pi mu a^3)`` [rad^2/s] of a sphere (T [K], mu [Pa s], a [m])."""
    mu = check_positive("viscosity", viscosity)
    a = check_positive("radius", radius)
    return thermal_energy(temperature) / (8.0 * math.pi * mu * a**3)


def translational_diffusion(temperature: float, viscosity: float, radius: float) -> float:
    """``D_t = k_B T / (6 pi mu a)`` [m^2/s] of a sphere (T [K], mu [Pa s], a [m])."""
    mu = check_positive("viscosity", viscosity)
    a = check_positive("radius", radius)
    return thermal_energy(temperature) / (6.0 * math.pi * mu * a)
