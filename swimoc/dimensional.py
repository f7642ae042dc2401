"""Physical units out: the ``dimensional`` block of a result.

Given a :class:`swimoc.units.DimensionalSwimmer` and a non-dimensional result
(:class:`~swimoc.solvers.result.OrbitResult`, :class:`~swimoc.ocp.OCPResult`,
or the dict of ``swimoc simulate --json``), :func:`dimensional_block` returns
``{name: {"value": ..., "unit": ...}}`` with

===========================  ==========  =====================================================
``displacement_per_cycle``   um          ``dQ L`` (2 components, the result's frame)
``distance_per_cycle``       um          ``|dQ| L``
``speed``                    um/s        ``|dQ| L f`` (net, cycle to cycle)
``velocity``                 um/s        ``dQ L f``
``rotation_per_cycle``       rad         ``dphi``
``rotation_rate``            rad/s       ``dphi f``
``peak_torque``              pN*um       ``max|tau~| xi_perp f L^3`` (= ``eps B/L max|tau~|``)
``mean_power``               fW          ``<tau~ x rate> xi_perp f^2 L^3``
``machin``, ``sperm``        1           ``eps``, ``(2 pi eps)^(1/4)``
``rotational_diffusion``     rad^2/s     cargo, ``kT / (8 pi mu a^3)`` (with a temperature)
``translational_diffusion``  um^2/s      cargo, ``kT / (6 pi mu a)`` (with a temperature)
``reynolds``                 1           ``rho_f f L^2 / mu`` (with a fluid density)
===========================  ==========  =====================================================

``rate`` is the actuated angle's rate (``phidot`` for the external swimmer,
``alphadot`` for the internal one), so ``mean_power`` is the mean actuation
power, equal over a periodic cycle to the mean viscous dissipation.  Every unit
string parses with pint.
"""

from __future__ import annotations

import json
import math
from typing import Any, Mapping

import numpy as np

from swimoc.units import DimensionalSwimmer, load_swimmer

__all__ = ["dimensional_block", "check_consistent", "result_params", "quantities", "mean_actuation_power", "entry", "format_block", "dimensionalise_atlas",
           "UNITS"]

#: Output units of the dimensional block (SI factor to the output unit in brackets).
UNITS: dict[str, tuple[str, float]] = {
    "displacement_per_cycle": ("um", 1e6),
    "distance_per_cycle": ("um", 1e6),
    "speed": ("um/s", 1e6),
    "velocity": ("um/s", 1e6),
    "rotation_per_cycle": ("rad", 1.0),
    "rotation_rate": ("rad/s", 1.0),
    "peak_torque": ("pN*um", 1e18),
    "mean_power": ("fW", 1e15),
    "machin": ("1", 1.0),
    "sperm": ("1", 1.0),
    "rotational_diffusion": ("rad^2/s", 1.0),
    "translational_diffusion": ("um^2/s", 1e12),
    "reynolds": ("1", 1.0),
    "frequency": ("Hz", 1.0),
    "tail_length": ("um", 1e6),
}


def entry(name: str, si_value: Any) -> dict[str, Any]:
    """``{"value": ..., "unit": ...}`` for quantity ``name`` given in SI (lists stay lists)."""
    unit, factor = UNITS[name]
    if np.ndim(si_value):
        return {"value": [float(v) * factor for v in np.asarray(si_value, dtype=float)], "unit": unit}
    return {"value": float(si_value) * factor, "unit": unit}


def _cycle_mean(t: np.ndarray, v: np.ndarray) -> float:
    """Mean of a 1-periodic sampled function over one period (periodic rectangle / trapezoid rule)."""
    t, v = np.asarray(t, dtype=float), np.asarray(v, dtype=float)
    if t[-1] >= 1.0 - 1e-12:  # closed grid: drop the repeated end point
        t, v = t[:-1], v[:-1]
    dt = np.diff(np.append(t, t[0] + 1.0))
    if np.allclose(dt, dt[0], rtol=1e-9, atol=0.0):
        return float(np.mean(v))
    return float(np.sum(0.5 * (v + np.roll(v, -1)) * dt))


def mean_actuation_power(result: Any) -> float:
    """Mean ``tau~ x rate`` over the cycle of an orbit (non-dimensional; times xi_perp f^2 L^3 gives watts).

    ``rate`` is ``phidot`` (external swimmer) or ``alphadot`` (internal swimmer).
    """
    from swimoc.registry import swimmer as family

    name = dict(getattr(result, "model", {}) or {}).get("swimmer", "external")
    rate = family(name).angle + "dot"  # phidot (external), alphadot (internal)
    return _cycle_mean(result.t, np.asarray(result.sample("torque")) * np.asarray(result.sample(rate)))


def quantities(result: Any) -> dict[str, Any]:
    """The non-dimensional ``dQ, dphi, torque_peak, mean_power`` of a result (orbit, OCP result or dict)."""
    if isinstance(result, Mapping):
        peak = result.get("torque_peak", result.get("torque_max"))
        power = result.get("mean_power")
        return {"dQ": np.asarray(result["dQ"], dtype=float), "dphi": float(result["dphi"]),
                "torque_peak": None if peak is None else float(peak),
                "mean_power": None if power is None else float(power)}
    peak = getattr(result, "torque_peak", None)
    peak = result.torque_max if peak is None else peak
    if hasattr(result, "energy"):  # OCPResult: actuation work per period = mean power (period 1)
        power = result.energy
    else:
        power = mean_actuation_power(result)
    return {"dQ": np.asarray(result.dQ, dtype=float), "dphi": float(result.dphi), "torque_peak": float(peak),
            "mean_power": None if power is None or not math.isfinite(float(power)) else float(power)}


def result_params(result: Any) -> dict[str, float] | None:
    """The non-dimensional parameters a result was computed with (None if it does not say)."""
    if isinstance(result, Mapping):
        return result.get("params")
    model = getattr(result, "model", None)
    if isinstance(model, Mapping) and "params" in model:
        return dict(model["params"])
    for holder in (getattr(result, "problem", None), result):
        p = getattr(holder, "params", None)
        if p is not None and hasattr(p, "to_dict"):
            return p.to_dict()
    return None


def check_consistent(swimmer: DimensionalSwimmer, result: Any, rtol: float = 1e-6) -> None:
    """Raise ``ValueError`` if ``result`` was computed for other non-dimensional numbers than ``swimmer``'s.

    Converting a result with another swimmer's scales would give physical numbers for a swimmer that was
    never solved.
    """
    got = result_params(result)
    if not got:
        return
    mine = swimmer.params.to_dict()
    for k in ("eps", "rho", "gamma", "eta", "eta_rot"):
        if k in got and not math.isclose(float(got[k]), mine[k], rel_tol=rtol):
            raise ValueError(f"the result was computed with {k} = {float(got[k]):.6g}, the swimmer has "
                             f"{k} = {mine[k]:.6g}: solve for swimmer.params first")


def dimensional_block(swimmer: DimensionalSwimmer | Mapping | str, result: Any = None) -> dict[str, dict]:
    """The ``dimensional`` block (see the module docstring) of ``result`` for ``swimmer``.

    Parameters
    ----------
    swimmer : DimensionalSwimmer, mapping or path
        The physical description (a ``[swimmer]`` table or a TOML file is parsed).
    result : OrbitResult, OCPResult, dict or None
        Without a result only the swimmer's own numbers (Machin, Sperm,
        diffusion, Reynolds) are returned.

    Returns
    -------
    dict
        ``{name: {"value": float or list, "unit": str}}``.
    """
    sw = load_swimmer(swimmer)
    sc = sw.scales()
    out: dict[str, dict] = {}
    if result is not None:
        check_consistent(sw, result)
        q = quantities(result)
        dq = q["dQ"] * sc["length"]
        out["displacement_per_cycle"] = entry("displacement_per_cycle", dq)
        out["distance_per_cycle"] = entry("distance_per_cycle", float(np.linalg.norm(dq)))
        out["speed"] = entry("speed", float(np.linalg.norm(dq)) * sw.frequency)
        out["velocity"] = entry("velocity", dq * sw.frequency)
        out["rotation_per_cycle"] = entry("rotation_per_cycle", q["dphi"])
        out["rotation_rate"] = entry("rotation_rate", q["dphi"] * sw.frequency)
        if q["torque_peak"] is not None:
            out["peak_torque"] = entry("peak_torque", q["torque_peak"] * sc["torque"])
        if q["mean_power"] is not None:
            out["mean_power"] = entry("mean_power", q["mean_power"] * sc["power"])
    out["frequency"] = entry("frequency", sw.frequency)
    out["tail_length"] = entry("tail_length", sw.tail_length)
    out["machin"] = entry("machin", sw.machin)
    out["sperm"] = entry("sperm", sw.sperm)
    diff = sw.diffusion()
    if diff is not None:
        out["rotational_diffusion"] = entry("rotational_diffusion", diff["rotational"])
        out["translational_diffusion"] = entry("translational_diffusion", diff["translational"])
    if sw.reynolds is not None:
        out["reynolds"] = entry("reynolds", sw.reynolds)
    return out


def format_block(block: Mapping[str, Mapping[str, Any]]) -> str:
    """Human-readable lines ``name = value unit`` of a dimensional block (for the CLI's text output)."""
    lines = []
    for k, e in block.items():
        v = e["value"]
        txt = "(" + ", ".join(f"{x:.4g}" for x in v) + ")" if isinstance(v, list) else f"{v:.4g}"
        unit = "" if e["unit"] == "1" else f" {e['unit']}"
        lines.append(f"  {k.replace('_', ' ')} = {txt}{unit}")
    return "\n".join(lines)


#: Atlas variables and how to convert them: (output name, source, kind); kind in length/rate/torque.
_ATLAS = (("speed", "dQ_abs", "velocity"), ("velocity_x", "dQ_x", "velocity"), ("velocity_y", "dQ_y", "velocity"),
          ("speed_fo", "dQ_abs_fo", "velocity"), ("rotation_rate", "dphi", "rate"),
          ("rotation_rate_fo", "dphi_fo", "rate"), ("peak_torque", "torque_max", "torque"),
          ("opt_velocity_x", "opt_dQ_x", "velocity"), ("opt_velocity_y", "opt_dQ_y", "velocity"),
          ("opt_rotation_rate", "opt_dphi", "rate"), ("opt_peak_torque", "opt_torque_max", "torque"))
_ATLAS_UNITS = {"velocity": "um/s", "rate": "rad/s", "torque": "pN um"}


def dimensionalise_atlas(ds, swimmer=None):
    """Add physical-unit variables to an atlas (``xarray.Dataset``) for a physical ``swimmer``.

    Without ``swimmer`` the ``[swimmer]`` table of the atlas's own definition (its stored TOML) is used.

    The swimmer fixes ``L, a, r_f, B, mu``; the atlas's ``eps`` (axis or fixed) is read as a beat
    frequency, ``f = eps / (xi_perp L^4 / B)``, added as the coordinate ``frequency`` [Hz].  Added
    variables (where their source exists): ``speed``, ``velocity_x/_y``, ``speed_fo`` [um/s],
    ``rotation_rate(_fo)`` [rad/s], ``peak_torque`` [pN um] and their ``opt_`` counterparts.

    Raises
    ------
    ValueError
        If the atlas's ``rho`` or ``rf_over_L`` differ from the swimmer's (an axis over them has no
        single physical swimmer).
    """
    import tomllib

    import xarray as xr

    if swimmer is None:
        src = ds.attrs.get("definition_toml", "")
        swimmer = tomllib.loads(src).get("swimmer") if src else None
        if not swimmer:
            raise ValueError("no swimmer given and the atlas's definition has no [swimmer] table")
    sw = load_swimmer(swimmer)
    p = sw.params
    for name, mine in (("rho", p.rho), ("rf_over_L", None if sw.filament_radius is None
                                        else sw.filament_radius / sw.tail_length)):
        if name not in ds.coords and name not in ds:
            continue
        vals = np.atleast_1d(np.asarray(ds[name].values, dtype=float))
        if mine is not None and not np.allclose(vals, mine, rtol=1e-9, atol=0.0):
            raise ValueError(f"atlas {name} = {vals.tolist()} differs from the swimmer's {mine:.6g}; "
                             f"dimensionalise an atlas at the swimmer's {name}")
    eps = ds["eps"]
    per_hz = sw.machin / sw.frequency  # eps per Hz at fixed L, r_f, B, mu
    freq = eps / per_hz
    L_um = sw.tail_length * 1e6
    torque_pn_um = eps * sw.bending_stiffness / sw.tail_length * 1e18  # eps B / L per unit tau~
    out = ds.assign_coords(frequency=freq.assign_attrs(units="Hz", long_name="beat frequency f = eps / (xi_perp L^4 / B)")) \
        if "eps" in ds.dims else ds.assign_attrs(frequency_Hz=float(freq))
    f = out["frequency"] if "eps" in ds.dims else float(freq)
    scale = {"velocity": L_um * f, "rate": f, "torque": torque_pn_um}
    for new, src, kind in _ATLAS:
        if src in ds:
            out[new] = (ds[src] * scale[kind]).assign_attrs(units=_ATLAS_UNITS[kind],
                                                            long_name=f"{ds[src].attrs.get('long_name', src)} "
                                                                      "(physical units)")
    out.attrs["swimmer_table"] = json.dumps(sw.to_table())
    return xr.Dataset(out) if not isinstance(out, xr.Dataset) else out
