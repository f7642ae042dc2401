"""What the atlas evaluators share about one sweep point: statuses, failures, parameters, gaits, cached models.

Imported by :mod:`swimoc.atlas.evaluate` (orbit and first-order evaluators)
and :mod:`swimoc.atlas.optimal` (the optimal-control evaluator), so neither
imports the other.  Models and first-order theories come from the swimmer
registry (:mod:`swimoc.registry`) and are cached per worker process.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from typing import Any, Mapping

__all__ = ["STATUS", "STATUS_CODES", "status_legend", "PointFailure", "classify", "check_finite", "make_params",
           "make_gait", "point_model", "point_theory", "check_angle_range", "point_variables"]

#: Status names by code.  ``pending``: not computed yet.
STATUS = ("pending", "ok", "invalid_input", "solver_failed", "not_converged", "nonfinite", "error")
#: Status codes by name.
STATUS_CODES = {name: code for code, name in enumerate(STATUS)}

#: Per-point numeric outputs of each evaluator (journal and dataset variables).
_FLOAT_VARS = {
    "first_order": ("dQ_x_fo", "dQ_y_fo", "dphi_fo"),
    "orbit": ("dQ_x", "dQ_y", "dphi", "torque_max", "residual"),
    "optimal": ("opt_objective", "opt_dQ_x", "opt_dQ_y", "opt_dphi", "opt_torque_max", "opt_baseline", "gain",
                "opt_resim_objective", "opt_monotone", "gain_monotone"),
}
#: Per-point string outputs of each evaluator.
_STR_VARS = {"first_order": (), "orbit": (), "optimal": ("opt_gait", "opt_return_status", "opt_start",
                                                               "opt_problem", "opt_note")}

_MODELS: "OrderedDict[tuple, Any]" = OrderedDict()
_THEORIES: "OrderedDict[tuple, Any]" = OrderedDict()
_CACHE_SIZE = 8


def status_legend() -> str:
    """``"0: pending, 1: ok, ..."`` for the dataset's legend attributes."""
    return ", ".join(f"{i}: {s}" for i, s in enumerate(STATUS))


def point_variables(defn) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Names of the float and string per-point outputs the evaluators of ``defn`` produce."""
    fl: list[str] = []
    st: list[str] = []
    for ev in defn.evaluators:
        fl.extend(_FLOAT_VARS[ev])
        st.extend(_STR_VARS[ev])
    if "orbit" in defn.evaluators and defn.model != "linear":  # nonlinear tail: two-resolution error estimate
        fl.append("error_estimate")
    if "orbit" in defn.evaluators:
        fl.append("max_deflection")
    return tuple(fl) + ("validity_flags", "wall_s"), tuple(st)


class PointFailure(Exception):
    """An evaluator failed on a point: carries the status name (one of :data:`STATUS`)."""

    def __init__(self, status: str, message: str) -> None:
        super().__init__(message)
        self.status = status


def classify(exc: BaseException) -> tuple[str, str]:
    """``(status, message)`` of an exception raised while evaluating a point."""
    from swimoc.solvers.result import SolverError

    if isinstance(exc, PointFailure):
        return exc.status, str(exc)
    if isinstance(exc, SolverError):
        return "solver_failed", f"{exc.status}: {exc.message}"
    if isinstance(exc, ValueError):
        return "invalid_input", str(exc)
    return "error", f"{type(exc).__name__}: {exc}"


def check_finite(*vals: float) -> None:
    """Raise :class:`PointFailure` ('nonfinite') unless every value is finite."""
    if not all(math.isfinite(float(v)) for v in vals):
        raise PointFailure("nonfinite", "result is not finite")


def cached(cache: OrderedDict, key: tuple, build):
    """``cache[key]``, built by ``build()`` on a miss; least recently used entries beyond 8 are dropped."""
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    value = build()
    cache[key] = value
    while len(cache) > _CACHE_SIZE:
        cache.popitem(last=False)
    return value


def make_params(point: Mapping[str, Any]):
    """:class:`swimoc.Params` of a point (``rho``, ``eps``, ``rf_over_L``)."""
    from swimoc.params import Params

    return Params.from_slenderness(point["rho"], point["eps"], rf_over_L=point["rf_over_L"])


def make_gait(family: str, point: Mapping[str, Any]):
    """The gait of a point for gait ``family`` (``sinusoid``, ``velocity_modulated``; ``none``: None)."""
    from swimoc.gaits import Sinusoid, velocity_modulated

    if family == "sinusoid":
        return Sinusoid(point["amplitude"], point["offset"], point["phase"])
    if family == "velocity_modulated":
        return velocity_modulated(point["amplitude"], point["modulation"], point["offset"])
    if family == "none":  # evaluator 'optimal' alone: no prescribed gait
        return None
    raise ValueError(f"family must be 'sinusoid' or 'velocity_modulated', got {family!r}")


def point_model(defn, point: Mapping[str, Any]):
    """The (cached) swimmer model of a point: the registry's model of ``defn.swimmer`` at ``defn``'s resolution."""
    from swimoc.registry import make_model

    name = point.get("model", "linear")
    key = (defn.swimmer, defn.drive, point["rho"], point["eps"], point["rf_over_L"], defn.resolution.nodes, name)
    return cached(_MODELS, key, lambda: make_model(defn.swimmer, make_params(point), defn.drive,
                                                   defn.resolution.nodes, model=name))


def point_theory(defn, point: Mapping[str, Any]):
    """The (cached) first-order theory adapter of a point (:mod:`swimoc.theory.adapters`)."""
    from swimoc.registry import swimmer

    key = (defn.swimmer, point["rho"], point["eps"], point["rf_over_L"])
    return cached(_THEORIES, key, lambda: swimmer(defn.swimmer).theory(make_params(point)))


def check_angle_range(defn, gait) -> None:
    """Angle drive of a family with an angle limit: PointFailure ('invalid_input') if the gait reaches it."""
    from swimoc.registry import swimmer

    fam = swimmer(defn.swimmer)
    if fam.angle_limit is None or defn.drive != "angle":
        return
    import numpy as np

    amax = float(np.max(np.abs(gait(np.linspace(0.0, 1.0, 2049)))))
    if not amax <= fam.angle_limit + 1e-12:  # closed bound: the tail may touch the cargo
        lim = "pi/2" if fam.angle_limit == 0.5 * math.pi else f"{fam.angle_limit:.4g}"
        raise PointFailure("invalid_input", f"|{fam.angle}| reaches {amax:.4g} > {lim} ({fam.name} swimmer needs "
                                            f"|offset| + amplitude <= {lim})")
