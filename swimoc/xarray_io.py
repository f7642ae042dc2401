"""Results as xarray Datasets (coordinates ``t`` and ``s``, CF-style ``units``) and short HTML summaries.

:func:`orbit_to_xarray` and :func:`ocp_to_xarray` back
``OrbitResult.to_xarray()`` and ``OCPResult.to_xarray()``;
:func:`result_html` backs their ``_repr_html_`` (what a notebook shows).

Coordinates: ``t`` (time over one period, in periods, or in seconds with a
swimmer), ``s`` (arc length along the tail from the cargo, in units of ``L`` or
in um), and ``component`` (``x``, ``y``) for vectors.  The tail deflection is
``y(s, t)`` in the tail frame.  Without a swimmer the values are the
non-dimensional ones of the model (lengths / L, time / period, torque
``tau~ = tau / eps`` in units of ``B/L``) with ``units = "1"`` (or ``"rad"``)
and a ``long_name`` saying the scale; with ``swimmer=`` (a
:class:`~swimoc.units.DimensionalSwimmer`) they are converted to um, s, rad/s,
pN um, and the dataset's attributes carry the ``dimensional`` block.
Attributes that are not numbers or strings (dicts, lists, booleans) are
stored as JSON strings, so the datasets write to netCDF as they are.

xarray is imported inside the functions: ``import swimoc`` does not pay for it.
"""

from __future__ import annotations

import html
import json
from typing import Any, Mapping

import numpy as np

__all__ = ["orbit_to_xarray", "ocp_to_xarray", "plan_to_xarray", "result_html", "VARIABLE_KINDS", "DIMENSIONAL_UNITS"]

#: Physical kind of each known variable (decides its scale and units).
VARIABLE_KINDS = {
    "Qx": "length", "Qy": "length", "tip": "length", "y": "length", "c": "length",
    "phi": "angle", "alpha": "angle", "theta": "angle",
    "phidot": "rate", "alphadot": "rate", "thetadot": "rate",
    "ux": "velocity", "uy": "velocity", "Qdot": "velocity",
    "torque": "torque", "tau": "torque", "v": "torque_rate",
}
#: Units (UDUNITS / pint syntax) of each kind: (non-dimensional, dimensional).
DIMENSIONAL_UNITS = {
    "time": ("1", "s"), "arclength": ("1", "um"), "length": ("1", "um"), "angle": ("rad", "rad"),
    "rate": ("1", "rad/s"), "velocity": ("1", "um/s"), "torque": ("1", "pN um"), "torque_rate": ("1", "pN um/s"),
    "other": ("1", "1"),
}
_SCALE_NAMES = {"time": "period 1/f", "arclength": "tail length L", "length": "tail length L",
                "angle": "", "rate": "rad per period", "velocity": "L f", "torque": "eps B / L (tau~)",
                "torque_rate": "eps B f / L", "other": ""}
_LONG = {"Qx": "cargo position x", "Qy": "cargo position y", "tip": "tail-tip deflection",
         "y": "tail deflection (tail frame)", "c": "tail modal amplitude", "phi": "cargo orientation phi",
         "alpha": "joint angle alpha", "theta": "tail angle theta", "phidot": "d phi / dt",
         "alphadot": "d alpha / dt", "thetadot": "d theta / dt", "ux": "tail-frame velocity u^x",
         "uy": "tail-frame velocity u^y", "Qdot": "cargo velocity", "torque": "actuation torque",
         "tau": "actuation torque (control state)", "v": "torque rate (control)"}


def _factors(swimmer, result=None) -> dict[str, float] | None:
    """Multiplier from non-dimensional values to the dimensional units of each kind (checked against ``result``)."""
    if swimmer is None:
        return None
    from swimoc.dimensional import check_consistent
    from swimoc.units import load_swimmer

    sw = load_swimmer(swimmer)
    if result is not None:
        check_consistent(sw, result)
    sc = sw.scales()
    f = sw.frequency
    return {"time": sc["time"], "arclength": sc["length"] * 1e6, "length": sc["length"] * 1e6, "angle": 1.0,
            "rate": f, "velocity": sc["velocity"] * 1e6, "torque": sc["torque"] * 1e18,
            "torque_rate": sc["torque"] * f * 1e18, "other": 1.0}


def _attrs_for(name: str, kind: str, dimensional: bool) -> dict[str, str]:
    unit = DIMENSIONAL_UNITS[kind][1 if dimensional else 0]
    long = _LONG.get(name, name)
    if not dimensional and _SCALE_NAMES[kind]:
        long = f"{long} (in units of {_SCALE_NAMES[kind]})"
    return {"units": unit, "long_name": long}


def _json_attr(v: Any) -> Any:
    """A netCDF-safe attribute value: numbers and strings as they are, anything else as JSON."""
    from swimoc.io import to_jsonable

    if isinstance(v, (bool, np.bool_)):
        return int(v)
    if isinstance(v, (int, float, str, np.integer, np.floating)):
        return v
    return json.dumps(to_jsonable(v))


def _dataset(t: np.ndarray, samples: Mapping[str, np.ndarray], basis, modal: np.ndarray | None, n_s: int,
             swimmer, attrs: Mapping[str, Any]):
    import xarray as xr

    fac = _factors(swimmer)
    dim = fac is not None
    scale = (lambda kind: fac[kind]) if dim else (lambda kind: 1.0)
    s = np.linspace(0.0, 1.0, n_s)
    coords = {"t": ("t", t * scale("time"), _attrs_for("t", "time", dim) | {"long_name": "time"}),
              "s": ("s", s * scale("arclength"), _attrs_for("s", "arclength", dim) | {
                  "long_name": "arc length along the tail from the cargo"}),
              "component": ("component", np.array(["x", "y"]))}
    data = {}
    for name, v in samples.items():
        v = np.asarray(v, dtype=float)
        kind = VARIABLE_KINDS.get(name, "other")
        if v.ndim == 1 and v.shape == t.shape:
            data[name] = (("t",), v * scale(kind), _attrs_for(name, kind, dim))
        elif v.ndim == 2 and v.shape == (2, t.size):
            data[name] = (("component", "t"), v * scale(kind), _attrs_for(name, kind, dim))
    if basis is not None and modal is not None:
        y = basis.shape(modal, s)  # (n_s, nt)
        data["y"] = (("s", "t"), y * scale("length"), _attrs_for("y", "length", dim))
        data["c"] = (("mode", "t"), modal * scale("length"), _attrs_for("c", "length", dim))
    ds = xr.Dataset({k: xr.Variable(*v) for k, v in data.items()},
                    coords={k: xr.Variable(*c) for k, c in coords.items()})
    meta = dict(attrs)
    if dim:
        from swimoc.units import load_swimmer

        sw = load_swimmer(swimmer)
        meta["swimmer_table"] = sw.to_table()
        meta["units_system"] = "dimensional (um, s, rad, pN um)"
    else:
        meta["units_system"] = ("non-dimensional: lengths / L, time / period 1/f, torque tau~ = tau / eps in "
                                "units of B/L")
    ds.attrs = {k: _json_attr(v) for k, v in meta.items() if v is not None}
    return ds


def orbit_to_xarray(orbit, swimmer=None, n_s: int = 41):
    """An :class:`~swimoc.solvers.result.OrbitResult` as an ``xarray.Dataset``.

    Parameters
    ----------
    orbit : OrbitResult
    swimmer : DimensionalSwimmer, mapping or path, optional
        Convert to physical units (and attach the ``dimensional`` block).
    n_s : int
        Points along the tail for ``y(s, t)``.

    Returns
    -------
    xarray.Dataset
        Variables: every state, algebraic, input and output over one period
        (``Qx, Qy, phi, phidot, torque, ux, uy, tip, ...``), ``Qdot`` over
        ``(component, t)``, the tail ``y(s, t)`` and its modal amplitudes
        ``c(mode, t)``.  Attributes: ``dQ, dphi, torque_max``, method,
        resolution, residual, success, message, model (JSON) and, when the
        result has them, ``status`` and ``error_estimate``.
    """
    tr = orbit.trajectory
    samples: dict[str, np.ndarray] = {}
    for names, arr in ((tr.x_names, tr.x), (tr.z_names, tr.z), (tr.u_names, tr.u)):
        for i, n in enumerate(names):
            if not (n.startswith("c") and n[1:].isdigit()):
                samples[n] = arr[i]
    samples.update({k: np.asarray(v) for k, v in tr.outputs.items()})
    basis = getattr(orbit, "basis", None)
    modal = tr.modal(basis.n_modes) if basis is not None else None
    summ = orbit.summary()
    attrs = {"title": "swimoc periodic orbit", "swimoc_result": "OrbitResult", "source": "swimoc", **summ,
             "model": dict(orbit.model)}
    for extra in ("status", "error_estimate", "warnings", "stable", "floquet_multipliers"):
        if extra in attrs or not hasattr(orbit, extra):
            continue
        attrs[extra] = getattr(orbit, extra)
    if swimmer is not None:
        from swimoc.dimensional import dimensional_block

        attrs["dimensional"] = dimensional_block(swimmer, orbit)
    return _dataset(np.asarray(orbit.t, dtype=float), samples, basis, modal, n_s, swimmer, attrs)


def ocp_to_xarray(result, swimmer=None, n_s: int = 41):
    """An :class:`~swimoc.ocp.OCPResult` as an ``xarray.Dataset`` (the optimum on the collocation grid).

    Parameters
    ----------
    result : OCPResult
    swimmer : DimensionalSwimmer, mapping or path, optional
        Convert to physical units (and attach the ``dimensional`` block).
    n_s : int
        Points along the tail for ``y(s, t)``.

    Returns
    -------
    xarray.Dataset
        Every sample (``tau, v, phi`` or ``alpha, Qx, Qy, ...``) over ``t``,
        ``y(s, t)``, the mesh torque ``tau_knots(knot)``; attributes: the
        problem solved, status, objective, baseline ratio, re-simulation and
        first-order checks (JSON strings), warnings.
    """
    from swimoc.physics.tail import tail_basis

    samples = {k: v for k, v in result.samples.items() if not (k.startswith("c") and k[1:].isdigit())}
    n_modes = len([k for k in result.samples if k.startswith("c") and k[1:].isdigit()])
    basis = tail_basis(n_modes) if n_modes else None
    modal = np.vstack([result.samples[f"c{i}"] for i in range(n_modes)]) if n_modes else None
    d = result.to_dict()
    attrs = {"title": "swimoc optimal gait", "swimoc_result": "OCPResult", "source": "swimoc"}
    for k in ("success", "return_status", "message", "objective", "objective_value", "dQ", "dphi", "energy",
              "torque_max", "tau_max", "iterations", "wall_s", "start_used", "ratio_vs_baseline",
              "ratio_vs_baseline_resimulated", "leading_order_bound", "warnings", "problem", "method",
              "resimulated", "first_order", "baseline"):
        attrs[k] = d.get(k)
    if swimmer is not None and result.success:
        from swimoc.dimensional import dimensional_block

        attrs["dimensional"] = dimensional_block(swimmer, result)
    ds = _dataset(np.asarray(result.t, dtype=float), samples, basis, modal, n_s, swimmer, attrs)
    fac = _factors(swimmer, result)
    tq = 1.0 if fac is None else fac["torque"]
    tt = 1.0 if fac is None else fac["time"]
    ds = ds.assign_coords(knot=("knot", np.asarray(result.knots, dtype=float) * tt,
                                {"units": ds["t"].attrs["units"], "long_name": "collocation mesh points"}))
    ds["tau_knots"] = ("knot", np.asarray(result.tau_knots, dtype=float) * tq,
                       _attrs_for("tau", "torque", fac is not None) | {"long_name": "torque at the mesh points"})
    return ds


def plan_to_xarray(plan, swimmer=None):
    """A :class:`~swimoc.planning.Plan` as an ``xarray.Dataset``: the predicted cycle-start poses.

    Parameters
    ----------
    plan : Plan
    swimmer : DimensionalSwimmer, mapping or path, optional
        Convert to physical units (t in s, x and y in um).

    Returns
    -------
    xarray.Dataset
        Coordinate ``t`` (the start of every cycle, in periods or seconds; ``cycles + 1`` values), variables
        ``x, y, phi`` (predicted by the cycle map), and over ``cycle`` (one per executed cycle) the run
        index and the gait-family parameters ``gait(cycle, parameter)``.  A plan has no tail, so no ``s``.
        Attributes: the plan's summary (schedule, status, problem statement) as JSON strings.
    """
    import xarray as xr

    fac = _factors(swimmer, plan)
    dim = fac is not None
    path = np.asarray(plan.predicted_path, dtype=float)
    n = path.shape[0]
    t = np.arange(n, dtype=float) * (fac["time"] if dim else 1.0)
    lscale = fac["length"] if dim else 1.0
    run_index = np.concatenate([np.full(int(r.cycles), i) for i, r in enumerate(plan.runs)] or [np.zeros(0)])
    gait = np.asarray(plan.gait_per_cycle(), dtype=float)
    names = list(getattr(plan.cycle_map.family, "names", [f"p{i}" for i in range(gait.shape[1])]))
    ds = xr.Dataset(
        {"x": ("t", path[:, 0] * lscale, _attrs_for("Qx", "length", dim) | {"long_name": "predicted cargo x"}),
         "y": ("t", path[:, 1] * lscale, _attrs_for("Qy", "length", dim) | {"long_name": "predicted cargo y"}),
         "phi": ("t", path[:, 2], {"units": "rad", "long_name": "predicted cargo orientation"}),
         "run": ("cycle", run_index.astype(int), {"units": "1", "long_name": "index of the run in the schedule"}),
         "gait": (("cycle", "parameter"), gait, {"units": "1", "long_name": "gait-family parameters per cycle"})},
        coords={"t": ("t", t, _attrs_for("t", "time", dim) | {"long_name": "cycle start time"}),
                "cycle": ("cycle", np.arange(gait.shape[0])), "parameter": ("parameter", np.array(names))})
    meta = {"title": "swimoc plan", "swimoc_result": "Plan", "source": "swimoc", **plan.summary()}
    if dim:
        from swimoc.units import load_swimmer

        meta["swimmer_table"] = load_swimmer(swimmer).to_table()
    ds.attrs = {k: _json_attr(v) for k, v in meta.items() if v is not None}
    return ds


def _fmt(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple, np.ndarray)) and len(v) and all(isinstance(x, (float, int, np.number)) for x in v):
        return "(" + ", ".join(f"{float(x):.6g}" for x in v) + ")"
    return str(v)


def result_html(result: Any) -> str:
    """A short HTML table summarising an orbit or OCP result (for ``_repr_html_``)."""
    rows: list[tuple[str, Any]] = []
    if hasattr(result, "predicted_path") and hasattr(result, "runs"):  # planning.Plan
        title = f"Plan: {result.swimmer} swimmer, {result.cycles} cycles in {len(result.runs)} runs"
        rows += [("status", f"{'success' if result.success else 'FAILED'} ({result.status}): {result.message}"),
                 ("params", ", ".join(f"{k}={v:.4g}" for k, v in result.params.to_dict().items())),
                 ("target", result.target.to_dict() if hasattr(result.target, "to_dict") else result.target),
                 ("predicted final pose (x, y, phi)", list(result.predicted_pose)),
                 ("path length [L]", result.path_length()), ("torque bound |tau~| <=", result.torque_max),
                 ("schedule", "; ".join(f"{r.spec} x {r.cycles}" for r in result.runs)),
                 ("wall", f"{result.wall_s:.3g} s")]
    elif hasattr(result, "return_status"):  # OCPResult
        pr = result.problem
        title = f"OCPResult: {pr.swimmer} swimmer, objective {pr.objective}"
        rows += [("status", f"{'success' if result.success else 'FAILED'} ({result.return_status})"),
                 ("params", ", ".join(f"{k}={v:.4g}" for k, v in pr.params.to_dict().items())),
                 ("torque bound |tau~| <=", pr.tau_max), ("objective value", result.objective_value),
                 ("vs best sinusoid", result.ratio_vs_baseline), ("dQ", list(np.asarray(result.dQ))),
                 ("dphi", result.dphi), ("peak |tau~|", result.torque_max),
                 ("re-simulated objective", dict(result.resimulated).get("objective")),
                 ("first-order objective", dict(result.first_order).get("objective")),
                 ("method", f"{type(result.method).__name__}: {getattr(result.method, 'intervals', '?')} intervals,"
                            f" degree {getattr(result.method, 'degree', '?')}"),
                 ("iterations / wall", f"{result.iterations} / {result.wall_s:.3g} s")]
        if not result.success:
            rows.append(("message", result.message))
    else:  # OrbitResult
        model = dict(getattr(result, "model", {}))
        title = f"OrbitResult: {model.get('swimmer', '?')} swimmer, {model.get('drive', '?')} drive"
        params = model.get("params", {})
        rows += [("status", f"{'success' if result.success else 'FAILED'}: "
                            f"{getattr(result, 'status', '')} {result.message}".strip()),
                 ("params", ", ".join(f"{k}={v:.4g}" for k, v in params.items())),
                 ("dQ (per period)", list(np.asarray(result.dQ))), ("dphi (per period)", result.dphi),
                 ("peak |tau~|", getattr(result, "torque_peak", result.torque_max)),
                 ("method", f"{result.method} {dict(result.discretisation)}"), ("residual", result.residual)]
        if getattr(result, "error_estimate", None) is not None:
            rows.append(("error estimate", result.error_estimate))
    for w in getattr(result, "warnings", ()) or ():
        rows.append(("warning", w))
    body = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th><td style='text-align:left'>"
                   f"{html.escape(_fmt(v))}</td></tr>" for k, v in rows)
    return f"<div><strong>{html.escape(title)}</strong><table>{body}</table></div>"
