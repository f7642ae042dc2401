"""Brownian diffusion of the spherical cargo (Stokes-Einstein-Debye).

A sphere of radius ``a`` in a fluid of viscosity ``mu`` at temperature ``T``
diffuses with

* rotational diffusion coefficient ``D_r = k_B T / (8 pi mu a^3)`` [rad^2/s],
* translational diffusion coefficient ``D_t = k_B T / (6 pi mu a)`` [m^2/s],

the inverse of the cargo's rotational / translational Stokes drag (the same
``8 pi mu a^3`` and ``6 pi mu a`` that enter ``eta_rot`` and ``eta``).  The tail's
own drag is neglected here: these are the cargo's coefficients, an upper bound
for the swimmer's.  All inputs and outputs are SI, except :class:`CargoDiffusion`'s
``*_nd`` fields, which are in swimoc's units (length L, time one beat period 1/f):

    D_t' = D_t / (L^2 f),    D_r' = D_r / f.

A cargo of a = 5 um in water at 298.15 K (mu = 0.890 mPa s) gives
D_r = 1.47e-3 rad^2/s; with mu = 1.0 mPa s (the round value; water at 20 C)
D_r = 1.31e-3 rad^2/s, i.e. 1.3e-4 rad^2 per period at 10 Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from swimoc.params import check_positive

__all__ = ["BOLTZMANN", "WATER_VISCOSITY_298K", "rotational_diffusion", "translational_diffusion",
           "thermal_energy", "CargoDiffusion", "cargo_diffusion"]

#: Dynamic viscosity of water at 298.15 K [Pa s] (IAPWS: 0.8900 mPa s).
WATER_VISCOSITY_298K = 0.890e-3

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


@dataclass(frozen=True)
class CargoDiffusion:
    """Diffusion of the cargo, dimensional and in swimoc units (length L, time one period).

    Attributes
    ----------
    D_t, D_r : float
        Dimensional translational [m^2/s] and rotational [rad^2/s] coefficients.
    D_t_nd, D_r_nd : float
        The same per period, lengths in units of L: ``D_t / (L^2 f)``, ``D_r / f``.
    a, L, frequency, temperature, mu : float
        The inputs (SI).
    """

    D_t: float
    D_r: float
    D_t_nd: float
    D_r_nd: float
    a: float
    L: float
    frequency: float
    temperature: float
    mu: float

    def to_dict(self) -> dict:
        """JSON-ready dict of all fields."""
        return {k: float(getattr(self, k)) for k in self.__dataclass_fields__}


def cargo_diffusion(a: float, L: float, frequency: float, temperature: float = 298.15,
                    mu: float = WATER_VISCOSITY_298K) -> CargoDiffusion:
    """Diffusion of a cargo of radius ``a`` on a swimmer of tail length ``L`` beating at ``frequency``.

    Parameters
    ----------
    a, L : float
        Cargo radius and tail length [m] (``rho = a / L``).
    frequency : float
        Beat frequency [Hz] (one period = one unit of swimoc time).
    temperature, mu : float
        Temperature [K] and viscosity [Pa s].
    """
    L = check_positive("L", L)
    f = check_positive("frequency", frequency)
    Dt = translational_diffusion(temperature, mu, a)
    Dr = rotational_diffusion(temperature, mu, a)
    return CargoDiffusion(D_t=Dt, D_r=Dr, D_t_nd=Dt / (L**2 * f), D_r_nd=Dr / f, a=float(a), L=L, frequency=f,
                          temperature=float(temperature), mu=float(mu))
