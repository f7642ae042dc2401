"""The result of a gait optimisation: the optimum, its validation and its baseline."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from swimoc.gaits import PeriodicSpline

__all__ = ["OCPResult", "OCPError"]


class OCPError(RuntimeError):
    """An optimisation did not produce a valid optimum (carries ``return_status``)."""

    def __init__(self, message: str, return_status: str = "failed") -> None:
        super().__init__(f"{message} (status: {return_status})")
        self.return_status = return_status


def _f(v) -> float | None:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if np.isfinite(x) else None


def _clean(d: Any) -> Any:
    """Drop non-JSON members (orbits) and convert numpy values, recursively."""
    if isinstance(d, Mapping):
        return {str(k): _clean(v) for k, v in d.items() if k != "orbit"}
    if isinstance(d, (list, tuple)):
        return [_clean(v) for v in d]
    if isinstance(d, np.ndarray):
        return [_clean(v) for v in d.tolist()]
    if isinstance(d, (np.floating, float)):
        return _f(d)
    if isinstance(d, np.integer):
        return int(d)
    if isinstance(d, np.bool_):
        return bool(d)
    return d


def model_phrase(problem) -> str:
    """``''`` for the paper's linear model, else the model named (for the one-sentence problem statements)."""
    if getattr(problem, "model", "linear") == "linear":
        return ""
    if problem.model == "nonlinear":
        return " (geometrically nonlinear tail, no small-deflection approximation)"
    return f" ({problem.model} model)"


def _rate_limited_statement(problem, method) -> str:
    tr = problem.rate_limit
    lim = ("no torque-rate limit (chattering, mesh-dependent)" if tr.ramp is None and not tr.penalty else
           f"the actuator torque-rate limit: a full swing takes >= {tr.ramp} of the period"
           + (f", rate penalty {tr.penalty:g}" if tr.penalty else ""))
    return (f"{problem.swimmer} swimmer{model_phrase(problem)}, rho={problem.params.rho:g}, "
            f"eps={problem.params.eps:g}: maximise "
            f"{problem.objective} subject to |tau~(t)| <= {problem.tau_max:.6g}, {lim}, and periodicity; "
            f"torque-rate collocation (K={getattr(method, 'intervals', '?')}, degree {getattr(method, 'degree', '?')}),"
            f" {problem.nodes} tail modes; a local optimum of the discretised problem, not the physical optimum."
            + (LATERAL_ILL_POSED if problem.objective == "lateral" and tr.ramp is not None else ""))


#: Said by every external lateral result: the torque-bound-only problem has no optimum.
LATERAL_ILL_POSED = (" The lateral problem with the torque bound alone has no optimum: its value keeps growing as "
                     "the rate limit vanishes (results/external_lateral/bandwidth.json); this is the well-posed "
                     "bandwidth-limited problem at the stated ramp.")


@dataclass(frozen=True)
class OCPResult:
    """Outcome of :meth:`swimoc.ocp.GaitOCP.solve`.

    Attributes
    ----------
    success : bool
        True only for a converged, non-trivial optimum.  A failed solve
        (IPOPT failure, infeasibility, trivial gait) has ``success = False``,
        its reason in ``return_status`` / ``message``, and no :attr:`gait`.
    return_status : str
        IPOPT's return status, or ``'trivial_solution'``, ``'start_failed'``.
    iterations, wall_s : int, float
        IPOPT iterations of the winning start, and the wall time of the whole
        solve (all starts, baseline, validation).
    objective_value : float
        The objective (see :mod:`swimoc.ocp.problem`) of the optimum.
    dQ, dphi, energy : array, float, float
        Cycle displacement (problem frame), rotation and actuation work.
    torque_max : float
        Peak ``|tau~|`` of the optimum.
    t, samples : array, dict
        The collocation grid and every state / algebraic / output / ``tau`` /
        ``v`` on it (use :meth:`sample`).
    knots, tau_knots, rates : arrays
        Mesh points, torque at the mesh points, torque rate per interval.
    baseline : Baseline
        The best sinusoid under the same constraints (:mod:`swimoc.ocp.baseline`).
    ratio_vs_baseline : float
        ``objective_value / baseline.objective``.
    resimulated, first_order : Resimulation or Validation, FirstOrderCheck
        Validation (:mod:`swimoc.ocp.validate`, :mod:`swimoc.ocp.checks`): typed records that
        also read as mappings (``res.resimulated["objective"]``).
    leading_order_bound : float or None
        External thrust / lateral: ``eps |C| (tau_max / T0)^2``.
    start_used : str
        The start that won; ``starts`` lists every start's outcome.
    nlp_size : dict
        Variables, constraints, Jacobian nonzeros.
    warnings : tuple of str
        Validation flags (e.g. re-simulation error above 1 %).
    open_loop : mapping or None
        Angle formulation (servo-realised optimum): the Floquet stability of the same gait under its
        open-loop joint torque (``stable``, ``leading``, ``floquet_multipliers``, ``dphi_difference``);
        JSON key ``open_loop_stability``.
    limit_estimate : LimitEstimate or None
        The continuation over the pieces (angle formulation, ``max_pieces``): the limit of its levels' exact
        objectives extrapolated from their measured rate, with its error estimate
        (:mod:`swimoc.ocp.extrapolation`); None without a continuation of at least three levels whose
        differences shrink.  ``objective_value`` stays the last level's (a solved, re-simulated gait).
    """

    problem: Any
    method: Any
    success: bool
    return_status: str
    message: str
    iterations: int
    wall_s: float
    objective_value: float
    dQ: np.ndarray
    dphi: float
    energy: float
    torque_max: float
    t: np.ndarray = field(repr=False)
    samples: Mapping[str, np.ndarray] = field(repr=False)
    knots: np.ndarray = field(repr=False)
    tau_knots: np.ndarray = field(repr=False)
    rates: np.ndarray = field(repr=False)
    baseline: Any = field(repr=False, default=None)
    ratio_vs_baseline: float = float("nan")
    resimulated: Mapping[str, Any] = field(repr=False, default_factory=dict)
    first_order: Mapping[str, Any] = field(repr=False, default_factory=dict)
    leading_order_bound: float | None = None
    start_used: str = ""
    starts: tuple = field(repr=False, default=())
    nlp_size: Mapping[str, int] = field(repr=False, default_factory=dict)
    warnings: tuple = ()
    objective_scale: float = 1.0
    torque_gait: Any = field(repr=False, default=None)
    convergence: tuple = field(repr=False, default=())
    formulation: str = "torque"
    problem_solved: str = ""
    realisation: str = ""
    stable: bool | None = None
    floquet_multipliers: tuple = field(repr=False, default=())
    other_formulation: Mapping[str, Any] | None = field(repr=False, default=None)
    open_loop: Mapping[str, Any] | None = field(repr=False, default=None)
    limit_estimate: Any = field(repr=False, default=None)

    @property
    def status(self) -> int:
        """scipy's convention: 0 success, 1 solver failure, 2 trivial optimum refused."""
        if self.success:
            return 0
        return 2 if self.return_status == "trivial_solution" else 1

    @property
    def tau_bound(self) -> float:
        """The torque bound of the problem solved."""
        return float(self.problem.tau_max)

    @property
    def torque_peak(self) -> float:
        """Peak ``|tau~|`` reached (old name :attr:`torque_max`)."""
        return float(self.torque_max)

    # ------------------------------------------------------------------ access
    def raise_for_status(self) -> "OCPResult":
        """Return self if successful, else raise :class:`OCPError`."""
        if not self.success:
            raise OCPError(self.message, self.return_status)
        return self

    @property
    def gait(self) -> PeriodicSpline:
        """The optimal torque ``tau~(t)`` as a reusable gait (exact: piecewise linear on the mesh).

        Feed it to ``periodic_orbit(ExternalSwimmer(p, 'torque'), res.gait)``
        (or the internal swimmer's torque drive).  Raises :class:`OCPError` for a
        failed solve.
        """
        self.raise_for_status()
        if self.torque_gait is not None:
            return self.torque_gait
        tau = np.array(self.tau_knots, dtype=float)
        tau[-1] = tau[0]
        return PeriodicSpline(np.array(self.knots), tau, degree=1)

    @property
    def angle_gait(self) -> PeriodicSpline:
        """The realised actuated angle (``phi`` or ``alpha``) as a periodic cubic spline."""
        self.raise_for_status()
        name = self.problem.angle_name
        t, v = self.t, self.samples[name]
        if t[-1] >= 1.0:
            t, v = t[:-1], v[:-1]
        return PeriodicSpline(t, v, degree=3)

    @property
    def torque(self) -> np.ndarray:
        """``tau~`` on the collocation grid (:attr:`t`)."""
        return self.samples["tau"]

    @property
    def baseline_ratio_resimulated(self) -> float:
        """Re-simulated objective over the baseline's."""
        r = self.resimulated.get("objective")
        b = None if self.baseline is None else self.baseline.objective
        return float(r / b) if r is not None and b else float("nan")

    def sample(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """``(t, values)`` of a state, algebraic, output, ``'tau'`` or ``'v'`` on the collocation grid."""
        if name == "Q":
            return self.t, np.vstack([self.samples["Qx"], self.samples["Qy"]])
        if name not in self.samples:
            raise KeyError(f"no variable {name!r}; have {sorted(self.samples)}")
        return self.t, self.samples[name]

    # ------------------------------------------------------------------ output
    def to_dict(self) -> dict:
        """JSON-ready summary (no arrays beyond the gait knots)."""
        base = None
        if self.baseline is not None:
            base = self.baseline.to_dict()
        d = {
            "success": bool(self.success),
            "return_status": self.return_status,
            "message": self.message,
            "problem": self.problem.to_dict(),
            "method": self.method.to_dict(),
            "objective": self.problem.objective,
            "objective_value": _f(self.objective_value),
            "dQ": [_f(v) for v in np.asarray(self.dQ, dtype=float)],
            "dphi": _f(self.dphi),
            "energy": _f(self.energy),
            "torque_max": _f(self.torque_max),
            "tau_max": float(self.problem.tau_max),
            "iterations": int(self.iterations),
            "wall_s": float(self.wall_s),
            "start_used": self.start_used,
            "starts": _clean([c.to_dict() if hasattr(c, "to_dict") else c for c in self.starts]),
            "nlp_size": _clean(dict(self.nlp_size)),
            "baseline": _clean(base),
            "ratio_vs_baseline": _f(self.ratio_vs_baseline),
            "ratio_vs_baseline_resimulated": _f(self.baseline_ratio_resimulated),
            "resimulated": _clean(self.resimulated.to_dict() if hasattr(self.resimulated, "to_dict")
                                  else dict(self.resimulated)),
            "first_order": _clean(dict(self.first_order)),
            "leading_order_bound": _f(self.leading_order_bound),
            "warnings": list(self.warnings),
            "status": self.status,
            "tau_bound": float(self.problem.tau_max),
            "torque_peak": _f(self.torque_max),
            "stable": self.stable,
            "floquet_multipliers": [[float(np.real(m)), float(np.imag(m))] for m in self.floquet_multipliers],
            "formulation": self.formulation,
            "problem_solved": self.problem_solved or _rate_limited_statement(self.problem, self.method),
            "realisation": self.realisation,
            "convergence": [r.to_dict() if hasattr(r, "to_dict") else dict(r) for r in self.convergence],
            "other_formulation": _clean(dict(self.other_formulation)) if self.other_formulation else None,
            "open_loop_stability": _clean(dict(self.open_loop)) if self.open_loop else None,
            "limit_estimate": _clean(self.limit_estimate.to_dict()) if self.limit_estimate is not None else None,
        }
        for key in ("resimulated", "first_order"):
            d[key].setdefault("dQ", None)
            d[key].setdefault("dphi", None)
        if d["baseline"] is None:
            d["baseline"] = {"dQ": None, "dphi": None, "gait": None, "objective": None}
        if self.success:
            d["gait"] = self.gait.to_dict()
            fo = self.first_order.get("objective")
            rs = self.resimulated.get("objective")
            d["first_order_ratio"] = _f(fo / rs) if fo is not None and rs else None
        else:
            d["gait"] = None
            d["first_order_ratio"] = None
        return d

    # -- PyData (swimoc.xarray_io, swimoc.dimensional) --
    def to_xarray(self, swimmer=None, n_s: int = 41):
        """As an ``xarray.Dataset`` (coords t, s; CF units; physical with ``swimmer``): :mod:`swimoc.xarray_io`."""
        from swimoc.xarray_io import ocp_to_xarray

        return ocp_to_xarray(self, swimmer, n_s)

    def dimensional(self, swimmer) -> dict:
        """The ``dimensional`` block for a physical ``swimmer``: :func:`swimoc.dimensional.dimensional_block`."""
        from swimoc.dimensional import dimensional_block

        return dimensional_block(swimmer, self)

    def _repr_html_(self) -> str:
        """Short HTML summary (what a notebook shows)."""
        from swimoc.xarray_io import result_html

        return result_html(self)
