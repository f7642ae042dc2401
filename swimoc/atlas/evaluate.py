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
from swimoc.atlas.point import (STATUS, STATUS_CODES, PointFailure, cached, check_angle_range, check_finite,
                                classify, make_gait, make_params, point_model, point_theory, point_variables,
                                status_legend)
from swimoc.registry import swimmer as family_of

__all__ = [
    "STATUS",
    "STATUS_CODES",
    "status_legend",
    "point_variables",
    "evaluate_chunk",
    "make_gait",
    "make_params",
]

_DEFS: "OrderedDict[str, SweepDefinition]" = OrderedDict()
#: Old private names (now in :mod:`swimoc.atlas.point`).
_PointFailure, _classify, _finite, _cached = PointFailure, classify, check_finite, cached


def _definition(d: Mapping[str, Any]) -> SweepDefinition:
    import json

    text = json.dumps(d, sort_keys=True)
    return cached(_DEFS, (text,), lambda: parse_definition(d))


# ------------------------------------------------------------------------- evaluators
def _first_order(defn: SweepDefinition, point: Mapping[str, Any], gait) -> dict[str, float]:
    from swimoc.atlas.fast import SINUSOID_CLOSED_FORMS

    if defn.drive == "angle" and defn.gait.family == "sinusoid" and defn.swimmer in SINUSOID_CLOSED_FORMS:
        dq = SINUSOID_CLOSED_FORMS[defn.swimmer].point(make_params(point), point["amplitude"], point["offset"])
        out = {"dQ_x_fo": float(dq[0]), "dQ_y_fo": float(dq[1]), "dphi_fo": 0.0}
    else:
        fo = point_theory(defn, point)
        dphi = float(fo.dphi(gait, drive=defn.drive))
        dq = fo.dQ(gait, drive=defn.drive)
        out = {"dQ_x_fo": float(dq[0]), "dQ_y_fo": float(dq[1]), "dphi_fo": dphi}
    check_finite(*out.values())
    return out


def _orbit(defn: SweepDefinition, point: Mapping[str, Any], gait, guess=None):
    from swimoc.solvers.orbit import periodic_orbit

    model = point_model(defn, point)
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
    check_finite(*out.values())
    if not res.success:
        raise PointFailure("not_converged", res.message)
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
    """Vectorised chunk for first-order-only sweeps of sinusoidal angle gaits with a closed form."""
    from swimoc.atlas.fast import SINUSOID_CLOSED_FORMS

    if not (defn.evaluators == ("first_order",) and defn.swimmer in SINUSOID_CLOSED_FORMS and defn.drive == "angle"
            and defn.gait.family == "sinusoid"):
        return None
    from swimoc.validity_batch import estimate_flags

    v = _point_arrays(defn, indices)
    out = SINUSOID_CLOSED_FORMS[defn.swimmer].chunk(v, make_params)
    # flags(estimate(Indicators(eps, rho, swimmer=...))) per point (model None), vectorised
    out["validity_flags"] = estimate_flags(v["eps"], v["rho"], swimmer=defn.swimmer, model=None).astype(float).tolist()
    return out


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

        batched = external_sinusoid_orbit_chunk(defn, _point_arrays(defn, indices), lambda pt: point_model(defn, pt))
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
                    check_angle_range(defn, gait)
            except Exception as exc:  # noqa: BLE001 - recorded as the point's status
                s, m = classify(exc)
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
                            guess = res if (family_of(defn.swimmer).orbit_method == "collocation"
                                           or point.get("model") == "nonlinear") else None
                        else:
                            from swimoc.atlas.optimal import solve_point

                            vals, svals, warm = solve_point(defn, point, warm)
                            row.update(vals)
                            srow.update(svals)
                        stat[ev] = "ok"
                    except Exception as exc:  # noqa: BLE001 - recorded as the point's status
                        s, m = classify(exc)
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
