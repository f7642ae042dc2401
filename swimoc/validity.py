"""Validity of the linear (small-deflection) model: cheap indicators and warnings.

The paper's model linearises the tail about its straight shape and treats the
tail by resistive-force theory without hydrodynamic interaction with the
cargo.  It is right for small Machin number ``eps``, small tail deflection and
``rho`` of order 1 or below.  Outside, the numbers it returns are still exact
*for the model*, but the model stops describing the swimmer.  This module
computes, for every result, cheap indicators of that and turns them into
warnings (never errors; parameters far outside physical sense are refused by
:class:`swimoc.params.Params` instead).

Indicators (:class:`Indicators`)
--------------------------------
``eps``, ``rho``
    the parameters;
``max_deflection``
    ``max |y(x, t)|`` over the tail and the cycle, in tail lengths (tail
    frame; the linear model's own deflection);
``max_angle``
    internal swimmer: ``max |alpha|`` (the tail touches the cargo at pi/2);
``penetration``
    internal swimmer: how deep (tail lengths) the deflected tail passes inside
    the cargo sphere, 0 if it stays outside (linear model);
``model``
    'linear' (the paper's) or another registered model: the deflection and
    eps thresholds below quantify the *linear* model's error and are not
    applied to other models (e.g. the nonlinear tail), the rest is.

Thresholds
----------
Conservative, from the nonlinear-tail comparison quoted in issue #10 for
``phi = sin 2 pi t``; replace :func:`estimate` when the real validity map
exists.

* the linear dQ is off by about 2 % at ``eps = 0.4`` (tip deflection 0.2 L),
  10-20 % for ``eps`` in 1..5, ~40 % at ``eps = 10`` and has the wrong sign
  from ``eps = 20``; at amplitude 4, ``eps = 0.4`` the tip deflects 0.8 L and
  dQ is off by more than 50 %.
* hence: ``max_deflection > 0.25`` warns (error of order 10 %), ``> 0.5``
  warns strongly (tens of %, > 50 % by 0.8); ``eps > 1`` warns (10-20 %),
  ``eps > 5`` (~40 % at 10), ``eps > 10`` (sign of dQ unreliable from ~20);
  ``rho > 1`` warns (cargo larger than the tail; no cargo-tail interaction
  in the model); internal swimmer: ``penetration > 1e-3`` warns (the tail
  passes through the cargo: contact is not modelled) and ``max_angle``
  within 1e-6 of pi/2 notes the touching-tail limit case.

Each warning is a :class:`ValidityWarning` (a ``str`` with a ``code``); the
atlases store their bitmask (:func:`flags`, :data:`FLAG_BITS`) as the
variable ``validity_flags`` (0: inside all thresholds).

The one pluggable function is :func:`estimate` (``Indicators -> list[str]``);
:func:`use_estimator` replaces it process-wide (e.g. by a map computed with a
nonlinear tail) and everything else -- :func:`orbit_warnings`,
:func:`params_warnings`, the CLI and the atlases -- goes through it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from swimoc.registry import swimmer as swimmer_family, swimmer_names

__all__ = ["Indicators", "THRESHOLDS", "ValidityWarning", "FLAG_BITS", "flags", "flag_meanings", "estimate", "linear_model_estimate", "use_estimator", "indicators",
           "orbit_warnings", "params_warnings", "attach_warnings", "format_warning"]

#: Documented thresholds of :func:`linear_model_estimate` (see the module docstring).
THRESHOLDS = {
    "deflection_warn": 0.25,   # tail lengths: dQ error of order 10 %
    "deflection_severe": 0.5,  # tail lengths: tens of %, > 50 % at 0.8
    "eps_warn": 1.0,           # 10-20 % for eps in 1..5
    "eps_strong": 5.0,         # ~40 % at eps = 10
    "eps_sign": 10.0,          # the sign of dQ wrong from eps ~ 20
    "rho_warn": 1.0,           # cargo larger than the tail
    "penetration": 1e-3,       # tail lengths inside the cargo
    "touching": 1e-6,          # |alpha| within this of pi/2: the touching-tail limit
}


class ValidityWarning(str):
    """A warning message (a plain ``str``) carrying a ``code``, the key of its bit in :data:`FLAG_BITS`."""

    code: str

    def __new__(cls, message: str, code: str = "other") -> "ValidityWarning":
        obj = super().__new__(cls, message)
        obj.code = code if code in FLAG_BITS else "other"
        return obj

    def __reduce__(self):
        return (ValidityWarning, (str(self), self.code))


#: Bit of each warning code in the atlases' ``validity_flags`` variable (0: no warning).
FLAG_BITS = {"deflection": 1, "deflection_severe": 2, "eps": 4, "eps_strong": 8, "eps_sign": 16, "rho": 32,
             "penetration": 64, "touching": 128, "other": 256, "validity_map": 512}


def flags(warnings) -> int:
    """Bitmask (:data:`FLAG_BITS`) of a list of warnings; plain strings count as ``other``."""
    out = 0
    for w in warnings:
        out |= FLAG_BITS.get(getattr(w, "code", "other"), FLAG_BITS["other"])
    return out


def flag_meanings() -> str:
    """``"1: deflection, 2: deflection_severe, ..."`` (for dataset attributes)."""
    return ", ".join(f"{b}: {k}" for k, b in FLAG_BITS.items())


@dataclass(frozen=True)
class Indicators:
    """Cheap validity indicators of one result (None where not computed)."""

    eps: float
    rho: float
    max_deflection: float | None = None
    max_angle: float | None = None
    penetration: float | None = None
    swimmer: str | None = None
    model: str | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {k: (None if v is None else (v if isinstance(v, str) else float(v)))
                for k, v in self.__dict__.items()}


def linear_model_estimate(ind: Indicators) -> list[str]:
    """Warnings of the linear model for ``ind`` by the documented :data:`THRESHOLDS`.

    Parameters
    ----------
    ind : Indicators

    Returns
    -------
    list of ValidityWarning
        One sentence (a ``str`` with a ``code``) per exceeded threshold (empty
        inside the model's range).
    """
    T, W = THRESHOLDS, ValidityWarning
    out: list[str] = []
    linear = ind.model in (None, "linear")  # the deflection and eps thresholds measure the *linear* model's error
    d = ind.max_deflection if linear else None
    if d is not None and d > T["deflection_severe"]:
        out.append(W(f"tail deflection reaches {d:.3g} tail lengths (> {T['deflection_severe']:g}): far beyond "
                     "the linear model's small-deflection assumption; against a nonlinear tail dQ is off by tens "
                     "of %, > 50 % at 0.8", "deflection_severe"))
    elif d is not None and d > T["deflection_warn"]:
        out.append(W(f"tail deflection reaches {d:.3g} tail lengths (> {T['deflection_warn']:g}): the linear "
                     "model's dQ may be off by ~10 % (about 2 % at 0.2)", "deflection"))
    if not linear:
        pass
    elif ind.eps > T["eps_sign"]:
        out.append(W(f"eps = {ind.eps:g} > {T['eps_sign']:g}: the linear model's dQ is off by ~40 % at eps = 10 "
                     "and has the wrong sign from eps ~ 20 (phi = sin 2 pi t against a nonlinear tail)", "eps_sign"))
    elif ind.eps > T["eps_strong"]:
        out.append(W(f"eps = {ind.eps:g} > {T['eps_strong']:g}: the linear model's dQ may be off by 20-40 % "
                     "(~40 % at eps = 10 for phi = sin 2 pi t)", "eps_strong"))
    elif ind.eps > T["eps_warn"]:
        out.append(W(f"eps = {ind.eps:g} > {T['eps_warn']:g}: the linear model's dQ may be off by 10-20 % "
                     "(eps in 1..5, phi = sin 2 pi t)", "eps"))
    if linear:  # the validity map against the nonlinear tail (issue #12), read by eps and tail deflection
        w = _map_warning()(ind)
        if w:
            out.append(W(w, "validity_map"))
    if ind.rho > T["rho_warn"]:
        out.append(W(f"rho = {ind.rho:g} > {T['rho_warn']:g}: the cargo is larger than the tail; the model has no "
                     "hydrodynamic interaction between cargo and tail (valid for rho of order 1 or below)", "rho"))
    if ind.penetration is not None and ind.penetration > T["penetration"]:
        out.append(W(f"the deflected tail passes {ind.penetration:.3g} tail lengths inside the cargo: contact is "
                     "not modelled", "penetration"))
    if ind.max_angle is not None and ind.max_angle >= math.pi / 2 - T["touching"]:
        out.append(W("|alpha| reaches pi/2: the tail touches the cargo (the paper's limit case; contact forces are "
                     "not modelled)", "touching"))
    return out


@functools.cache
def _map_warning():
    """:func:`swimoc.physics.nonlinear.validity.map_warning` (imported on first use)."""
    from swimoc.physics.nonlinear.validity import map_warning

    return map_warning


_ESTIMATOR: list[Callable[[Indicators], list[str]]] = [linear_model_estimate]


def estimate(ind: Indicators) -> list[str]:
    """Validity warnings for ``ind`` by the current estimator (default :func:`linear_model_estimate`).

    Returns :class:`ValidityWarning` strings (a plain string from a plugged-in
    estimator gets the code ``other``).
    """
    return [w if isinstance(w, ValidityWarning) else ValidityWarning(str(w)) for w in _ESTIMATOR[0](ind)]


def use_estimator(fn: Callable[[Indicators], list[str]] | None) -> Callable[[Indicators], list[str]]:
    """Replace the estimator behind :func:`estimate` (None restores the default); returns the previous one."""
    prev = _ESTIMATOR[0]
    _ESTIMATOR[0] = linear_model_estimate if fn is None else fn
    return prev


def _penetration(orbit, x: np.ndarray, y: np.ndarray) -> float:
    """Depth of the internal swimmer's tail inside the cargo sphere (tail lengths), 0 if outside.

    Cargo frame, hinge at ``rho e_phi``: the tail point ``x e_theta + y
    e_theta_perp`` lies at ``|r|^2 = rho^2 + 2 rho (x cos a - y sin a) + x^2 +
    y^2`` from the centre.
    """
    rho = float(orbit.model["params"]["rho"])
    alpha = np.asarray(orbit.sample("alpha"), dtype=float)[None, :]
    r2 = rho**2 + 2.0 * rho * (x[:, None] * np.cos(alpha) - y * np.sin(alpha)) + x[:, None] ** 2 + y**2
    r = np.sqrt(np.maximum(r2, 0.0))
    return float(max(0.0, np.max(rho - r)))


def indicator_grid(n_x: int = 41) -> np.ndarray:
    """The tail points at which :func:`indicators` evaluates the deflection (a cached read-only array)."""
    x = _GRIDS.get(n_x)
    if x is None:
        x = np.linspace(0.0, 1.0, n_x)
        x.setflags(write=False)
        _GRIDS[n_x] = x
    return x


_GRIDS: dict = {}


def indicators(orbit, n_x: int = 41) -> Indicators:
    """The :class:`Indicators` of an :class:`~swimoc.solvers.OrbitResult` (cost: one modal evaluation).

    Parameters
    ----------
    orbit : OrbitResult
    n_x : int
        Points along the tail where the deflection is evaluated.
    """
    params = orbit.model["params"]
    swimmer = orbit.model.get("swimmer")
    model = orbit.model.get("model", "linear")
    fam = swimmer_family(swimmer) if swimmer in swimmer_names() else None
    x = indicator_grid(n_x)
    defl = angle = pen = None
    if getattr(orbit, "basis", None) is not None:
        y = np.asarray(orbit.tail_shape(x), dtype=float)
        defl = max(float(y.max()), -float(y.min())) if y.size else 0.0  # max |y| without the |y| temporary
        if fam is not None and fam.hinged and model == "linear":  # linear model's geometry R = b + x e + y e_perp
            pen = _penetration(orbit, x[1:], y[1:])
    if fam is not None and fam.angle_limit is not None:  # an angle past which the model is invalid
        angle = float(np.max(np.abs(orbit.sample(fam.angle))))
    return Indicators(eps=float(params["eps"]), rho=float(params["rho"]), max_deflection=defl, max_angle=angle,
                      penetration=pen, swimmer=swimmer, model=model)


def orbit_warnings(orbit) -> list[str]:
    """Validity warnings of a periodic orbit (:func:`indicators` then :func:`estimate`)."""
    return estimate(indicators(orbit))


def params_warnings(params, **known) -> list[str]:
    """Validity warnings from the parameters alone (first-order results, atlases without orbits).

    ``known`` may give further :class:`Indicators` fields (e.g. ``max_angle``).
    """
    return estimate(Indicators(eps=float(params.eps), rho=float(params.rho), **known))


def attach_warnings(orbit) -> list[str]:
    """Compute :func:`orbit_warnings` and add the new ones to ``orbit.warnings`` (if it has that list).

    Returns the orbit's warnings (or the computed ones for a result without
    the attribute).
    """
    ws = orbit_warnings(orbit)
    existing = getattr(orbit, "warnings", None)
    if isinstance(existing, list):
        existing.extend(w for w in ws if w not in existing)
        return list(existing)
    return ws


def format_warning(message: str) -> str:
    """The one stderr line of a warning in text mode: ``swimoc: warning: <message>``."""
    return "swimoc: warning: " + " ".join(str(message).split())
