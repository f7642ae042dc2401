"""The point function: evaluate one chunk of sweep points (runs in worker processes).

:func:`evaluate_chunk` takes and returns plain data only (dicts, lists,
numbers, strings), so the very same function runs in local worker processes
and on Dask workers; every worker builds its own CasADi models from the plain
parameters and caches them (:data:`_MODELS`), so a chunk sharing one
``(rho, eps, rf_over_L)`` pays the model set-up once.

Statuses (int codes, stored per evaluator) are in :data:`STATUS`.
"""

from __future__ import annotations

import math
import os
import socket
import time
import traceback
import warnings
from collections import OrderedDict
from typing import Any, Mapping

import numpy as np

from swimoc.atlas.definition import SweepDefinition, parse_definition

__all__ = [
    "STATUS",
    "STATUS_CODES",
    "status_legend",
    "point_variables",
    "evaluate_chunk",
    "make_gait",
    "make_params",
]

#: Status names by code.  ``pending``: not computed yet.
STATUS = ("pending", "ok", "invalid_input", "solver_failed", "not_converged", "nonfinite", "error")
#: Status codes by name.
STATUS_CODES = {name: code for code, name in enumerate(STATUS)}

#: Per-point numeric outputs of each evaluator (journal and dataset variables).
_FLOAT_VARS = {
    "first_order": ("dQ_x_fo", "dQ_y_fo", "dphi_fo"),
    "orbit": ("dQ_x", "dQ_y", "dphi", "torque_max", "residual"),
    "optimal": ("opt_objective", "opt_dQ_x", "opt_dQ_y", "opt_dphi", "opt_torque_max", "opt_baseline", "gain"),
}
#: Per-point string outputs of each evaluator.
_STR_VARS = {"first_order": (), "orbit": (), "optimal": ("opt_gait", "opt_return_status", "opt_start")}

_MODELS: "OrderedDict[tuple, Any]" = OrderedDict()
_THEORIES: "OrderedDict[tuple, Any]" = OrderedDict()
_DEFS: "OrderedDict[str, SweepDefinition]" = OrderedDict()
_CACHE_SIZE = 8


def status_legend() -> str:
    """``"0: pending, 1: ok, ..."`` for the dataset's legend attributes."""
    return ", ".join(f"{i}: {s}" for i, s in enumerate(STATUS))


def point_variables(defn: SweepDefinition) -> tuple[tuple[str, ...], tuple[str, ...]]:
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


def _cached(cache: OrderedDict, key: tuple, build):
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


def _model(defn: SweepDefinition, point: Mapping[str, Any]):
    name = point.get("model", "linear")
    key = (defn.swimmer, defn.drive, point["rho"], point["eps"], point["rf_over_L"], defn.resolution.nodes, name)

    def build():
        from swimoc.registry import make_model

        return make_model(defn.swimmer, make_params(point), defn.drive, defn.resolution.nodes, model=name)

    return _cached(_MODELS, key, build)


def _internal_theory(point: Mapping[str, Any]):
    key = (point["rho"], point["eps"], point["rf_over_L"])

    def build():
        from swimoc.theory.internal import InternalTheory

        return InternalTheory(make_params(point))

    return _cached(_THEORIES, key, build)


def _definition(d: Mapping[str, Any]) -> SweepDefinition:
    import json

    text = json.dumps(d, sort_keys=True)
    return _cached(_DEFS, (text,), lambda: parse_definition(d))


class _PointFailure(Exception):
    """An evaluator failed on a point: carries the status name."""

    def __init__(self, status: str, message: str) -> None:
        super().__init__(message)
        self.status = status


def _classify(exc: BaseException) -> tuple[str, str]:
    from swimoc.solvers.result import SolverError

    if isinstance(exc, _PointFailure):
        return exc.status, str(exc)
    if isinstance(exc, SolverError):
        return "solver_failed", f"{exc.status}: {exc.message}"
    if isinstance(exc, ValueError):
        return "invalid_input", str(exc)
    return "error", f"{type(exc).__name__}: {exc}"


def _finite(*vals: float) -> None:
    if not all(math.isfinite(float(v)) for v in vals):
        raise _PointFailure("nonfinite", "result is not finite")


# ------------------------------------------------------------------------- evaluators
def _first_order(defn: SweepDefinition, point: Mapping[str, Any], gait) -> dict[str, float]:
    p = make_params(point)
    if defn.swimmer == "external":
        if defn.drive == "angle" and defn.gait.family == "sinusoid":
            from swimoc.atlas.fast import external_sinusoid_fo
            from swimoc.theory.external import C

            dq = external_sinusoid_fo(C(p), p.eps, point["amplitude"], point["offset"])
            dq = (float(dq[0]), float(dq[1]))
        else:
            from swimoc.theory.external import dQ_first_order

            dq = tuple(float(v) for v in dQ_first_order(p, gait, drive=defn.drive))
        out = {"dQ_x_fo": dq[0], "dQ_y_fo": dq[1], "dphi_fo": 0.0}
    else:
        th = _internal_theory(point)
        dphi = float(th.dphi_first_order(gait))
        dq = th.dQ_first_order(gait)
        out = {"dQ_x_fo": float(dq[0]), "dQ_y_fo": float(dq[1]), "dphi_fo": dphi}
    _finite(*out.values())
    return out


def _orbit(defn: SweepDefinition, point: Mapping[str, Any], gait, guess=None):
    from swimoc.solvers.orbit import periodic_orbit

    model = _model(defn, point)
    r = defn.resolution
    if point.get("model", "linear") == "nonlinear":  # issue #12: collocation + continuation + error estimate
        from swimoc.physics.nonlinear.orbit import nonlinear_orbit

        res = nonlinear_orbit(model, gait, intervals=r.intervals, degree=r.degree, guess=guess)
    else:
        res = periodic_orbit(model, gait, n_time=r.n_time, intervals=r.intervals, degree=r.degree, guess=guess)
    out = {"dQ_x": float(res.dQ[0]), "dQ_y": float(res.dQ[1]), "dphi": float(res.dphi),
           "torque_max": float(res.torque_max), "residual": float(res.residual)}
    if "error_estimate" in res.convergence:
        out["error_estimate"] = float(res.convergence["error_estimate"])
    _finite(*out.values())
    if not res.success:
        raise _PointFailure("not_converged", res.message)
    from swimoc.validity import flags, indicators, orbit_warnings

    ind = indicators(res)
    out["max_deflection"] = ind.max_deflection
    out["validity_flags"] = float(flags(orbit_warnings(res)))
    return out, res


def _params_flags(defn: SweepDefinition, point: Mapping[str, Any]) -> float:
    """Validity flags from the point's parameters alone (eps, rho; :mod:`swimoc.validity`)."""
    from swimoc.validity import Indicators, estimate, flags

    try:
        return float(flags(estimate(Indicators(eps=float(point["eps"]), rho=float(point["rho"]),
                                               swimmer=defn.swimmer))))
    except (KeyError, TypeError, ValueError):
        return math.nan


def _check_internal_range(defn: SweepDefinition, gait) -> None:
    if defn.swimmer == "internal" and defn.drive == "angle":
        amax = float(np.max(np.abs(gait(np.linspace(0.0, 1.0, 2049)))))
        if not amax <= 0.5 * math.pi + 1e-12:
            raise _PointFailure("invalid_input", f"|alpha| reaches {amax:.4g} > pi/2 (internal swimmer needs "
                                                 "|offset| + amplitude <= pi/2)")


# ------------------------------------------------------------------------- the chunk
def _point_arrays(defn: SweepDefinition, indices: list[int]) -> dict[str, np.ndarray]:
    """Parameter values of many points at once (numeric parameters only)."""
    idx = np.asarray(indices, dtype=np.int64)
    out = {k: np.full(idx.size, v, dtype=float) for k, v in defn.fixed_parameters().items()
           if not isinstance(v, str)}
    if defn.axes:
        for a, sub in zip(defn.axes, np.unravel_index(idx, defn.shape)):
            if not a.is_string:
                out[a.name] = np.asarray(a.values, dtype=float)[sub]
    return out


def _fast_first_order(defn: SweepDefinition, indices: list[int]) -> dict[str, list] | None:
    """Vectorised chunk for first-order-only sweeps of the external swimmer with sinusoidal angle gaits."""
    if not (defn.evaluators == ("first_order",) and defn.swimmer == "external" and defn.drive == "angle"
            and defn.gait.family == "sinusoid"):
        return None
    from swimoc.atlas.fast import external_sinusoid_fo
    from swimoc.theory.external import C

    v = _point_arrays(defn, indices)
    c = np.empty(len(indices))
    for rho, rf in set(zip(v["rho"].tolist(), v["rf_over_L"].tolist())):
        sel = (v["rho"] == rho) & (v["rf_over_L"] == rf)
        c[sel] = C(make_params({"rho": rho, "eps": 1.0, "rf_over_L": rf}))
    dq = external_sinusoid_fo(1.0, v["eps"] * c, v["amplitude"], v["offset"])
    from swimoc.validity import Indicators, estimate, flags

    fl = [float(flags(estimate(Indicators(eps=e, rho=r, swimmer=defn.swimmer))))
          for e, r in zip(v["eps"].tolist(), v["rho"].tolist())]
    return {"dQ_x_fo": dq[0].tolist(), "dQ_y_fo": dq[1].tolist(), "dphi_fo": [0.0] * len(indices),
            "validity_flags": fl}


def evaluate_chunk(task: Mapping[str, Any]) -> dict[str, Any]:
    """Evaluate one chunk of sweep points.

    Parameters
    ----------
    task : mapping
        ``definition``: canonical dict (:meth:`SweepDefinition.to_dict`);
        ``chunk``: chunk id; ``indices``: flat point indices (in order);
        optional ``throttle`` (seconds to sleep after the chunk; testing aid)
        and ``verbose`` (log a line for every point, not only for failures).

    Returns
    -------
    dict
        Plain data: ``chunk``, ``indices``, ``values`` (name -> list, ``None``
        for missing floats), ``strings`` (name -> list), ``status``
        (evaluator -> list of int codes), ``message`` (list of str), ``log``
        (list of str), ``wall_s``, ``pid``, ``host``.
    """
    t_chunk = time.perf_counter()
    defn = _definition(task["definition"])
    indices = [int(i) for i in task["indices"]]
    verbose = bool(task.get("verbose", False))
    fvars, svars = point_variables(defn)
    values: dict[str, list] = {k: [] for k in fvars}
    strings: dict[str, list] = {k: [] for k in svars}
    status: dict[str, list] = {ev: [] for ev in defn.evaluators}
    messages: list[str] = []
    log: list[str] = []
    guess = None
    warm = None  # previous optimal result along the line
    fast = _fast_first_order(defn, indices)
    batched = None
    if fast is None:  # external sinusoid orbits: one numpy batch per model (swimoc.atlas.fast)
        from swimoc.atlas.fast import external_sinusoid_orbit_chunk

        batched = external_sinusoid_orbit_chunk(defn, _point_arrays(defn, indices), lambda pt: _model(defn, pt))
    if fast is not None:
        wall = (time.perf_counter() - t_chunk) / max(len(indices), 1)
        values.update(fast)
        values["wall_s"] = [wall] * len(indices)
        status["first_order"] = [STATUS_CODES["ok"]] * len(indices)
        messages = [""] * len(indices)
        indices_loop: list[int] = []
    elif batched is not None:
        wall = (time.perf_counter() - t_chunk) / max(len(indices), 1)
        values.update(batched["values"])
        values["wall_s"] = [wall] * len(indices)
        for ev, sts in batched["status"].items():
            status[ev] = [STATUS_CODES[s] for s in sts]
        messages = list(batched["message"])
        log.extend(f"  point {i}: {m}" for i, m in zip(indices, messages) if m)
        indices_loop = []
    else:
        indices_loop = indices
    for idx in indices_loop:
        t0 = time.perf_counter()
        point = defn.point(idx)
        row: dict[str, Any] = {}
        srow: dict[str, str] = {}
        stat: dict[str, str] = {}
        msgs: list[str] = []
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                gait = make_gait(defn.gait.family, point)
                if gait is not None:
                    _check_internal_range(defn, gait)
            except Exception as exc:  # noqa: BLE001 - recorded as the point's status
                s, m = _classify(exc)
                stat = {ev: s for ev in defn.evaluators}
                msgs.append(m)
                gait = None
            if not stat:
                for ev in defn.evaluators:
                    try:
                        if ev == "first_order":
                            row.update(_first_order(defn, point, gait))
                        elif ev == "orbit":
                            vals, res = _orbit(defn, point, gait, guess=guess)
                            row.update(vals)
                            guess = res if defn.swimmer == "internal" or point.get("model") == "nonlinear" else None
                        else:
                            from swimoc.atlas.optimal import solve_point

                            vals, svals, warm = solve_point(defn, point, warm)
                            row.update(vals)
                            srow.update(svals)
                        stat[ev] = "ok"
                    except Exception as exc:  # noqa: BLE001 - recorded as the point's status
                        s, m = _classify(exc)
                        stat[ev] = s
                        msgs.append(f"{ev}: {m}")
                        if ev == "orbit":
                            guess = None
                        if s == "error":
                            log.append(f"  point {idx}: {ev} raised\n" + traceback.format_exc())
        for w in caught:
            msgs.append(f"warning: {w.category.__name__}: {w.message}")
        wall = time.perf_counter() - t0
        row["wall_s"] = wall
        if "validity_flags" not in row and not any(s == "invalid_input" for s in stat.values()):
            row["validity_flags"] = _params_flags(defn, point)  # no orbit: the parameters' warnings
        for k in fvars:
            v = row.get(k)
            values[k].append(None if v is None or not math.isfinite(v) else float(v))
        for k in svars:
            strings[k].append(srow.get(k, ""))
        for ev in defn.evaluators:
            status[ev].append(STATUS_CODES[stat.get(ev, "error")])
        message = "; ".join(msgs)
        messages.append(message)
        bad = any(s != "ok" for s in stat.values())
        if verbose or bad or msgs:
            desc = " ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in point.items()
                            if k in defn.axis_names)
            st = ",".join(f"{ev}:{stat.get(ev, 'error')}" for ev in defn.evaluators)
            log.append(f"  point {idx} [{desc}] {st} {wall * 1e3:.1f} ms" + (f" -- {message}" if message else ""))
    throttle = float(task.get("throttle", 0.0) or 0.0)
    if throttle > 0:
        time.sleep(throttle)
    return {
        "chunk": int(task["chunk"]),
        "indices": indices,
        "values": values,
        "strings": strings,
        "status": status,
        "message": messages,
        "log": log,
        "wall_s": time.perf_counter() - t_chunk,
        "pid": os.getpid(),
        "host": socket.gethostname(),
    }
