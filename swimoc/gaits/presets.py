"""Named gait families from the paper."""

from __future__ import annotations

from swimoc.gaits.base import finite_float
from swimoc.gaits.expression import Expression

__all__ = ["velocity_modulated"]


def velocity_modulated(amplitude, modulation, offset=0.0) -> Expression:
    """Velocity-modulated gait ``offset + amplitude*sin(2 pi t + modulation*cos(2 pi t))``.

    The paper's Figure 3 / Figure 6 style non-sinusoidal actuation: same range
    ``offset +- |amplitude|`` as the sinusoid, but the angle sweeps one half
    of its range fast and the other slowly.  With ``theta = 2 pi t`` the phase
    rate is ``2 pi (1 - modulation*sin(theta))``.

    Sign convention (checked numerically in ``tests/test_gaits.py``): for
    ``amplitude > 0`` and ``0 < modulation < 1`` the gait is **fast where
    f < offset** (short, fast down-beat) and slow where ``f > offset``, as in
    the paper's Fig. 3(a) (``phi-dot`` small for ``phi > 0``, large for
    ``phi < 0``).  E.g. for ``modulation = 0.5`` it spends about 36 % of the
    cycle below ``offset``.  A negative ``modulation`` (or negating the
    gait) gives the mirrored behaviour.  ``|modulation| < 1`` keeps the phase
    monotone; larger values are allowed but make the beat non-monotone.

    Note the cycle mean is ``offset + amplitude * J1(modulation)`` (Bessel
    function of the first kind), not ``offset``.

    Parameters
    ----------
    amplitude, modulation, offset : float
        Finite reals.

    Returns
    -------
    Expression
        The gait, with exact derivatives.
    """
    a = finite_float("amplitude", amplitude)
    m = finite_float("modulation", modulation)
    o = finite_float("offset", offset)
    return Expression(f"({o!r}) + ({a!r})*sin(2*pi*t + ({m!r})*cos(2*pi*t))")
