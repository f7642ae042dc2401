"""Quantities with units: parse strings such as ``"20 um"`` into SI floats checked against a dimension (pint).

The lowest layer of :mod:`swimoc.units` (it imports nothing of swimoc), so that
:meth:`swimoc.Params.from_dimensional` can read strings with units without an
import circle ``params -> units -> params``.  Everything here is re-exported by
:mod:`swimoc.units`; frequencies in angular units are read as cycles per second
(see that module's docstring).
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["QUANTITY_KEYS", "NUMBER_KEYS", "unit_registry", "parse_quantity", "si_arguments"]

#: Dimensional keys of the ``[swimmer]`` table: (pint dimension, SI unit, example, required).
QUANTITY_KEYS: dict[str, tuple[str, str, str, bool]] = {
    "tail_length": ("[length]", "m", "20 um", True),
    "cargo_radius": ("[length]", "m", "3 um", True),
    "filament_radius": ("[length]", "m", "20 nm", False),
    "bending_stiffness": ("[mass] * [length] ** 3 / [time] ** 2", "N*m**2", "1.3e-20 N*m^2", False),
    "youngs_modulus": ("[mass] / [length] / [time] ** 2", "Pa", "100 GPa", False),
    "viscosity": ("[mass] / [length] / [time]", "Pa*s", "1 mPa*s", True),
    "frequency": ("1 / [time]", "Hz", "10 Hz", True),
    "temperature": ("[temperature]", "K", "20 degC", False),
    "drag_par": ("[mass] / [length] / [time]", "Pa*s", "1.0e-3 Pa*s", False),
    "drag_perp": ("[mass] / [length] / [time]", "Pa*s", "1.7e-3 Pa*s", False),
    "fluid_density": ("[mass] / [length] ** 3", "kg/m**3", "998 kg/m^3", False),
}
#: Plain-number keys (Cox's cross-section constants).
NUMBER_KEYS = ("lambda_par", "lambda_perp")

_REGISTRY = None


def unit_registry():
    """The shared pint ``UnitRegistry`` (created on first use; offset units such as degC allowed)."""
    global _REGISTRY
    if _REGISTRY is None:
        import pint

        _REGISTRY = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    return _REGISTRY


def parse_quantity(key: str, value: Any, unit: str | None = None, *, where: str = "[swimmer]",
                   name: str | None = None) -> float:
    """The SI magnitude of ``value`` (a string with a unit, or a pint Quantity), checked against ``key``'s dimension.

    Parameters
    ----------
    key : str
        One of :data:`QUANTITY_KEYS` (gives the expected dimension and SI unit), or
        any name when ``unit`` is given.
    value : str or pint.Quantity
        E.g. ``"20 um"``, ``"1 mPa*s"``, ``"20 degC"``.
    unit : str, optional
        Target unit (default: the key's SI unit).
    where : str
        Prefix of the key in error messages (the TOML table).
    name : str, optional
        Name used in error messages instead of ``where.key``.

    Returns
    -------
    float
        The magnitude in ``unit``.  Frequencies in angular units are converted
        to cycles per second (see the module docstring).

    Raises
    ------
    ValueError
        One line naming ``where.key``: no unit, unknown unit, wrong dimension, not finite.
    """
    import pint

    if name is None:
        name = f"{where}.{key}" if where else key
    ureg = unit_registry()
    target = unit or QUANTITY_KEYS[key][1]
    example = QUANTITY_KEYS[key][2] if key in QUANTITY_KEYS else f"1 {target}"
    if isinstance(value, bool) or isinstance(value, (int, float)):
        raise ValueError(f"{name} needs a unit: give a string such as {example!r}, got {value!r}")
    if isinstance(value, str):
        try:
            q = ureg.Quantity(value.strip())
        except (pint.PintError, ValueError, TypeError, SyntaxError, AttributeError) as exc:
            msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ValueError(f"{name}: cannot read {value!r} as a quantity with a unit ({msg})") from None
    elif hasattr(value, "to") and hasattr(value, "magnitude"):
        q = ureg.Quantity(value.magnitude, str(value.units))
    else:
        raise ValueError(f"{name} must be a string with a unit such as {example!r}, got {value!r}")
    want = ureg.get_dimensionality(target)
    if q.dimensionality != want:
        got = "dimensionless" if q.dimensionless else str(q.dimensionality)
        raise ValueError(f"{name}: {value!r} has dimension {got}, expected {want} (e.g. {example!r})")
    angular = key == "frequency" and "radian" in dict(q.to_root_units().unit_items())
    try:
        mag = float((q.to("turn / s") if angular else q.to(target)).magnitude)
    except (pint.PintError, TypeError, ValueError) as exc:  # pragma: no cover - dimensions already checked
        raise ValueError(f"{name}: cannot convert {value!r} to {target} ({exc})") from None
    if not math.isfinite(mag):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return mag


#: ``Params.from_dimensional`` argument -> key of :data:`QUANTITY_KEYS`.
_FROM_DIMENSIONAL = {"L": "tail_length", "a": "cargo_radius", "r_f": "filament_radius", "mu": "viscosity",
                     "omega": "frequency", "B": "bending_stiffness", "E": "youngs_modulus"}


def si_arguments(**kwargs: Any) -> tuple:
    """SI floats for :meth:`swimoc.Params.from_dimensional`'s arguments (strings with units parsed, numbers kept).

    Keyword names ``L, a, r_f, mu, omega, B, E``; returns their values in that order.
    """
    out = []
    for arg, key in _FROM_DIMENSIONAL.items():
        v = kwargs.get(arg)
        out.append(parse_quantity(key, v, where="", name=arg) if isinstance(v, str) or hasattr(v, "magnitude")
                   else v)
    return tuple(out)
