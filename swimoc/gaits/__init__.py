"""Periodic gaits (actuation signals) with exact derivatives.

A gait is a 1-periodic ``f(t)`` (time in units of ``1/omega``): a prescribed
angle ``phi`` / ``alpha`` or a non-dimensional torque.  Every gait is
callable as ``g(t, derivative=k)`` for ``k = 0..3`` and serialises via
:meth:`Gait.to_dict` / :func:`gait_from_dict` and :meth:`Gait.spec` /
:func:`parse_gait_spec`.
"""

from swimoc.gaits.base import Gait
from swimoc.gaits.expression import Expression
from swimoc.gaits.presets import velocity_modulated
from swimoc.gaits.sinusoid import Fourier, Sinusoid
from swimoc.gaits.spec import gait_from_dict, parse_gait_spec
from swimoc.gaits.spline import PeriodicSpline
from swimoc.gaits.steps import PiecewiseConstant
from swimoc.gaits.transformed import Transformed

__all__ = [
    "Gait",
    "Sinusoid",
    "Fourier",
    "PeriodicSpline",
    "PiecewiseConstant",
    "Expression",
    "Transformed",
    "velocity_modulated",
    "parse_gait_spec",
    "gait_from_dict",
]
