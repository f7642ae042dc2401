"""Brownian diffusion of the cargo (a sphere of radius ``a`` in a viscous fluid).

Stokes–Einstein–Debye: the translational and rotational diffusion coefficients of
a free sphere are

    D_t = kT / (6 pi mu a)          [m^2/s]
    D_r = kT / (8 pi mu a^3)        [rad^2/s]

(the tail's extra drag is neglected, which overstates the diffusion of the whole
swimmer: a conservative model for a controller).  In swimoc's non-dimensional
units (length L, time = one beat period 1/f) they become

    D_t' = D_t / (L^2 f),    D_r' = D_r / f.

A cargo of a = 5 um in water at 298 K (mu = 0.890 mPa s) gives
D_r = 1.47e-3 rad^2/s; with mu = 1.0 mPa s (water at 20 C, the round value)
D_r = 1.31e-3 rad^2/s, i.e. 1.3e-4 rad^2 per period at 10 Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from swimoc.params import check_positive

__all__ = ["BOLTZMANN", "WATER_VISCOSITY_298K", "translational_diffusion", "rotational_diffusion",
           "CargoDiffusion", "cargo_diffusion"]

#: Boltzmann constant [J/K] (exact, SI 2019).
BOLTZMANN = 1.380649e-23
#: Dynamic viscosity of water at 298.15 K [Pa s] (IAPWS: 0.8900 mPa s).
WATER_VISCOSITY_298K = 0.890e-3


def translational_diffusion(a: float, temperature: float = 298.15, mu: float = WATER_VISCOSITY_298K) -> float:
    """Stokes–Einstein translational diffusion ``kT / (6 pi mu a)`` of a sphere [m^2/s].

    Parameters
    ----------
    a : float
        Sphere radius [m].
    temperature : float
        Absolute temperature [K].
    mu : float
        Dynamic viscosity [Pa s].
    """
    a, temperature, mu = (check_positive(n, v) for n, v in (("a", a), ("temperature", temperature), ("mu", mu)))
    return BOLTZMANN * temperature / (6.0 * math.pi * mu * a)


def rotational_diffusion(a: float, temperature: float = 298.15, mu: float = WATER_VISCOSITY_298K) -> float:
    """Stokes–Einstein–Debye rotational diffusion ``kT / (8 pi mu a^3)`` of a sphere [rad^2/s].

    Parameters
    ----------
    a : float
        Sphere radius [m].
    temperature : float
        Absolute temperature [K].
    mu : float
        Dynamic viscosity [Pa s].
    """
    a, temperature, mu = (check_positive(n, v) for n, v in (("a", a), ("temperature", temperature), ("mu", mu)))
    return BOLTZMANN * temperature / (8.0 * math.pi * mu * a**3)


@dataclass(frozen=True)
class CargoDiffusion:
    """Diffusion of the cargo, dimensional and in swimoc units (length L, time one period).

    Attributes
    ----------
    D_t, D_r : float
        Dimensional translational [m^2/s] and rotational [rad^2/s] coefficients.
    D_t_nd, D_r_nd : float
        The same per period, lengths in units of L: ``D_t / (L^2 f)``, ``D_r / f``.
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
    Dt = translational_diffusion(a, temperature, mu)
    Dr = rotational_diffusion(a, temperature, mu)
    return CargoDiffusion(D_t=Dt, D_r=Dr, D_t_nd=Dt / (L**2 * f), D_r_nd=Dr / f, a=float(a), L=L, frequency=f,
                          temperature=float(temperature), mu=float(mu))
