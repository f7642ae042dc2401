"""The periodic gait optimal-control problem (what is optimised, not how).

:class:`GaitOCP` is a frozen record of the swimmer, its parameters, the
objective, the torque bound and the other constraints.  ``ocp.solve(method)``
transcribes it with a :class:`~swimoc.ocp.options.DirectCollocation` method
and returns an :class:`~swimoc.ocp.result.OCPResult`.

Objectives (all per period, the period being 1 in units of ``1/omega``)
----------------------------------------------------------------------
``thrust``
    Displacement along the mean beat axis, head-first: ``-dQ . e_a`` with
    ``e_a = (cos phi_mean, sin phi_mean)`` for the external swimmer (the cycle
    mean of ``phi`` is fixed to ``phi_mean``; for ``phi_mean = 0`` this is
    ``-dQ_x``, the paper's head-first direction ``-e1``).  Internal swimmer:
    ``-dQ_x`` in the frame where the cycle mean of the cargo angle ``phi`` is 0
    (``e_phi`` points from the cargo centre to the joint, so ``-e_phi`` is
    head-first).
``lateral`` (external)
    Displacement perpendicular to the mean beat axis,
    ``sense * dQ . e_a^perp`` (``e2`` for ``phi_mean = 0``, ``sense = +1``).
``turn`` (internal)
    Net rotation of the cargo per cycle, ``sense * dphi``; ``sense = +1`` is
    counter-clockwise.  Frame: ``phi(0) = 0``.
``efficiency``
    ``thrust / E`` where ``E = int_0^1 tau~ * rate dt`` is the work of the
    actuation per cycle, equal to the energy dissipated per cycle (the motion
    is periodic, so no energy is stored over a cycle).  ``rate`` is ``phidot``
    for the external torque (power ``tau_ext phidot``) and ``alphadot`` for
    the joint torque (power ``tau_int (thetadot - phidot)``).  Scaling: with
    moments in ``B/L`` and ``tau = eps tau~``, the dimensional energy per cycle
    is ``(B/L) eps E = xi_perp omega L^3 E``; the thrust is in units of ``L``,
    so the efficiency is in units of ``1 / (xi_perp omega L^2)``.  A thrust
    floor ``thrust >= min_thrust`` keeps the problem away from the trivial
    limit (at leading order every small-amplitude gait has the same
    efficiency ``eps |C| / T0``); by default ``min_thrust`` is the thrust of
    the best sinusoid at the same torque bound.

Constraints
-----------
``|tau~(t)| <= tau_max`` (external torque ``tau_ext = eps tau~`` or joint
torque ``tau_int = eps tau~``); optional ``|phi| <= phi_max`` (external);
``|alpha| <= alpha_max < pi/2`` always for the internal swimmer (default
:data:`DEFAULT_ALPHA_MAX`); optional cycle mean of ``alpha``; the torque rate
(:class:`~swimoc.ocp.options.TorqueRate`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from swimoc.ocp.objectives import CycleValues, get_objective
from swimoc.ocp.options import DirectCollocation, TorqueRate
from swimoc.params import Params, finite_float
from swimoc.registry import swimmer as _family
from swimoc.registry import swimmer_names

__all__ = ["GaitOCP", "OBJECTIVES", "SWIMMERS", "DEFAULT_ALPHA_MAX", "DEFAULT_NODES", "objective_value"]

#: The swimmer families registered at import (:func:`swimoc.registry.swimmer_names`; kept name).
SWIMMERS = swimmer_names()
#: Objectives valid for each swimmer (the registry's ``SwimmerFamily.objectives``; kept name).
OBJECTIVES = {name: _family(name).objectives for name in SWIMMERS}
#: Default bound on |alpha| for the internal swimmer (must stay < pi/2).
DEFAULT_ALPHA_MAX = 1.2
#: Default number of tail modes in the optimisation of the paper's families (their registry value
#: ``SwimmerFamily.ocp_modes``; re-simulation uses 4 more; at the default problems 4 modes change the
#: optimum by ~1e-6 relative against 8, see results/ocp_table.md).
DEFAULT_NODES = 4


def objective_value(objective: str, sense: int, axis: np.ndarray, dQ, dphi: float, energy: float) -> float:
    """The objective from the cycle's displacement ``dQ``, rotation ``dphi`` and energy ``E``.

    ``axis`` is the unit mean beat axis ``e_a`` (head-first is ``-e_a``).  The formula is the
    objective's one (:mod:`swimoc.ocp.objectives`, shared with the NLPs); an efficiency without
    positive energy is nan.
    """
    obj = get_objective(objective)
    dQ = np.asarray(dQ, dtype=float)
    if obj.name == "efficiency" and not energy > 0:
        return float("nan")
    q = CycleValues(float(dQ[0]), float(dQ[1]), float(dphi), float(energy), (float(axis[0]), float(axis[1])),
                    int(sense))
    return float(obj.value(q))


def _users(angle: str) -> str:
    """The registered swimmers whose actuated angle is ``angle`` (for error messages)."""
    return ", ".join(n for n in swimmer_names() if _family(n).angle == angle) or "no"


@dataclass(frozen=True)
class GaitOCP:
    """A periodic gait optimisation problem for one swimmer (frozen, validated).

    Parameters
    ----------
    swimmer : {'external', 'internal'}
    params : Params
    objective : str
        ``'thrust'``, ``'lateral'``, ``'efficiency'`` (external) or ``'turn'``,
        ``'thrust'``, ``'efficiency'`` (internal); see the module docs.
    tau_max : float
        Bound on ``|tau~|`` (> 0).
    phi_max : float, optional
        External swimmer: bound on ``|phi(t)|``.
    alpha_max : float, optional
        Internal swimmer: bound on ``|alpha(t)|``, ``< pi/2`` (default
        :data:`DEFAULT_ALPHA_MAX` = 1.2).
    phi_mean : float
        External swimmer: the cycle mean of ``phi`` (the mean beat axis).
    alpha_mean : float, optional
        Internal swimmer: fix the cycle mean of ``alpha`` (default free).
    nodes : int, optional
        Tail modes used in the optimisation (default: the family's ``ocp_modes``, 4 for the paper's).
    torque_rate : TorqueRate or float, optional
        A torque-rate limit *of the actuator* (e.g. its bandwidth), stated as
        part of the problem; a float is taken as ``TorqueRate(ramp=value)``.
        Default None: the physical problem, ``|tau~| <= tau_max`` and nothing
        else (solved by :class:`~swimoc.ocp.options.PhaseCollocation`).
    sense : {+1, -1}
        ``lateral``: towards ``+e_a^perp`` (+1) or ``-e_a^perp``; ``turn``:
        counter-clockwise (+1) or clockwise (-1).
    min_thrust : float, optional
        ``efficiency`` only: thrust floor (default: the best sinusoid's thrust
        at the same torque bound).
    model : str
        The swimmer model the problem is posed on, a model registered for the
        family in :mod:`swimoc.registry` (``'linear'``: the paper's
        small-deflection model, default; ``'nonlinear'``: the geometrically
        nonlinear tail of :mod:`swimoc.physics.nonlinear`).  Optimisation,
        baseline and re-simulation all use this model.
    """

    swimmer: str
    params: Params
    objective: str = "thrust"
    tau_max: float = 1.0
    phi_max: float | None = None
    alpha_max: float | None = None
    phi_mean: float = 0.0
    alpha_mean: float | None = None
    nodes: int | None = None
    torque_rate: TorqueRate | None = None
    sense: int = 1
    min_thrust: float | None = None
    model: str = "linear"

    def __post_init__(self) -> None:
        if self.swimmer not in swimmer_names():
            raise ValueError(f"swimmer must be one of {swimmer_names()}, got {self.swimmer!r}")
        if not isinstance(self.params, Params):
            raise ValueError(f"params must be a swimoc.Params, got {type(self.params).__name__}")
        fam = _family(self.swimmer)
        valid = fam.objectives
        if self.objective not in valid:
            raise ValueError(f"objective {self.objective!r} is not valid for the {self.swimmer} swimmer; "
                             f"choose one of {valid}")
        tm = finite_float("tau_max", self.tau_max)
        if tm <= 0:
            raise ValueError(f"tau_max must be > 0, got {self.tau_max!r}")
        object.__setattr__(self, "tau_max", tm)
        if self.phi_max is not None:
            if fam.angle != "phi":
                raise ValueError(f"phi_max applies to the {_users('phi')} swimmer only (use {fam.angle}_max)")
            pm = finite_float("phi_max", self.phi_max)
            if pm <= 0:
                raise ValueError(f"phi_max must be > 0, got {self.phi_max!r}")
            object.__setattr__(self, "phi_max", pm)
        if self.alpha_max is not None:
            if fam.angle != "alpha":
                raise ValueError(f"alpha_max applies to the {_users('alpha')} swimmer only (use {fam.angle}_max)")
            am = finite_float("alpha_max", self.alpha_max)
            if not 0 < am < (math.pi / 2 if fam.angle_limit is None else fam.angle_limit):
                raise ValueError(f"alpha_max must be in (0, pi/2), got {self.alpha_max!r}")
            object.__setattr__(self, "alpha_max", am)
        object.__setattr__(self, "phi_mean", finite_float("phi_mean", self.phi_mean))
        if fam.angle != "phi" and self.phi_mean != 0.0:
            raise ValueError(f"phi_mean applies to the {_users('phi')} swimmer only")
        if self.alpha_mean is not None:
            if fam.angle != "alpha":
                raise ValueError(f"alpha_mean applies to the {_users('alpha')} swimmer only")
            a = finite_float("alpha_mean", self.alpha_mean)
            if abs(a) >= self.alpha_limit:
                raise ValueError(f"|alpha_mean| must be < alpha_max = {self.alpha_limit}, got {a}")
            object.__setattr__(self, "alpha_mean", a)
        if self.nodes is None:
            object.__setattr__(self, "nodes", fam.ocp_modes)
        if isinstance(self.nodes, bool) or int(self.nodes) != self.nodes or not 2 <= int(self.nodes) <= 60:
            raise ValueError(f"nodes must be an integer in [2, 60], got {self.nodes!r}")
        object.__setattr__(self, "nodes", int(self.nodes))
        tr = self.torque_rate
        if tr is not None and not isinstance(tr, TorqueRate):
            object.__setattr__(self, "torque_rate", TorqueRate(ramp=float(tr)))
        if self.sense not in (1, -1):
            raise ValueError(f"sense must be +1 or -1, got {self.sense!r}")
        object.__setattr__(self, "sense", int(self.sense))
        if self.min_thrust is not None:
            if self.objective != "efficiency":
                raise ValueError("min_thrust applies to objective='efficiency' only")
            mt = finite_float("min_thrust", self.min_thrust)
            if mt <= 0:
                raise ValueError(f"min_thrust must be > 0, got {self.min_thrust!r}")
            object.__setattr__(self, "min_thrust", mt)
        object.__setattr__(self, "model", _family(self.swimmer).models.check(self.model, "model"))

    # ------------------------------------------------------------------ helpers
    @property
    def family(self):
        """The swimmer's :class:`~swimoc.registry.SwimmerFamily` (angle, drives, anchors, starts...)."""
        return _family(self.swimmer)

    @property
    def angle_bound(self) -> float | None:
        """The bound on ``|angle|`` in force: ``phi_max`` / ``alpha_max`` as given, else the family's default
        (``ocp_angle_max``: 1.2 for the hinge, none for the clamped tail)."""
        given = self.phi_max if self.family.angle == "phi" else self.alpha_max
        return given if given is not None else self.family.ocp_angle_max

    @property
    def phi_anchor(self) -> str:
        """How the transcriptions remove the rotation symmetry: ``'mean'`` (cycle mean of ``phi`` =
        ``phi_mean``) or ``'start'`` (``phi(0) = 0``), from :meth:`SwimmerFamily.phi_anchor`."""
        return self.family.phi_anchor(self.objective)

    @property
    def alpha_limit(self) -> float:
        """The bound on |alpha| in force (internal swimmer)."""
        if self.alpha_max is not None:
            return self.alpha_max
        return self.family.ocp_angle_max if self.family.ocp_angle_max is not None else DEFAULT_ALPHA_MAX

    @property
    def rate_limit(self) -> TorqueRate:
        """The torque-rate limit in force (``TorqueRate(ramp=None)`` when there is none)."""
        return TorqueRate(ramp=None) if self.torque_rate is None else self.torque_rate

    @property
    def physical_default(self) -> bool:
        """True where the default method solves the physical problem (the family's ``physical_objectives``:
        the phase transcription of :meth:`physical_method` -- the internal swimmer's in the angle formulation
        -- or for its ``smooth_objectives`` the mesh continuation of :mod:`swimoc.ocp.unregularised`);
        elsewhere the default states the actuator rate limit ``TorqueRate()``."""
        return self.objective in self.family.physical_objectives

    def physical_method(self):
        """The :class:`~swimoc.ocp.options.PhaseCollocation` that solves the physical problem by default:
        the family's ``ocp_physical_method`` (internal swimmer: the angle formulation)."""
        from swimoc.ocp.options import IpoptOptions, PhaseCollocation

        kw = dict(self.family.ocp_physical_method)
        if isinstance(kw.get("ipopt"), dict):
            kw["ipopt"] = IpoptOptions(**kw["ipopt"])
        return PhaseCollocation(**kw)

    @property
    def tau_bound(self) -> float:
        """The torque bound (alias of ``tau_max``)."""
        return self.tau_max

    @property
    def modes(self) -> int:
        """Tail modes of the optimisation (alias of ``nodes``)."""
        return self.nodes

    @property
    def angle_name(self) -> str:
        """The actuated angle: ``'phi'`` (external) or ``'alpha'`` (internal), from the registry."""
        return self.family.angle

    def axis(self) -> np.ndarray:
        """The unit mean beat axis ``e_a`` (head-first is ``-e_a``)."""
        a = self.phi_mean  # 0 unless the actuated angle is phi (checked at construction)
        return np.array([math.cos(a), math.sin(a)])

    def value(self, dQ, dphi: float = 0.0, energy: float = float("nan")) -> float:
        """The objective of a cycle with displacement ``dQ``, rotation ``dphi`` and energy ``energy``."""
        return objective_value(self.objective, self.sense, self.axis(), dQ, dphi, energy)

    def make_model(self, drive: str = "torque", nodes: int | None = None):
        """The swimmer model :attr:`model` (torque drive by default) at ``nodes`` (default: ``self.nodes``).

        Built from the family's registered model class (:mod:`swimoc.registry`; cached per parameters,
        drive and modes).
        """
        cls = self.family.model_class(self.model)
        return _cached_model(cls, self.params, drive, self.nodes if nodes is None else int(nodes))

    @property
    def linear_core(self) -> bool:
        """True when the model has the paper's linear tail core (spectral orbits, exact Floquet matrix)."""
        return self.make_model("torque", 2).dae.core is not None

    def with_eps(self, eps: float) -> "GaitOCP":
        """The same problem at another Machin number (for continuation)."""
        return replace(self, params=self.params.with_eps(eps))

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"swimmer": self.swimmer, "params": self.params.to_dict(), "objective": self.objective,
                "tau_max": self.tau_max, "phi_max": self.phi_max,
                "alpha_max": self.alpha_limit if self.family.angle == "alpha" else None,
                "phi_mean": self.phi_mean, "alpha_mean": self.alpha_mean, "nodes": self.nodes,
                "torque_rate": None if self.torque_rate is None else self.torque_rate.to_dict(),
                "rate_max": self.rate_limit.rate_max(self.tau_max), "sense": self.sense,
                "tau_bound": self.tau_max, "modes": self.nodes,
                "min_thrust": self.min_thrust, "model": self.model}

    def solve(self, method=None, start: str = "auto", verbose: bool = False,
              refine: bool = True, warm=None):
        """Solve the problem (multi-start, validation) and return an :class:`~swimoc.ocp.result.OCPResult`.

        Parameters
        ----------
        method : PhaseCollocation, MeshContinuation or DirectCollocation, optional
            Transcription.  Default: where :attr:`physical_default`, the physical problem by
            :meth:`physical_method` (the internal swimmer's angle formulation) or, for smooth objectives,
            the mesh continuation; elsewhere ``DirectCollocation()`` with the stated ``TorqueRate()``.
        start : str
            ``'auto'`` (all default starts, best kept), or one start name:
            ``'sine'`` (best sinusoid), ``'square1'``, ``'square2'``,
            ``'square3'`` (smoothed square torques with 1-3 switch pairs per
            period; for the internal swimmer triangle-like angle waves),
            ``'modulated'`` (velocity-modulated sinusoid), ``'continuation'``
            (eps continuation from ``eps/4``), ``'zero'`` (the trivial gait, for
            tests: always refused).
        verbose : bool
            Progress messages on stderr; IPOPT's log (``print_level``) goes to
            stderr too.
        refine : bool
            While the re-simulation disagrees by more than 1 % (at most twice),
            solve again on the mesh refined by 2, warm-started, and keep the
            refined result (noted in ``warnings``).
        warm : OCPResult, optional
            A neighbour's optimum used as an extra start ``'warm'`` (its orbit
            interpolated onto this NLP); the other starts still run and the
            best optimum wins (``start_used`` says which).

        Returns
        -------
        OCPResult
            ``success`` is False (with ``return_status``) on IPOPT failure,
            infeasibility, or a trivial (zero) optimum.
        """
        from swimoc.ocp.options import PhaseCollocation
        from swimoc.ocp.unregularised import MeshContinuation, solve_unregularised

        if method is None and self.torque_rate is None and self.objective in self.family.smooth_objectives:
            # a smooth physical optimum (external efficiency): no rate limit, mesh continuation
            method = MeshContinuation()
        if isinstance(method, MeshContinuation):
            if start != "auto" or warm is not None:
                raise ValueError("MeshContinuation runs its own starts (start='auto', no warm start)")
            return solve_unregularised(self, method, verbose=verbose)
        problem = self
        if method is None and self.torque_rate is None and not self.physical_default:
            # the physical problem by the phase transcription (external thrust, internal turn and thrust);
            # elsewhere it is not validated yet, so the default keeps the stated rate limit DEFAULT_RAMP
            method = DirectCollocation()
        if method is None:
            method = self.physical_method() if self.torque_rate is None else DirectCollocation()
        if isinstance(method, DirectCollocation) and self.torque_rate is None:
            # the torque-rate transcription needs a rate limit: the documented TorqueRate() (ramp 0.05), stated
            # in the result's problem (TorqueRate(ramp=None) asks for the unregularised, chattering problem)
            problem = replace(self, torque_rate=TorqueRate())
        if isinstance(method, PhaseCollocation):
            if self.torque_rate is not None:
                raise ValueError("PhaseCollocation solves the problem without a torque-rate limit; "
                                 "use DirectCollocation for torque_rate")
            if start != "auto" or warm is not None:
                raise ValueError("PhaseCollocation runs its own global search (start='auto', no warm start)")
            from swimoc.ocp.search import solve_phases

            return solve_phases(self, method, verbose=verbose)
        from swimoc.ocp.solve import solve_ocp

        return solve_ocp(problem, method, start=start, verbose=verbose, refine=refine, warm=warm)


_MODEL_CACHE: dict = {}


def _cached_model(cls, params, drive, nodes):
    key = (cls.__name__, params, drive, nodes)
    if key not in _MODEL_CACHE:
        if len(_MODEL_CACHE) > 64:
            _MODEL_CACHE.clear()
        _MODEL_CACHE[key] = cls(params, drive, nodes)
    return _MODEL_CACHE[key]
