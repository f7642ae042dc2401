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
    method = "collocation"                  # "phase": the physical problem by PhaseCollocation(strokes,
                                            # per_phase) (its own global search; warm starts only
                                            # check monotonicity along the line)

    [resolution]
    modes = 10                              # tail modes (old name: nodes; default: the swimmer's, 10 / 8)
    n_time = 256                            # time samples per period (spectral orbits)
    intervals = 64                          # collocation intervals (collocation orbits; default 64 / 32)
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

The records live in :mod:`swimoc.atlas.schema`, one validating resolver per
table in :mod:`swimoc.atlas.resolvers`; this module puts them together.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any, Mapping

from swimoc.atlas.budget import MAX_DEFINITION_BYTES
from swimoc.atlas.resolvers import (resolve_atlas, resolve_axes, resolve_gait, resolve_gait_family, resolve_header,
                                    resolve_model, resolve_ocp, resolve_physics, resolve_plot, resolve_resolution, resolve_run)
from swimoc.atlas.resolvers import defn_models
from swimoc.atlas.schema import (DRIVES, EVALUATORS, FIGURE_KINDS, FORMAT, GAIT_FAMILIES, MODEL_AXES, OBJECTIVES,
                                 OCP_AXES,
                                 PHYSICAL, SWIMMERS, Axis, FigureSpec, GaitSpec, OCPSpec, Physics, Resolution,
                                 RunSpec, SweepDefinition)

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
    "DRIVES",
    "PHYSICAL",
    "OCP_AXES",
    "FIGURE_KINDS",
    "MODEL_AXES",
    "defn_models",
]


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
    if isinstance(data, Mapping) and "swimmer" in data:  # a physical [swimmer] table fixes rho, eps, rf_over_L
        from swimoc.units import definition_with_swimmer

        data = definition_with_swimmer(data)
    data = resolve_header(data, FORMAT)
    head = resolve_atlas(data.get("atlas", {}))
    evaluators = head["evaluators"]
    optimal = "optimal" in evaluators
    # axes first: they decide which fixed values are required
    gait_t, family = resolve_gait_family(data.get("gait", {}), evaluators)
    axes = resolve_axes(data.get("axes", {}), family, optimal, "orbit" in evaluators)
    axis_names = tuple(a.name for a in axes)
    physics = resolve_physics(data.get("physics", {}), axis_names)
    model = resolve_model(data.get("atlas", {}), axes, head["swimmer"], evaluators)
    return SweepDefinition(
        **head,
        model=model,
        physics=physics,
        gait=resolve_gait(gait_t, family, axis_names),
        ocp=resolve_ocp(data.get("ocp", {}), optimal, axis_names),
        resolution=resolve_resolution(data.get("resolution", {}), head["swimmer"]),
        axes=axes,
        run=resolve_run(data.get("run", {}), head["swimmer"], evaluators),
        figures=resolve_plot(data.get("plot", {}), axis_names),
        source=source,
    )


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
