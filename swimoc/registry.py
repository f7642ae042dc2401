"""The swimmer registry: every swimmer family and its vocabulary, in one place.

A *swimmer family* (external and internal today) is one :class:`SwimmerFamily`
entry holding its model classes, its angle name, its drives, its objectives,
its default resolution, its reference gait and torque, its first-order theory
adapter, its baseline family and its default optimal-control starts.  The CLI
choices, the atlas checks and the optimal-control checks read this registry,
so adding a swimmer is one new module and one :func:`register_swimmer` call::

    from swimoc import registry
    fam = registry.swimmer("external")          # ValueError naming the choices if unknown
    fam.angle, fam.drives, fam.objectives         # 'phi', ('angle', 'torque'), ('thrust', 'lateral', 'efficiency')
    model = registry.make_model("internal", params, drive="torque")   # default modes of the family
    registry.reference_torque("external", params) # peak |tau~| of phi = sin(2 pi t)

    registry.register_model("external", "nonlinear", MyModel)      # another model of the same family
    registry.make_model("external", params, model="nonlinear")

Model classes, first-order adapters and other heavy objects may be given as
``"module:attribute"`` strings; they are imported on first use, so importing
this module costs nothing and creates no import cycle (``swimoc.physics.base``
reads :data:`DRIVES` from here).

:data:`objectives` is a generic :class:`Registry` (name -> object) in which
the optimal-control layer registers its objective objects.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "Registry", "SwimmerFamily", "DRIVES", "REFERENCE_MODES", "swimmer", "swimmer_names", "register_swimmer",
    "register_model", "model_names", "make_model", "reference_torque", "objectives", "swimmers", "all_objectives",
]

#: The two ways of driving a swimmer: prescribed angle or prescribed torque.
DRIVES = ("angle", "torque")
#: Tail modes of the reference orbit behind :func:`reference_torque` (the default torque bound).
REFERENCE_MODES = 10


def _resolve(obj: Any) -> Any:
    """Import ``"module:attribute"`` strings; return anything else unchanged."""
    if isinstance(obj, str) and ":" in obj:
        mod, _, attr = obj.partition(":")
        return getattr(importlib.import_module(mod), attr)
    return obj


class Registry(Mapping):
    """Name -> object, with a one-line ValueError naming the choices for unknown names.

    Parameters
    ----------
    kind : str
        What is registered (``'swimmer'``, ``'objective'``, ``'external model'``...), used in errors.
    entries : mapping, optional
        Initial entries.  Values given as ``"module:attribute"`` strings are
        imported on first access.

    Examples
    --------
    >>> r = Registry("colour", {"red": 1})
    >>> r["red"]
    1
    >>> r["blue"]
    Traceback (most recent call last):
    ...
    ValueError: unknown colour 'blue'; choose one of: red
    """

    def __init__(self, kind: str, entries: Mapping[str, Any] | None = None) -> None:
        self.kind = kind
        self._entries: dict[str, Any] = dict(entries or {})

    def register(self, name: str, obj: Any, *, replace: bool = False) -> Any:
        """Register ``obj`` under ``name`` (ValueError if taken and not ``replace``); returns ``obj``."""
        if not isinstance(name, str) or not name:
            raise ValueError(f"{self.kind} name must be a non-empty string, got {name!r}")
        if name in self._entries and not replace:
            raise ValueError(f"{self.kind} {name!r} is already registered (pass replace=True to override)")
        self._entries[name] = obj
        return obj

    def unregister(self, name: str) -> Any:
        """Remove ``name`` (ValueError naming the choices if unknown); returns what was registered."""
        self.check(name)
        return self._entries.pop(name)

    def check(self, name: Any, what: str | None = None) -> str:
        """Return ``name`` if registered, else raise ValueError naming ``what`` and the choices."""
        if not isinstance(name, str) or name not in self._entries:
            label = what or self.kind
            raise ValueError(f"unknown {label} {name!r}; choose one of: {', '.join(self._entries)}")
        return name

    def __getitem__(self, name: str) -> Any:
        self.check(name)
        value = self._entries[name]
        if isinstance(value, str) and ":" in value:
            value = self._entries[name] = _resolve(value)
        return value

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def names(self) -> tuple[str, ...]:
        """The registered names, in registration order."""
        return tuple(self._entries)

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}, names={self.names()})"


class _Lazy:
    """A ``"module:attribute"`` reference imported on first call or attribute access."""

    def __init__(self, ref: str) -> None:
        self.ref = ref

    def resolve(self) -> Any:
        """The referenced object."""
        obj = self.__dict__.get("_obj")
        if obj is None:
            obj = self.__dict__["_obj"] = _resolve(self.ref)
        return obj

    def __call__(self, *args, **kwargs):
        return self.resolve()(*args, **kwargs)

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.resolve(), name)

    def __repr__(self) -> str:
        return f"<lazy {self.ref}>"


@dataclass(frozen=True)
class SwimmerFamily:
    """One swimmer family: its model(s) and everything the upper layers need to know about it.

    Parameters
    ----------
    name : str
        Registry key ('external', 'internal', ...).
    angle : str
        Name of the actuated angle ('phi' for the clamped tail, 'alpha' for the hinge).
    drives : tuple of str
        Supported drives (subset of :data:`DRIVES`).
    models : mapping
        Model name -> model class (or ``"module:Class"``); ``'linear'`` is the
        paper's model.  Classes take ``(params, drive, modes)``.
    default_modes : int
        Default number of tail modes of the periodic-orbit models.
    default_intervals : int
        Default collocation intervals per period of its periodic orbits.
    reference_gait : Gait or callable
        The paper's reference sinusoid (its peak torque is the default torque
        bound), or a zero-argument callable returning it.
    first_order : class or str
        First-order theory adapter (:mod:`swimoc.theory.adapters`), built as
        ``first_order(params)``; offers one interface for every swimmer.
    baseline : str
        Name of the baseline gait family of optimal-control comparisons.
    ocp_starts : mapping
        Objective -> default optimal-control starts tried by ``start='auto'``.
    objectives : tuple of str
        Objectives that make sense for this swimmer (the first is the default).
    paper_params : (float, float)
        The paper's ``(rho, eps)`` for this swimmer (CLI defaults).
    ocp_modes : int
        Default tail modes inside the optimal-control transcription (``GaitOCP(nodes=None)``; the
        re-simulation adds modes).
    angle_limit : float or None
        Bound on ``|angle|`` beyond which the model is invalid (None: none).
    turns : bool
        True if its gaits generically rotate the swimmer per cycle (``dphi``
        is a primary output: the internal swimmer), False if ``dphi = 0`` for
        periodic gaits (external swimmer with angle drive).
    hinged : bool
        True if the tail's direction is ``phi + angle`` (hinge), False if it is
        the angle itself (clamped tail).
    first_order_drives : tuple of str
        Drives for which the first-order theory predicts from the gait alone.
    orbit_method : str
        Periodic-orbit solver used by ``method='auto'`` ('spectral' or 'collocation').
    atlas_chunk_points : int
        Default atlas points per chunk for orbit sweeps (cost per point).
    baseline_overrides : mapping
        Objective -> baseline family where it differs from ``baseline``.
    ocp_formulations : tuple of str
        Formulations of the switching-time transcription offered for it
        ('torque': open-loop torque; 'angle': joint angle driven through its
        rate, joint torque bounded).
    physical_objectives : tuple of str
        Objectives whose physical problem (``|tau~| <= bound`` only) the
        optimiser solves reliably; the others default to the stated actuator
        rate limit.
    smooth_objectives : tuple of str
        Physical objectives whose optimal torque is smooth (no switches): solved
        without any torque-rate limit by mesh continuation of the torque-rate
        collocation (:mod:`swimoc.ocp.unregularised`) instead of the phase
        transcription.  Must be among :attr:`physical_objectives`.
    rotation_objectives : tuple of str
        Objectives that measure the net rotation per cycle: there ``phi`` is
        not periodic and the optimal-control transcriptions anchor
        ``phi(0) = 0`` instead of the cycle mean (see :meth:`phi_anchor`).
    ocp_angle_max : float or None
        Default bound on ``|angle|`` in optimal control (None: unbounded unless
        the problem gives one); must lie inside :attr:`angle_limit`.
    torque_name : str
        What the actuation torque is ('external torque', 'joint torque'), for
        the one-sentence problem statements.
    ocp_physical_method : mapping
        Keyword arguments of the :class:`~swimoc.ocp.options.PhaseCollocation`
        that solves the physical problem by default (empty: its defaults).
    """

    name: str
    angle: str
    drives: tuple[str, ...]
    models: Mapping[str, Any]
    default_modes: int
    default_intervals: int
    reference_gait: Any
    first_order: Any
    baseline: str
    ocp_starts: Mapping[str, tuple[str, ...]]
    objectives: tuple[str, ...]
    paper_params: tuple[float, float] = (0.15, 0.4)
    ocp_modes: int = 8
    angle_limit: float | None = None
    turns: bool = False
    hinged: bool = False
    first_order_drives: tuple[str, ...] = DRIVES
    orbit_method: str = "collocation"
    atlas_chunk_points: int = 8
    baseline_overrides: Mapping[str, str] = field(default_factory=dict)
    ocp_formulations: tuple[str, ...] = ("torque",)
    physical_objectives: tuple[str, ...] = ()
    smooth_objectives: tuple[str, ...] = ()
    rotation_objectives: tuple[str, ...] = ()
    ocp_angle_max: float | None = None
    torque_name: str = "torque"
    ocp_physical_method: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for d in self.drives:
            if d not in DRIVES:
                raise ValueError(f"drives must be drawn from {DRIVES}, got {d!r}")
        if not isinstance(self.models, Registry):
            object.__setattr__(self, "models", Registry(f"{self.name} model", self.models))
        if isinstance(self.first_order, str):
            object.__setattr__(self, "first_order", _Lazy(self.first_order))
        if "linear" not in self.models:
            raise ValueError(f"swimmer family {self.name!r} needs a 'linear' model")
        for what, names in (("ocp_starts", tuple(self.ocp_starts)), ("physical_objectives", self.physical_objectives),
                            ("rotation_objectives", self.rotation_objectives)):
            for obj in names:
                if obj not in self.objectives:
                    raise ValueError(f"{what} names objective {obj!r}, not in objectives {self.objectives}")
        for obj in self.smooth_objectives:
            if obj not in self.physical_objectives:
                raise ValueError(f"smooth_objectives names {obj!r}, not in physical_objectives {self.physical_objectives}")
        if self.ocp_angle_max is not None and self.angle_limit is not None and not 0 < self.ocp_angle_max < self.angle_limit:
            raise ValueError(f"ocp_angle_max must lie in (0, angle_limit = {self.angle_limit}), got {self.ocp_angle_max}")

    # ------------------------------------------------------------------ checks
    def check_drive(self, drive: Any) -> str:
        """Return ``drive`` if this family supports it, else a ValueError naming the choices."""
        if drive not in self.drives:
            raise ValueError(f"drive must be one of {', '.join(self.drives)} for the {self.name} swimmer, "
                             f"got {drive!r}")
        return drive

    def check_objective(self, objective: Any) -> str:
        """Return ``objective`` if valid for this family, else a ValueError naming the choices."""
        if objective not in self.objectives:
            raise ValueError(f"objective {objective!r} is not valid for the {self.name} swimmer; "
                             f"choose one of: {', '.join(self.objectives)}")
        return objective

    @property
    def default_objective(self) -> str:
        """The first of :attr:`objectives`."""
        return self.objectives[0]

    def baseline_for(self, objective: str) -> str:
        """Baseline gait family of ``objective``."""
        return self.baseline_overrides.get(objective, self.baseline)

    @property
    def angle_rate(self) -> str:
        """Name of the actuated angle's rate ('phidot', 'alphadot'): its product with the torque is the power."""
        return self.angle + "dot"

    def phi_anchor(self, objective: str) -> str:
        """How optimal control removes the rotation symmetry for ``objective``.

        Returns
        -------
        str
            ``'mean'``: the cycle mean of ``phi`` is fixed (a clamped tail:
            ``phi`` is the beat angle, its mean the problem's ``phi_mean``; a
            hinged tail: the mean cargo axis is ``e1``); ``'start'``:
            ``phi(0) = 0`` (a :attr:`rotation_objectives` objective, whose
            ``phi`` is not periodic).
        """
        return "start" if objective in self.rotation_objectives else "mean"

    def ocp_starts_for(self, objective: str) -> tuple[str, ...]:
        """Default optimal-control starts of ``objective`` (ValueError if it is not this family's)."""
        return tuple(self.ocp_starts[self.check_objective(objective)])

    # ------------------------------------------------------------------ construction
    def model_class(self, model: str = "linear") -> type:
        """The class of model ``model`` (ValueError naming the choices if unknown)."""
        return self.models[model]

    def make_model(self, params, drive: str = "angle", modes: int | None = None, model: str = "linear"):
        """Build model ``model`` of this family with ``modes`` tail modes (default :attr:`default_modes`)."""
        self.check_drive(drive)
        cls = self.model_class(model)
        return cls(params, drive, self.default_modes if modes is None else modes)

    def gait(self):
        """The reference gait (a Gait)."""
        g = self.reference_gait
        return g() if callable(g) and not hasattr(g, "spec") else g

    def reference_torque(self, params, modes: int = REFERENCE_MODES) -> float:
        """Peak ``|tau~|`` of the reference gait with the angle drive (the default torque bound).

        External: ``phi = sin(2 pi t)`` (spectral orbit); internal: ``alpha =
        0.3 + 0.8 sin(2 pi t)`` (collocation orbit); ``modes`` tail modes
        (default :data:`REFERENCE_MODES` = 10).
        """
        # the solver layer sits above the registry: named by reference, imported on use (no import circle)
        periodic_orbit = _resolve("swimoc.solvers.orbit:periodic_orbit")
        return float(periodic_orbit(self.make_model(params, "angle", modes), self.gait()).torque_max)

    def theory(self, params):
        """The first-order theory adapter of this family for ``params``."""
        return self.first_order(params)


#: All swimmer families by name.
swimmers = Registry("swimmer")
#: Optimal-control objectives by name (the ocp layer registers its objective objects here).
objectives = Registry("objective")


def register_swimmer(family: SwimmerFamily, *, replace: bool = False) -> SwimmerFamily:
    """Add a swimmer family to the registry (ValueError if its name is taken, unless ``replace``)."""
    if not isinstance(family, SwimmerFamily):
        raise TypeError(f"family must be a SwimmerFamily, got {type(family).__name__}")
    return swimmers.register(family.name, family, replace=replace)


def swimmer(name: Any) -> SwimmerFamily:
    """The swimmer family ``name``; ValueError naming the choices if unknown."""
    if isinstance(name, SwimmerFamily):
        return name
    return swimmers[swimmers.check(name, "swimmer")]


def swimmer_names() -> tuple[str, ...]:
    """Names of the registered swimmer families ('external', 'internal', ...)."""
    return swimmers.names()


def register_model(swimmer_name: str, model_name: str, cls: Any, *, replace: bool = False) -> Any:
    """Register model class ``cls`` as ``model_name`` of swimmer family ``swimmer_name``.

    ``cls`` is called as ``cls(params, drive, modes)``; it must provide the
    :class:`~swimoc.physics.base.SwimmerModel` interface (a ``dae``, ``inputs``...).
    """
    return swimmer(swimmer_name).models.register(model_name, cls, replace=replace)


def model_names(swimmer_name: str) -> tuple[str, ...]:
    """Names of the models registered for swimmer family ``swimmer_name``."""
    return swimmer(swimmer_name).models.names()


def make_model(swimmer_name: str, params, drive: str = "angle", modes: int | None = None, model: str = "linear"):
    """Build a swimmer model from the registry.

    Parameters
    ----------
    swimmer_name : str
        A registered family ('external', 'internal', ...).
    params : Params
    drive : {'angle', 'torque'}
    modes : int, optional
        Tail modes (default: the family's ``default_modes``).
    model : str
        A model registered for the family (default 'linear', the paper's).
    """
    return swimmer(swimmer_name).make_model(params, drive, modes, model)


def reference_torque(swimmer_name: str, params, modes: int = REFERENCE_MODES, *, nodes: int | None = None) -> float:
    """Peak ``|tau~|`` of the family's reference sinusoid (the default torque bound of optimal control).

    ``nodes`` is the deprecated name of ``modes``.
    """
    if nodes is not None:
        import warnings

        warnings.warn("reference_torque(nodes=...) is deprecated; use modes=", DeprecationWarning, stacklevel=2)
        modes = nodes
    return swimmer(swimmer_name).reference_torque(params, modes)


# ---------------------------------------------------------------------- the two families of the paper
def _external_gait():
    from swimoc.gaits import Sinusoid

    return Sinusoid(1.0)


def _internal_gait():
    from swimoc.gaits import Sinusoid

    return Sinusoid(0.8, 0.3)


register_swimmer(SwimmerFamily(
    name="external", angle="phi", drives=DRIVES,
    models={"linear": "swimoc.physics.external:ExternalSwimmer"},
    default_modes=10, default_intervals=64, reference_gait=_external_gait,
    first_order="swimoc.theory.adapters:ExternalFirstOrder",
    baseline="sinusoid", baseline_overrides={"lateral": "velocity_modulated"},
    ocp_starts={"thrust": ("square2", "square3", "square1", "sine"),
                "lateral": ("modulated", "skewed1", "skewed2"),
                "efficiency": ("sine", "square2", "square3")},
    objectives=("thrust", "lateral", "efficiency"), paper_params=(0.15, 0.4), ocp_modes=4,
    angle_limit=None, turns=False, hinged=False, first_order_drives=DRIVES, orbit_method="spectral",
    atlas_chunk_points=64, ocp_formulations=("torque",), physical_objectives=("thrust", "efficiency"),
    smooth_objectives=("efficiency",), rotation_objectives=(), ocp_angle_max=None, torque_name="external torque",
))

register_swimmer(SwimmerFamily(
    name="internal", angle="alpha", drives=DRIVES,
    models={"linear": "swimoc.physics.internal:InternalSwimmer"},
    default_modes=8, default_intervals=32, reference_gait=_internal_gait,
    first_order="swimoc.theory.adapters:InternalFirstOrder",
    baseline="offset_sinusoid",
    ocp_starts={"turn": ("sine", "modulated", "square1"),
                "thrust": ("sine", "square1", "square2"),
                "efficiency": ("sine", "square1")},
    objectives=("turn", "thrust", "efficiency"), paper_params=(0.2, 0.7), ocp_modes=4,
    angle_limit=0.5 * math.pi, turns=True, hinged=True, first_order_drives=("angle",),
    orbit_method="collocation", atlas_chunk_points=8, ocp_formulations=("torque", "angle"),
    physical_objectives=("turn", "thrust"),
    rotation_objectives=("turn",), ocp_angle_max=1.2, torque_name="joint torque",
    # the physical problem in the angle formulation (a servo on alpha realises it): the joint-angle rate
    # piecewise constant on pieces of free duration, a restricted control space made to vanish by the
    # continuation over the pieces (swimoc.ocp.continuation): the 1-3-stroke search on 12 pieces, doubled to
    # 48, and the limit extrapolated from the measured rate (result.limit_estimate; problems/internal_*: 96).
    # Screening cap 80: the turn's three-stroke start converges in 67 iterations on 12 pieces; under the
    # general cap 60 no start converged, so all six were re-solved uncapped (91 s in all against 73 s; the
    # same optimum, turn and thrust)
    ocp_physical_method={"formulation": "angle", "strokes": 3, "pieces": 12, "max_pieces": 48, "per_phase": 4,
                         "screen_per_phase": 2, "screen_max_iter": 80,
                         "keep": 2, "transitions": False, "max_refinements": 0, "ipopt": {"max_iter": 600}},
))


def all_objectives() -> tuple[str, ...]:
    """Every objective name of any registered swimmer, in first-seen order."""
    out: list[str] = []
    for name in swimmers:
        out += [o for o in swimmers[name].objectives if o not in out]
    return tuple(out)



# ---------------------------------------------------------------------- geometrically nonlinear tails (issue #12)
register_model("external", "nonlinear", "swimoc.physics.nonlinear.external:NonlinearExternalSwimmer")
register_model("internal", "nonlinear", "swimoc.physics.nonlinear.internal:NonlinearInternalSwimmer")
