"""Atlas definition records: the validated, immutable form of a sweep's TOML (see :mod:`swimoc.atlas.definition`).

:class:`SweepDefinition` and its parts (one record per TOML table), with the
canonical form, the hash, the grid points and the work chunks.  Build them
with :func:`swimoc.atlas.definition.parse_definition`.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from swimoc.registry import DRIVES as REGISTRY_DRIVES
from swimoc.registry import all_objectives, swimmer_names

__all__ = [
    "Axis",
    "Physics",
    "GaitSpec",
    "OCPSpec",
    "Resolution",
    "RunSpec",
    "FigureSpec",
    "SweepDefinition",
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
_OCP_KEYS = ("objective", "tau_max", "intervals", "degree", "warm_start_axis", "start", "warm_start", "method",
             "strokes", "per_phase")
_RES_KEYS = ("nodes", "n_time", "intervals", "degree")
_RUN_KEYS = ("chunk_points",)
_FIG_KEYS = ("kind", "var", "x", "y", "sel", "title", "levels", "cmap", "fo_var")
#: Default points per chunk of first-order-only sweeps (orbit sweeps: the family's ``atlas_chunk_points``),
#: roughly 0.1-0.5 s of work per chunk.
_CHUNK_FIRST_ORDER = 1024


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
    method: str = "collocation"
    strokes: int = 4
    per_phase: int = 6


@dataclass(frozen=True)
class Resolution:
    """Discretisation: tail modes (``nodes``, the canonical key; TOML ``modes``) and time resolution of the orbits."""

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


