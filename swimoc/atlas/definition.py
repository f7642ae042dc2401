"""Sweep definitions: TOML schema, validation, canonical form, hash, points and chunks.

A sweep ("motility atlas") is a regular grid over *axes* (any of the physical,
gait and optimal-control parameters) of one swimmer model and one gait family,
evaluated by one or more *evaluators* (``first_order``, ``orbit``,
``optimal``).  The TOML file::

    [atlas]
    name = "external-sinusoid-eps"          # required; default output results/atlases/<name>.nc
    description = "..."                     # optional
    swimmer = "external"                    # external | internal
    drive = "angle"                         # angle | torque          (default angle)
    evaluators = ["first_order", "orbit"]   # any of first_order, orbit, optimal

    [physics]                               # fixed values (or make them axes)
    rho = 0.15
    eps = 0.4
    rf_over_L = 1e-3                        # default 1e-3 (the paper's)

    [gait]
    family = "sinusoid"                     # sinusoid | velocity_modulated  (no [gait] for 'optimal' alone)
    amplitude = 1.0                         # sinusoid: amplitude, offset (0), phase (0)
    offset = 0.0                            # velocity_modulated: amplitude, modulation, offset (0)

    [ocp]                                   # evaluator 'optimal' only
    objective = "thrust"                    # thrust | lateral | turn | efficiency
    tau_max = 10.0
    intervals = 20                          # direct-collocation intervals K
    degree = 3                              # Radau degree d
    warm_start_axis = "tau_max"             # solve lines along this axis in order, each
                                            # warm-started from its finished neighbour
    start = "auto"                          # GaitOCP.solve start (first point of each line; all
                                            # points with warm_start = "none")
    warm_start = "start"                    # "start": later points on a line first try the start
                                            # that won for their neighbour alone; "solution": the
                                            # neighbour's optimum is an extra start (primal warm
                                            # start) beside [ocp].start; "none": no warm start

    [resolution]
    nodes = 10                              # tail modes
    n_time = 256                            # time samples per period (spectral orbits)
    intervals = 64                          # collocation intervals (collocation orbits)
    degree = 3                              # Radau degree (collocation orbits)

    [axes]                                  # the grid; dimension order = order of the keys
    eps = { start = 0.05, stop = 2.0, num = 40, spacing = "log" }
    amplitude = { start = 0.1, stop = 10.5, num = 105 }
    # also: offset = [-0.5, 0.0, 0.5]       (explicit list)
    #       phase  = { start = 0, stop = 1, step = 0.25 }   (stop included if on the grid)

    [run]
    chunk_points = 64                       # points per work unit (default: by evaluator cost)

    [[plot.figures]]                        # default figures of ``swimoc atlas plot``
    kind = "switch"                         # heatmap | switch | gain | lines
    var = "dQ_x"
    x = "amplitude"
    y = "eps"

A parameter is either fixed (in its section) or an axis (in ``[axes]``), not
both.  Everything except ``[atlas].name``, ``[atlas].description`` and
``[plot]`` enters the definition hash (:attr:`SweepDefinition.hash`), which
guards resumed sweeps against a changed definition.
"""

from __future__ import annotations

import hashlib
import json
import math
import numbers
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from swimoc.atlas.budget import MAX_DEFINITION_BYTES, check_axis_length
from swimoc.registry import DRIVES as REGISTRY_DRIVES
from swimoc.registry import all_objectives, model_names, swimmer_names
from swimoc.registry import swimmer as family_of

__all__ = [
    "Axis",
    "Physics",
    "GaitSpec",
    "OCPSpec",
    "Resolution",
    "RunSpec",
    "FigureSpec",
    "SweepDefinition",
    "load_definition",
    "parse_definition",
    "SWIMMERS",
    "EVALUATORS",
    "GAIT_FAMILIES",
    "OBJECTIVES",
    "FORMAT",
]

#: Version tag of the definition / journal format.
FORMAT = "swimoc-atlas/1"

#: Registered swimmer families, drives and objectives at import time (the checks read :mod:`swimoc.registry`).
SWIMMERS = swimmer_names()
DRIVES = REGISTRY_DRIVES
EVALUATORS = ("first_order", "orbit", "optimal")
OBJECTIVES = all_objectives()
#: Gait families: parameter names and their defaults (None = required).
GAIT_FAMILIES: dict[str, dict[str, float | None]] = {
    "sinusoid": {"amplitude": None, "offset": 0.0, "phase": 0.0},
    "velocity_modulated": {"amplitude": None, "modulation": None, "offset": 0.0},
    "none": {},  # evaluator 'optimal' alone
}
PHYSICAL = ("rho", "eps", "rf_over_L")
OCP_AXES = ("tau_max", "objective")
FIGURE_KINDS = ("heatmap", "switch", "gain", "lines")

_SECTIONS = ("atlas", "physics", "gait", "ocp", "resolution", "axes", "run", "plot")
_ATLAS_KEYS = ("name", "description", "swimmer", "drive", "evaluators", "model")
#: String-valued parameters (fixed or axis): the tail model of the orbit evaluator (issue #12) and the objective.
MODEL_AXES = ("model",)
_OCP_KEYS = ("objective", "tau_max", "intervals", "degree", "warm_start_axis", "start", "warm_start")
_RES_KEYS = ("nodes", "n_time", "intervals", "degree")
_RUN_KEYS = ("chunk_points",)
_FIG_KEYS = ("kind", "var", "x", "y", "sel", "title", "levels", "cmap", "fo_var")
#: Default points per chunk of first-order-only sweeps (orbit sweeps: the family's ``atlas_chunk_points``),
#: roughly 0.1-0.5 s of work per chunk.
_CHUNK_FIRST_ORDER = 1024


# ----------------------------------------------------------------------------- helpers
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


# ----------------------------------------------------------------------------- records
@dataclass(frozen=True)
class Axis:
    """One sweep axis: parameter ``name`` and its ``values`` (floats, or strings for ``objective``)."""

    name: str
    values: tuple

    @property
    def size(self) -> int:
        """Number of values."""
        return len(self.values)

    @property
    def is_string(self) -> bool:
        """True for string-valued axes (``objective``)."""
        return bool(self.values) and isinstance(self.values[0], str)


@dataclass(frozen=True)
class Physics:
    """Fixed physical parameters (``None`` where the parameter is an axis)."""

    rho: float | None = None
    eps: float | None = None
    rf_over_L: float | None = 1e-3


@dataclass(frozen=True)
class GaitSpec:
    """Gait family and its fixed parameters (``(name, value)`` pairs; axes excluded)."""

    family: str = "sinusoid"
    fixed: tuple[tuple[str, float], ...] = ()

    @property
    def parameters(self) -> tuple[str, ...]:
        """All parameter names of the family."""
        return tuple(GAIT_FAMILIES[self.family])


@dataclass(frozen=True)
class OCPSpec:
    """Optimal-control settings (evaluator ``optimal``)."""

    objective: str | None = "thrust"
    tau_max: float | None = None
    intervals: int = 20
    degree: int = 3
    warm_start_axis: str | None = None
    start: str = "auto"
    warm_start: str = "start"


@dataclass(frozen=True)
class Resolution:
    """Discretisation: tail modes and time resolution of the orbit solvers."""

    nodes: int = 10
    n_time: int = 256
    intervals: int = 64
    degree: int = 3


@dataclass(frozen=True)
class RunSpec:
    """Work decomposition: points per chunk."""

    chunk_points: int = 64


@dataclass(frozen=True)
class FigureSpec:
    """One default figure of ``swimoc atlas plot`` (see :mod:`swimoc.atlas.plot`)."""

    kind: str = "heatmap"
    var: str | None = None
    x: str | None = None
    y: str | None = None
    sel: tuple[tuple[str, Any], ...] = ()
    title: str | None = None
    levels: int = 10
    cmap: str | None = None
    fo_var: str | None = None


@dataclass(frozen=True)
class SweepDefinition:
    """A validated, immutable sweep definition (build it with :func:`parse_definition`).

    Attributes
    ----------
    name, description : str
    swimmer : {'external', 'internal'}
    drive : {'angle', 'torque'}
    evaluators : tuple of str
        Subset of ``first_order``, ``orbit``, ``optimal`` (canonical order).
    physics, gait, ocp, resolution, run : records
        Fixed settings (``None`` for parameters that are axes).
    axes : tuple of Axis
        The grid, in dimension order.
    figures : tuple of FigureSpec
        Default figures (not hashed).
    source : str
        The TOML text it was parsed from (not hashed; ``""`` if built from a dict).
    """

    name: str
    swimmer: str
    drive: str
    evaluators: tuple[str, ...]
    physics: Physics
    gait: GaitSpec
    ocp: OCPSpec
    resolution: Resolution
    axes: tuple[Axis, ...]
    run: RunSpec
    description: str = ""
    figures: tuple[FigureSpec, ...] = ()
    source: str = field(default="", compare=False, repr=False)
    #: tail model of the orbit evaluator ('linear', the paper's, or 'nonlinear'); None when it is an axis
    model: str | None = "linear"

    # ------------------------------------------------------------------ grid
    @property
    def axis_names(self) -> tuple[str, ...]:
        """Names of the axes in dimension order."""
        return tuple(a.name for a in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (one entry per axis)."""
        return tuple(a.size for a in self.axes)

    @property
    def n_points(self) -> int:
        """Total number of grid points."""
        return int(np.prod(self.shape, dtype=np.int64)) if self.axes else 1

    def axis(self, name: str) -> Axis:
        """The axis called ``name`` (ValueError naming it if there is none)."""
        for a in self.axes:
            if a.name == name:
                return a
        raise ValueError(f"no axis {name!r}; axes are {', '.join(self.axis_names) or '(none)'}")

    def fixed_parameters(self) -> dict[str, Any]:
        """All parameters that are not axes, with their values."""
        out: dict[str, Any] = {}
        for k in PHYSICAL:
            v = getattr(self.physics, k)
            if v is not None:
                out[k] = v
        out.update(dict(self.gait.fixed))
        if self.model not in (None, "linear"):
            out["model"] = self.model
        if "optimal" in self.evaluators:
            for k in OCP_AXES:
                v = getattr(self.ocp, k)
                if v is not None:
                    out[k] = v
        return out

    def point(self, index: int) -> dict[str, Any]:
        """All parameter values (fixed and axis) of the point with flat (C-order) ``index``."""
        if not 0 <= int(index) < self.n_points:
            raise ValueError(f"index must be in [0, {self.n_points}), got {index!r}")
        out = self.fixed_parameters()
        if self.axes:
            for a, i in zip(self.axes, np.unravel_index(int(index), self.shape)):
                out[a.name] = a.values[int(i)]
        return out

    def chunks(self) -> list[tuple[int, ...]]:
        """The work units: tuples of flat point indices, deterministic for a definition.

        With the ``optimal`` evaluator a chunk is one line along
        ``ocp.warm_start_axis`` (solved in order, each solve warm-started by its
        predecessor), the other axes fixed.  Otherwise the gait axes are the
        inner ones: a chunk holds up to ``run.chunk_points`` points sharing all
        physical parameters, so each worker builds one model per chunk.
        """
        shape = self.shape
        idx = np.arange(self.n_points, dtype=np.int64).reshape(shape if shape else ())
        names = self.axis_names
        if not names:
            return [(0,)]
        if "optimal" in self.evaluators:
            w = self.ocp.warm_start_axis
            order = [i for i, n in enumerate(names) if n != w] + [names.index(w)]
            lines = np.transpose(idx, order).reshape(-1, shape[names.index(w)])
            return [tuple(int(v) for v in row) for row in lines]
        gait_names = set(self.gait.parameters)
        inner = [i for i, n in enumerate(names) if n in gait_names]
        outer = [i for i, n in enumerate(names) if n not in gait_names]
        n_inner = int(np.prod([shape[i] for i in inner], dtype=np.int64)) if inner else 1
        rows = np.transpose(idx, outer + inner).reshape(-1, n_inner)
        if not outer or n_inner == 1 or self.evaluators == ("first_order",):
            # one group: gait axes only, physical axes only, or first order only (vectorised over
            # the physical parameters too, no model per chunk)
            rows = rows.reshape(1, -1)
        out: list[tuple[int, ...]] = []
        for row in rows:
            pieces = -(-row.size // self.run.chunk_points)  # ceil: equal pieces of <= chunk_points
            out.extend(tuple(int(v) for v in part) for part in np.array_split(row, pieces))
        return out

    # ------------------------------------------------------------------ canonical form
    def to_dict(self) -> dict[str, Any]:
        """Canonical JSON-ready dict (all defaults filled in, axes expanded to value lists)."""
        gait = {"family": self.gait.family, **dict(self.gait.fixed)}
        d = {
            "format": FORMAT,
            "atlas": {"name": self.name, "description": self.description, "swimmer": self.swimmer,
                      "drive": self.drive, "evaluators": list(self.evaluators)},
            "physics": {k: v for k, v in _asdict(self.physics).items() if v is not None},
            "gait": gait,
            "resolution": _asdict(self.resolution),
            "axes": [{"name": a.name, "values": list(a.values)} for a in self.axes],
            "run": _asdict(self.run),
        }
        if "optimal" in self.evaluators:
            d["ocp"] = {k: v for k, v in _asdict(self.ocp).items() if v is not None}
        if self.model not in (None, "linear"):  # absent for the linear model: existing hashes unchanged
            d["atlas"]["model"] = self.model
        if self.figures:
            d["plot"] = {"figures": [_fig_dict(f) for f in self.figures]}
        return d

    def hashed_dict(self) -> dict[str, Any]:
        """The part of :meth:`to_dict` that determines results (no name, description, plot)."""
        d = self.to_dict()
        d["atlas"] = {k: v for k, v in d["atlas"].items() if k not in ("name", "description")}
        d.pop("plot", None)
        return d

    def to_json(self) -> str:
        """Canonical JSON text of :meth:`to_dict` (sorted keys, exact float reprs)."""
        return json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"), allow_nan=False)

    @property
    def hash(self) -> str:
        """SHA-256 (hex) of the canonical JSON of :meth:`hashed_dict`."""
        text = json.dumps(self.hashed_dict(), sort_keys=True, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()


def _asdict(rec: Any) -> dict[str, Any]:
    return {f.name: getattr(rec, f.name) for f in fields(rec)}


def _fig_dict(f: FigureSpec) -> dict[str, Any]:
    d = {k: v for k, v in _asdict(f).items() if v is not None and k != "sel"}
    if f.sel:
        d["sel"] = dict(f.sel)
    return d


# ----------------------------------------------------------------------------- parsing
def parse_definition(data: Mapping[str, Any], source: str = "") -> SweepDefinition:
    """Validate a sweep definition given as a dict (parsed TOML, or :meth:`SweepDefinition.to_dict`).

    Parameters
    ----------
    data : mapping
        Tables ``atlas``, ``physics``, ``gait``, ``ocp``, ``resolution``,
        ``axes``, ``run``, ``plot`` (see the module docstring).
    source : str
        Original TOML text, kept for provenance.

    Returns
    -------
    SweepDefinition

    Raises
    ------
    ValueError
        Naming the offending key, on any unknown key, missing value, bad type
        or value, or inconsistent combination.
    """
    data = _table("definition", data)
    if "swimmer" in data:  # a physical [swimmer] table fixes rho, eps, rf_over_L (swimoc.units)
        from swimoc.units import definition_with_swimmer

        data = definition_with_swimmer(data)
    fmt = data.get("format", FORMAT)
    if fmt != FORMAT:
        _fail("format", f"unsupported format {fmt!r} (this swimoc reads {FORMAT!r})")
    _unknown("", {k: v for k, v in data.items() if k != "format"}, _SECTIONS)
    atlas = _table("[atlas]", data.get("atlas", {}))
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
    optimal = "optimal" in evaluators

    # axes first: they decide which fixed values are required.  TOML gives a table (key order = dimension
    # order); the canonical form (to_dict) a list of {name, values}, since JSON objects are unordered.
    axes_raw = data.get("axes", {})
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
    gait_t = _table("[gait]", data.get("gait", {}))
    needs_gait = bool({"first_order", "orbit"} & set(evaluators))
    if needs_gait:
        family = _str("[gait].family", gait_t.get("family", "sinusoid"), tuple(GAIT_FAMILIES))
    else:  # evaluator 'optimal' alone: the gait is the unknown
        if any(k != "family" for k in gait_t) or gait_t.get("family", "none") != "none":
            _fail("[gait]", "is not used by evaluator 'optimal' alone (the gait is what is optimised); drop it")
        family = "none"
    gait_params = tuple(GAIT_FAMILIES[family])
    allowed_axes = PHYSICAL + gait_params + (OCP_AXES if optimal else ()) + \
        (MODEL_AXES if "orbit" in evaluators else ())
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
    axis_names = tuple(a.name for a in axes)

    phys_t = _table("[physics]", data.get("physics", {}))
    _unknown("physics", phys_t, PHYSICAL)
    phys: dict[str, float | None] = {}
    for k in PHYSICAL:
        if k in phys_t and k in axis_names:
            _fail(f"[physics].{k}", f"is also an axis ([axes].{k}); give it in one place only")
        if k in axis_names:
            phys[k] = None
        elif k in phys_t:
            phys[k] = _check_param(f"[physics].{k}", k, phys_t[k])
        elif k == "rf_over_L":
            phys[k] = 1e-3
        else:
            _fail(f"[physics].{k}", "is required (or make it an axis in [axes])")
    physics = Physics(**phys)
    if "model" in atlas and "model" in axis_names:
        _fail("[atlas].model", "is also an axis ([axes].model); give it in one place only")
    model = None if "model" in axis_names else _check_param("[atlas].model", "model", atlas.get("model", "linear"))
    if model not in (None, "linear") and "orbit" not in evaluators:
        _fail("[atlas].model", "selects the tail model of evaluator 'orbit'; add it to [atlas].evaluators")
    for m in ([model] if model else defn_models(axes)):
        if m not in model_names(swimmer):
            _fail("[atlas].model", f"{m!r} is not a model of the {swimmer} swimmer ({', '.join(model_names(swimmer))})")

    _unknown("gait", gait_t, ("family",) + gait_params)
    fixed = []
    for k, default in GAIT_FAMILIES[family].items():
        if k in gait_t and k in axis_names:
            _fail(f"[gait].{k}", f"is also an axis ([axes].{k}); give it in one place only")
        if k in axis_names:
            continue
        if k in gait_t:
            fixed.append((k, _check_param(f"[gait].{k}", k, gait_t[k])))
        elif default is None:
            _fail(f"[gait].{k}", f"is required for family {family!r} (or make it an axis in [axes])")
        else:
            fixed.append((k, float(default)))
    gait = GaitSpec(family, tuple(fixed))

    ocp_t = _table("[ocp]", data.get("ocp", {}))
    if ocp_t and not optimal:
        _fail("[ocp]", "is only used by evaluator 'optimal'; add it to [atlas].evaluators or drop [ocp]")
    _unknown("ocp", ocp_t, _OCP_KEYS)
    if optimal:
        ov: dict[str, Any] = {}
        for k in OCP_AXES:
            if k in ocp_t and k in axis_names:
                _fail(f"[ocp].{k}", f"is also an axis ([axes].{k}); give it in one place only")
            if k in axis_names:
                ov[k] = None
            elif k in ocp_t:
                ov[k] = _check_param(f"[ocp].{k}", k, ocp_t[k])
            elif k == "objective":
                ov[k] = "thrust"
            else:
                _fail(f"[ocp].{k}", "is required for evaluator 'optimal' (or make it an axis)")
        ov["intervals"] = _int("[ocp].intervals", ocp_t.get("intervals", 20), 2)
        ov["degree"] = _int("[ocp].degree", ocp_t.get("degree", 3), 1)
        ov["start"] = _str("[ocp].start", ocp_t.get("start", "auto"))
        ov["warm_start"] = _str("[ocp].warm_start", ocp_t.get("warm_start", "start"), ("start", "solution", "none"))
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
        ocp = OCPSpec(**ov)
    else:
        ocp = OCPSpec(objective=None)

    res_t = _table("[resolution]", data.get("resolution", {}))
    _unknown("resolution", res_t, _RES_KEYS)
    n_time = _int("[resolution].n_time", res_t.get("n_time", 256), 16)
    if n_time % 2:
        _fail("[resolution].n_time", f"must be even, got {n_time}")
    resolution = Resolution(
        nodes=_int("[resolution].nodes", res_t.get("nodes", 10), 2),
        n_time=n_time,
        intervals=_int("[resolution].intervals", res_t.get("intervals", 64), 4),
        degree=_int("[resolution].degree", res_t.get("degree", 3), 1),
    )

    run_t = _table("[run]", data.get("run", {}))
    _unknown("run", run_t, _RUN_KEYS)
    if evaluators == ("first_order",):
        default_chunk = _CHUNK_FIRST_ORDER
    else:
        default_chunk = fam.atlas_chunk_points
    run = RunSpec(chunk_points=_int("[run].chunk_points", run_t.get("chunk_points", default_chunk), 1))

    figures = _parse_figures(_table("[plot]", data.get("plot", {})), axis_names)
    return SweepDefinition(name=name, description=description, swimmer=swimmer, drive=drive, evaluators=evaluators,
                           physics=physics, gait=gait, ocp=ocp, resolution=resolution, axes=tuple(axes), run=run,
                           figures=figures, source=source, model=model)


def defn_models(axes) -> tuple[str, ...]:
    """The values of a ``model`` axis among ``axes`` (empty if there is none)."""
    return tuple(v for a in axes if a.name == "model" for v in a.values)


def _parse_figures(plot_t: Mapping, axis_names: tuple[str, ...]) -> tuple[FigureSpec, ...]:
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


def load_definition(path: str | Path) -> SweepDefinition:
    """Read and validate a sweep definition TOML file.

    Parameters
    ----------
    path : str or Path
        The ``.toml`` file.

    Returns
    -------
    SweepDefinition
        With :attr:`SweepDefinition.source` holding the file's text.

    Raises
    ------
    ValueError
        On a TOML syntax error (with the file name) or an invalid definition.
    """
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_DEFINITION_BYTES:
            raise ValueError(f"{path}: a sweep definition of {size:,} bytes is above {MAX_DEFINITION_BYTES:,}")
        text = path.read_text()
    except OSError as e:
        raise ValueError(f"cannot read sweep definition {str(path)!r}: {e.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{path}: invalid TOML: {e}") from None
    try:
        return parse_definition(data, source=text)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None
