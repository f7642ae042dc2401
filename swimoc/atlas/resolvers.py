"""One resolver per table of an atlas definition: TOML values -> validated records.

Each ``resolve_<table>`` checks one table of the TOML (unknown keys, types,
ranges, required values) and raises a one-line ``ValueError`` naming the
offending key (``atlas definition: [table].key: ...``).  Tables that hold
parameters which may instead be axes share one rule, :func:`fixed_or_axis`.
:func:`swimoc.atlas.definition.parse_definition` calls them in order.
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Mapping

import numpy as np

from swimoc.atlas.budget import check_axis_length
from swimoc.atlas.schema import (_ATLAS_KEYS, _CHUNK_FIRST_ORDER, _FIG_KEYS, _OCP_KEYS, _RES_KEYS, _RUN_KEYS,
                                 EVALUATORS, MODEL_AXES, FIGURE_KINDS, GAIT_FAMILIES, OCP_AXES, PHYSICAL, Axis, FigureSpec,
                                 GaitSpec, OCPSpec, Physics, Resolution, RunSpec)
from swimoc.registry import all_objectives, model_names, swimmer_names
from swimoc.registry import swimmer as family_of

__all__ = ["fixed_or_axis", "resolve_header", "resolve_atlas", "resolve_gait_family", "resolve_axes",
           "resolve_physics", "resolve_gait", "resolve_ocp", "resolve_resolution", "resolve_run", "resolve_plot"]


# ----------------------------------------------------------------------------- value checks
def _fail(key: str, msg: str) -> None:
    raise ValueError(f"atlas definition: {key}: {msg}")


def _unknown(section: str, table: Mapping, allowed: tuple[str, ...]) -> None:
    for k in table:
        if k not in allowed:
            where = f"[{section}].{k}" if section else k
            raise ValueError(f"atlas definition: unknown key {where!r} (allowed: {', '.join(allowed)})")


def _table(key: str, value: Any) -> Mapping:
    if not isinstance(value, Mapping):
        _fail(key, f"must be a table, got {type(value).__name__}")
    return value


def _str(key: str, value: Any, choices: tuple[str, ...] | None = None) -> str:
    if not isinstance(value, str):
        _fail(key, f"must be a string, got {value!r}")
    if choices is not None and value not in choices:
        _fail(key, f"must be one of {', '.join(choices)}; got {value!r}")
    return value


def _real(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        _fail(key, f"must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        _fail(key, f"must be finite, got {value!r}")
    return v


def _int(key: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        _fail(key, f"must be an integer, got {value!r}")
    if int(value) < minimum:
        _fail(key, f"must be >= {minimum}, got {value!r}")
    return int(value)


def _check_param(key: str, name: str, value: Any) -> float | str:
    """Validate one value of parameter ``name`` (fixed value or axis entry)."""
    if name == "objective":
        return _str(key, value, all_objectives())
    if name == "model":
        return _str(key, value, tuple(dict.fromkeys(m for sw in swimmer_names() for m in model_names(sw))))
    v = _real(key, value)
    if name in ("rho", "eps", "rf_over_L", "tau_max") and v <= 0.0:
        _fail(key, f"must be > 0, got {value!r}")
    if name == "rf_over_L" and v >= 1.0:
        _fail(key, f"must be < 1 (slender tail), got {value!r}")
    return v


def _expand_axis(name: str, spec: Any) -> tuple:
    key = f"[axes].{name}"
    if isinstance(spec, list):
        if not spec:
            _fail(key, "must not be empty")
        check_axis_length(key, len(spec))
        vals = [_check_param(f"{key}[{i}]", name, v) for i, v in enumerate(spec)]
    elif isinstance(spec, Mapping):
        allowed = ("start", "stop", "num", "step", "spacing")
        for k in spec:
            if k not in allowed:
                raise ValueError(f"atlas definition: unknown key '{key}.{k}' (allowed: {', '.join(allowed)})")
        if name in ("objective",) + MODEL_AXES:
            _fail(key, "a string axis must be a list of strings")
        for req in ("start", "stop"):
            if req not in spec:
                _fail(key, f"range needs '{req}' (and 'num' or 'step'), or give a list of values")
        start, stop = _real(f"{key}.start", spec["start"]), _real(f"{key}.stop", spec["stop"])
        spacing = _str(f"{key}.spacing", spec.get("spacing", "linear"), ("linear", "log"))
        if ("num" in spec) == ("step" in spec):
            _fail(key, "give exactly one of 'num' or 'step'")
        if "num" in spec:
            num = check_axis_length(f"{key}.num", _int(f"{key}.num", spec["num"], 1))
            if spacing == "log":
                if start <= 0 or stop <= 0:
                    _fail(key, "log spacing needs start > 0 and stop > 0")
                arr = np.geomspace(start, stop, num)
            else:
                arr = np.linspace(start, stop, num)
        else:
            if spacing == "log":
                _fail(key, "'step' needs linear spacing; use 'num' with spacing = 'log'")
            step = _real(f"{key}.step", spec["step"])
            if step == 0 or (stop - start) / step < 0:
                _fail(f"{key}.step", f"must be nonzero and point from start to stop, got {step!r}")
            span = (stop - start) / step
            check_axis_length(f"{key}.step", span + 1)  # before anything is generated
            n = int(math.floor(span + 1e-9)) + 1
            arr = start + step * np.arange(n)
        if spacing == "linear":
            arr = np.round(arr, 12)  # 0.30000000000000004 -> 0.3 (exact grid values, easy to select)
        vals = [_check_param(key, name, float(v)) for v in arr]
    else:
        if name in ("objective",) + MODEL_AXES:
            _fail(key, "must be a list of strings")
        _fail(key, "must be a list of values or a range table {start, stop, num|step[, spacing]}")
    if len(set(vals)) != len(vals):
        _fail(key, "values must be distinct")
    return tuple(vals)


def fixed_or_axis(section: str, name: str, table: Mapping, axis_names: tuple[str, ...], default: Any = None,
                  required: str | None = None) -> tuple[bool, Any]:
    """The one rule for parameters that are either fixed (in their table) or an axis (in ``[axes]``).

    Returns ``(is_axis, value)``: ``(True, None)`` for an axis, else ``(False, v)``
    with ``v`` the checked value from ``table``, or ``default`` when absent; a
    parameter given in both places, or absent without a default (``required``
    is then the error text), is an error naming ``[section].name``.
    """
    key = f"[{section}].{name}"
    if name in table and name in axis_names:
        _fail(key, f"is also an axis ([axes].{name}); give it in one place only")
    if name in axis_names:
        return True, None
    if name in table:
        return False, _check_param(key, name, table[name])
    if default is None:
        _fail(key, required or "is required (or make it an axis in [axes])")
    return False, default


# ----------------------------------------------------------------------------- one resolver per table
def resolve_header(data: Mapping[str, Any], fmt: str) -> Mapping[str, Any]:
    """The top level: format tag and table names; returns ``data`` as a mapping."""
    from swimoc.atlas.schema import _SECTIONS

    data = _table("definition", data)
    got = data.get("format", fmt)
    if got != fmt:
        _fail("format", f"unsupported format {got!r} (this swimoc reads {fmt!r})")
    _unknown("", {k: v for k, v in data.items() if k != "format"}, _SECTIONS)
    return data


def resolve_atlas(atlas: Any) -> dict[str, Any]:
    """``[atlas]``: name, description, swimmer (from the registry), drive, evaluators (canonical order)."""
    atlas = _table("[atlas]", atlas)
    _unknown("atlas", atlas, _ATLAS_KEYS)
    if "name" not in atlas:
        _fail("[atlas].name", "is required")
    name = _str("[atlas].name", atlas["name"])
    if not name or any(c in name for c in "/\\\0") or name.startswith("."):
        _fail("[atlas].name", f"must be a plain file-name stem, got {name!r}")
    description = _str("[atlas].description", atlas.get("description", ""))
    if "swimmer" not in atlas:
        _fail("[atlas].swimmer", f"is required ({' or '.join(swimmer_names())})")
    swimmer = _str("[atlas].swimmer", atlas["swimmer"], swimmer_names())
    fam = family_of(swimmer)
    drive = _str("[atlas].drive", atlas.get("drive", "angle"), fam.drives)
    evs = atlas.get("evaluators", ["first_order", "orbit"])
    if not isinstance(evs, list) or not evs:
        _fail("[atlas].evaluators", f"must be a non-empty list of {', '.join(EVALUATORS)}")
    for i, e in enumerate(evs):
        _str(f"[atlas].evaluators[{i}]", e, EVALUATORS)
    if len(set(evs)) != len(evs):
        _fail("[atlas].evaluators", "must not repeat an evaluator")
    evaluators = tuple(e for e in EVALUATORS if e in evs)
    if "first_order" in evaluators and drive not in fam.first_order_drives:
        _fail("[atlas].evaluators", f"first_order is available for the {swimmer} swimmer with drive = "
                                    f"{' or '.join(repr(d) for d in fam.first_order_drives)} only")
    return {"name": name, "description": description, "swimmer": swimmer, "drive": drive,
            "evaluators": evaluators}


def resolve_gait_family(gait_t: Any, evaluators: tuple[str, ...]) -> tuple[Mapping, str]:
    """``[gait].family`` (``'none'`` for evaluator 'optimal' alone, which optimises the gait)."""
    gait_t = _table("[gait]", gait_t)
    if {"first_order", "orbit"} & set(evaluators):
        return gait_t, _str("[gait].family", gait_t.get("family", "sinusoid"), tuple(GAIT_FAMILIES))
    if any(k != "family" for k in gait_t) or gait_t.get("family", "none") != "none":
        _fail("[gait]", "is not used by evaluator 'optimal' alone (the gait is what is optimised); drop it")
    return gait_t, "none"


def resolve_axes(axes_raw: Any, family: str, optimal: bool, orbit: bool = False) -> tuple[Axis, ...]:
    """``[axes]``: a TOML table (key order = dimension order) or the canonical list of ``{name, values}``."""
    if isinstance(axes_raw, list):
        axes_t = {}
        for i, item in enumerate(axes_raw):
            item = _table(f"[axes][{i}]", item)
            if set(item) != {"name", "values"}:
                _fail(f"[axes][{i}]", "must have exactly the keys 'name' and 'values'")
            nm = _str(f"[axes][{i}].name", item["name"])
            if nm in axes_t:
                _fail(f"[axes].{nm}", "is given twice")
            axes_t[nm] = item["values"]
    else:
        axes_t = _table("[axes]", axes_raw)
    allowed_axes = PHYSICAL + tuple(GAIT_FAMILIES[family]) + (OCP_AXES if optimal else ()) + \
        (MODEL_AXES if orbit else ())
    axes = []
    for k, spec in axes_t.items():
        if k not in allowed_axes:
            hint = ""
            if k in OCP_AXES:
                hint = " (OCP axes need evaluator 'optimal')"
            elif any(k in ps for ps in GAIT_FAMILIES.values()):
                hint = f" (not a parameter of gait family {family!r})"
            raise ValueError(f"atlas definition: unknown axis '[axes].{k}'{hint}; allowed: {', '.join(allowed_axes)}")
        axes.append(Axis(k, _expand_axis(k, spec)))
    return tuple(axes)


def resolve_physics(phys_t: Any, axis_names: tuple[str, ...]) -> Physics:
    """``[physics]``: rho, eps (required unless axes), rf_over_L (default 1e-3)."""
    phys_t = _table("[physics]", phys_t)
    _unknown("physics", phys_t, PHYSICAL)
    defaults = {"rf_over_L": 1e-3}
    return Physics(**{k: fixed_or_axis("physics", k, phys_t, axis_names, defaults.get(k))[1] for k in PHYSICAL})


def defn_models(axes) -> tuple[str, ...]:
    """The values of a ``model`` axis among ``axes`` (empty if there is none)."""
    return tuple(v for a in axes if a.name == "model" for v in a.values)


def resolve_model(atlas: Mapping, axes: tuple[Axis, ...], swimmer: str, evaluators: tuple[str, ...]) -> str | None:
    """``[atlas].model`` (or a ``model`` axis): the tail model of evaluator 'orbit', a model of the swimmer."""
    axis_names = tuple(a.name for a in axes)
    if "model" in atlas and "model" in axis_names:
        _fail("[atlas].model", "is also an axis ([axes].model); give it in one place only")
    model = None if "model" in axis_names else _check_param("[atlas].model", "model", atlas.get("model", "linear"))
    if model not in (None, "linear") and "orbit" not in evaluators:
        _fail("[atlas].model", "selects the tail model of evaluator 'orbit'; add it to [atlas].evaluators")
    for m in ([model] if model else defn_models(axes)):
        if m not in model_names(swimmer):
            _fail("[atlas].model", f"{m!r} is not a model of the {swimmer} swimmer ({', '.join(model_names(swimmer))})")
    return model


def resolve_gait(gait_t: Mapping, family: str, axis_names: tuple[str, ...]) -> GaitSpec:
    """``[gait]``: the family's fixed parameters (those that are not axes), defaults filled in."""
    _unknown("gait", gait_t, ("family",) + tuple(GAIT_FAMILIES[family]))
    fixed = []
    for k, default in GAIT_FAMILIES[family].items():
        is_axis, v = fixed_or_axis("gait", k, gait_t, axis_names, None if default is None else float(default),
                                   f"is required for family {family!r} (or make it an axis in [axes])")
        if not is_axis:
            fixed.append((k, v))
    return GaitSpec(family, tuple(fixed))


def resolve_ocp(ocp_t: Any, optimal: bool, axis_names: tuple[str, ...]) -> OCPSpec:
    """``[ocp]`` (evaluator 'optimal' only): objective, tau_max, collocation, starts, warm starts."""
    ocp_t = _table("[ocp]", ocp_t)
    if ocp_t and not optimal:
        _fail("[ocp]", "is only used by evaluator 'optimal'; add it to [atlas].evaluators or drop [ocp]")
    _unknown("ocp", ocp_t, _OCP_KEYS)
    if not optimal:
        return OCPSpec(objective=None)
    defaults = {"objective": "thrust"}
    ov: dict[str, Any] = {k: fixed_or_axis("ocp", k, ocp_t, axis_names, defaults.get(k),
                                           "is required for evaluator 'optimal' (or make it an axis)")[1]
                          for k in OCP_AXES}
    ov["intervals"] = _int("[ocp].intervals", ocp_t.get("intervals", 20), 2)
    ov["degree"] = _int("[ocp].degree", ocp_t.get("degree", 3), 1)
    ov["start"] = _str("[ocp].start", ocp_t.get("start", "auto"))
    ov["warm_start"] = _str("[ocp].warm_start", ocp_t.get("warm_start", "start"), ("start", "solution", "none"))
    ov["method"] = _str("[ocp].method", ocp_t.get("method", "collocation"), ("collocation", "phase"))
    ov["strokes"] = _int("[ocp].strokes", ocp_t.get("strokes", 4), 1)
    ov["per_phase"] = _int("[ocp].per_phase", ocp_t.get("per_phase", 6), 1)
    w = ocp_t.get("warm_start_axis")
    if w is None:
        cands = [n for n in axis_names if n in OCP_AXES and n != "objective"] or list(axis_names)
        w = cands[-1] if cands else None
    if w is not None:
        w = _str("[ocp].warm_start_axis", w)
        if w not in axis_names:
            _fail("[ocp].warm_start_axis", f"must be one of the axes ({', '.join(axis_names)}), got {w!r}")
        if w == "objective":
            _fail("[ocp].warm_start_axis", "cannot warm-start across objectives; pick a numeric axis")
    ov["warm_start_axis"] = w
    return OCPSpec(**ov)


def resolve_resolution(res_t: Any, swimmer: str | None = None) -> Resolution:
    """``[resolution]``: tail modes, spectral time samples (even), collocation intervals and degree.

    ``modes`` is the tail modes' name (``nodes``, the canonical key, is accepted too); the defaults of
    ``modes`` and ``intervals`` are the swimmer family's (:mod:`swimoc.registry`; 10 and 64 without one).
    """
    res_t = dict(_table("[resolution]", res_t))
    _unknown("resolution", res_t, _RES_KEYS + ("modes",))
    if "modes" in res_t:
        if "nodes" in res_t:
            _fail("[resolution].modes", "and its old name [resolution].nodes are both given; keep modes")
        res_t["nodes"] = res_t.pop("modes")
    fam = family_of(swimmer) if swimmer is not None else None
    modes0, intervals0 = (fam.default_modes, fam.default_intervals) if fam is not None else (10, 64)
    n_time = _int("[resolution].n_time", res_t.get("n_time", 256), 16)
    if n_time % 2:
        _fail("[resolution].n_time", f"must be even, got {n_time}")
    return Resolution(
        nodes=_int("[resolution].modes", res_t.get("nodes", modes0), 2),
        n_time=n_time,
        intervals=_int("[resolution].intervals", res_t.get("intervals", intervals0), 4),
        degree=_int("[resolution].degree", res_t.get("degree", 3), 1),
    )


def resolve_run(run_t: Any, swimmer: str, evaluators: tuple[str, ...]) -> RunSpec:
    """``[run]``: points per chunk (default by cost: first order alone, else the family's)."""
    run_t = _table("[run]", run_t)
    _unknown("run", run_t, _RUN_KEYS)
    default = _CHUNK_FIRST_ORDER if evaluators == ("first_order",) else family_of(swimmer).atlas_chunk_points
    return RunSpec(chunk_points=_int("[run].chunk_points", run_t.get("chunk_points", default), 1))


def resolve_plot(plot_t: Any, axis_names: tuple[str, ...]) -> tuple[FigureSpec, ...]:
    """``[plot]``: the default figures (``[[plot.figures]]``)."""
    plot_t = _table("[plot]", plot_t)
    _unknown("plot", plot_t, ("figures",))
    figs = plot_t.get("figures", [])
    if not isinstance(figs, list):
        _fail("[plot].figures", "must be an array of tables ([[plot.figures]])")
    out = []
    for i, f in enumerate(figs):
        key = f"[[plot.figures]][{i}]"
        f = _table(key, f)
        for k in f:
            if k not in _FIG_KEYS:
                raise ValueError(f"atlas definition: unknown key '{key}.{k}' (allowed: {', '.join(_FIG_KEYS)})")
        kind = _str(f"{key}.kind", f.get("kind", "heatmap"), FIGURE_KINDS)
        vals: dict[str, Any] = {"kind": kind}
        for k in ("var", "title", "cmap", "fo_var"):
            if k in f:
                vals[k] = _str(f"{key}.{k}", f[k])
        for k in ("x", "y"):
            if k in f:
                vals[k] = _str(f"{key}.{k}", f[k], axis_names)
        if "levels" in f:
            vals["levels"] = _int(f"{key}.levels", f["levels"], 1)
        if "sel" in f:
            sel = _table(f"{key}.sel", f["sel"])
            for k, v in sel.items():
                _str(f"{key}.sel key", k, axis_names)
                if not isinstance(v, (str, int, float)) or isinstance(v, bool):
                    _fail(f"{key}.sel.{k}", f"must be a number or string, got {v!r}")
            vals["sel"] = tuple(sel.items())
        out.append(FigureSpec(**vals))
    return tuple(out)
