"""Frozen option records of the optimal-control layer: the problem, the torque-rate
regularisation and the transcription method.

The problem (:class:`GaitOCP`, in :mod:`swimoc.ocp.problem`) says *what* is
optimised; the method (:class:`DirectCollocation`) says *how* it is
transcribed into a nonlinear program; :class:`TorqueRate` is the
regularisation that makes the torque continuous (see below).  Solver options
(IPOPT) live here and in :mod:`swimoc.ocp.transcription` only; the physics
never sees them.

Torque-rate regularisation
--------------------------
At leading order in the Machin number the torque-bounded optimum is bang-bang
(``shared/paper/NOTES.md``, "Optimal control"), so an unregularised discrete
optimum chatters and changes with the mesh.  The torque ``tau~`` is therefore
a *state* and its rate ``v = dtau~/dt`` the control, piecewise constant on
each collocation interval, with

* a rate bound ``|v| <= rate_max``, ``rate_max = 2 tau_max / ramp``: ``ramp``
  is the shortest time (fraction of the period) in which the torque can swing
  from ``-tau_max`` to ``+tau_max``.  Default ``ramp = 0.05`` (5 % of the
  period);
* optionally a quadratic penalty ``penalty * int_0^1 (v / rate_max)^2 dt``
  subtracted from the normalised objective (default 0).

With a finite rate the continuous problem is well posed (the torque is
Lipschitz) and the discrete optimum converges as the mesh is refined.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["TorqueRate", "DirectCollocation", "PhaseCollocation", "IpoptOptions", "DEFAULT_RAMP", "SCHEMES"]

#: Default shortest full torque swing (-tau_max -> +tau_max) as a fraction of the period.
DEFAULT_RAMP = 0.05
#: Collocation point families offered.
SCHEMES = ("radau", "legendre")


def _positive_int(name: str, value, minimum: int = 1) -> int:
    if isinstance(value, bool) or int(value) != value or int(value) < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class TorqueRate:
    """Torque-rate regularisation (the control is ``v = dtau~/dt``).

    Parameters
    ----------
    ramp : float or None
        Shortest full swing ``-tau_max -> +tau_max`` as a fraction of the
        period, ``0 < ramp <= 1``; the rate bound is ``2 tau_max / ramp``.
        ``None`` removes the bound (then only ``penalty`` regularises, and
        with ``penalty = 0`` the optimum chatters).
    penalty : float
        Weight ``w >= 0`` of ``w int (v / rate_scale)^2 dt`` subtracted from
        the normalised objective (objective / reference scale);
        ``rate_scale = 2 tau_max / DEFAULT_RAMP`` when ``ramp`` is None.
    """

    ramp: float | None = DEFAULT_RAMP
    penalty: float = 0.0

    def __post_init__(self) -> None:
        if self.ramp is not None:
            r = float(self.ramp)
            if not (math.isfinite(r) and 0.0 < r <= 1.0):
                raise ValueError(f"torque_rate.ramp must be in (0, 1] or None, got {self.ramp!r}")
            object.__setattr__(self, "ramp", r)
        w = float(self.penalty)
        if not (math.isfinite(w) and w >= 0.0):
            raise ValueError(f"torque_rate.penalty must be finite and >= 0, got {self.penalty!r}")
        object.__setattr__(self, "penalty", w)
        if self.ramp is None and w == 0.0:
            pass  # allowed: the unregularised (chattering) problem, for demonstrations

    def rate_max(self, tau_max: float) -> float | None:
        """The rate bound ``2 tau_max / ramp`` (None without a bound)."""
        return None if self.ramp is None else 2.0 * tau_max / self.ramp

    def rate_scale(self, tau_max: float) -> float:
        """Scale of ``v`` in the penalty: ``rate_max``, or ``2 tau_max / DEFAULT_RAMP``."""
        return 2.0 * tau_max / (self.ramp if self.ramp is not None else DEFAULT_RAMP)

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"ramp": self.ramp, "penalty": self.penalty}


@dataclass(frozen=True)
class IpoptOptions:
    """IPOPT controls used by :class:`DirectCollocation`.

    Parameters
    ----------
    print_level : int
        IPOPT ``print_level`` (0..12).  Console output is sent to stderr,
        never stdout.
    max_iter : int
        Iteration limit.
    tol : float
        IPOPT ``tol`` (scaled NLP error).
    acceptable_tol : float
        IPOPT ``acceptable_tol``; an "acceptable level" exit counts as success.
    log_file : str or None
        Also write IPOPT's log to this file (``output_file``, level 5).
    linear_solver : str
        IPOPT linear solver (``mumps`` ships with CasADi).
    """

    print_level: int = 0
    max_iter: int = 400
    tol: float = 1e-8
    acceptable_tol: float = 1e-6
    log_file: str | None = None
    linear_solver: str = "mumps"
    mu_strategy: str = "adaptive"
    mu_init: float = 1e-3
    bound_push: float = 1e-6

    def __post_init__(self) -> None:
        if isinstance(self.print_level, bool) or int(self.print_level) != self.print_level \
                or not 0 <= int(self.print_level) <= 12:
            raise ValueError(f"print_level must be an integer in 0..12, got {self.print_level!r}")
        object.__setattr__(self, "print_level", int(self.print_level))
        object.__setattr__(self, "max_iter", _positive_int("max_iter", self.max_iter))
        for name in ("tol", "acceptable_tol"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {getattr(self, name)!r}")
            object.__setattr__(self, name, v)

    def casadi_options(self) -> dict:
        """The ``nlpsol`` options dict."""
        ipopt = {
            "print_level": self.print_level,
            "max_iter": self.max_iter,
            "tol": self.tol,
            "acceptable_tol": self.acceptable_tol,
            "acceptable_iter": 10,
            "linear_solver": self.linear_solver,
            "sb": "yes",
            "mu_strategy": self.mu_strategy,
            "mu_init": self.mu_init,
            "bound_push": self.bound_push,
            "bound_frac": self.bound_push,
        }
        if self.log_file is not None:
            ipopt["output_file"] = str(self.log_file)
            ipopt["file_print_level"] = 5
        return {"ipopt": ipopt, "print_time": False, "error_on_fail": False}

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"print_level": self.print_level, "max_iter": self.max_iter, "tol": self.tol,
                "acceptable_tol": self.acceptable_tol, "log_file": self.log_file,
                "linear_solver": self.linear_solver}


@dataclass(frozen=True)
class DirectCollocation:
    """Direct collocation transcription of a :class:`~swimoc.ocp.problem.GaitOCP`.

    Parameters
    ----------
    intervals : int
        Number K of collocation intervals on the period [0, 1].
    degree : int
        Collocation degree d (stages per interval), 1..9.
    scheme : {'radau', 'legendre'}
        Radau IIA (stiffly accurate, L-stable: the default, and what the stiff
        tail needs) or Gauss-Legendre points.
    mesh : sequence of float, optional
        Interval boundaries ``0 = t_0 < t_1 < ... < t_K = 1`` (then
        ``intervals`` is ignored and taken from the mesh); default uniform.
    ipopt : IpoptOptions
        Solver controls (print level, iterations, tolerances, log file).

    Defaults: ``degree = 3`` and ``intervals = 40`` keep the optimiser's
    objective within 0.1 % of a fine re-simulation for the rate-bounded
    (5 % ramp) optima of the default problems (the ramp spans two intervals);
    see ``results/ocp_table.md`` and ``tests/test_ocp_external.py`` (mesh
    convergence).  With a shorter ramp refine the mesh accordingly: the NOTES'
    unregularised optima needed K = 80 (degree 3) or degree 5 for 1 %.
    """

    intervals: int = 40
    degree: int = 3
    scheme: str = "radau"
    mesh: tuple[float, ...] | None = None
    ipopt: IpoptOptions = IpoptOptions()

    def __post_init__(self) -> None:
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {self.scheme!r}")
        object.__setattr__(self, "degree", _positive_int("degree", self.degree))
        if self.degree > 9:
            raise ValueError(f"degree must be <= 9, got {self.degree}")
        if self.mesh is not None:
            m = np.asarray(self.mesh, dtype=float).ravel()
            if m.size < 3 or not np.all(np.isfinite(m)) or m[0] != 0.0 or m[-1] != 1.0 or np.any(np.diff(m) <= 0):
                raise ValueError("mesh must be strictly increasing from 0 to 1 with at least 2 intervals")
            object.__setattr__(self, "mesh", tuple(float(v) for v in m))
            object.__setattr__(self, "intervals", m.size - 1)
        else:
            object.__setattr__(self, "intervals", _positive_int("intervals", self.intervals, 2))
        if not isinstance(self.ipopt, IpoptOptions):
            raise ValueError(f"ipopt must be an IpoptOptions, got {type(self.ipopt).__name__}")

    @property
    def grid(self) -> np.ndarray:
        """Interval boundaries ``t_0 .. t_K`` (K+1,)."""
        if self.mesh is not None:
            return np.array(self.mesh)
        return np.linspace(0.0, 1.0, self.intervals + 1)

    @property
    def uniform(self) -> bool:
        """True for the uniform mesh."""
        return self.mesh is None

    def with_ipopt(self, **changes) -> "DirectCollocation":
        """A copy with some IPOPT options changed."""
        d = self.ipopt.to_dict()
        d.update(changes)
        return DirectCollocation(self.intervals, self.degree, self.scheme, self.mesh, IpoptOptions(**d))

    def refined(self, factor: int = 2) -> "DirectCollocation":
        """The same method on a mesh with every interval split into ``factor`` equal parts."""
        factor = _positive_int("factor", factor)
        g = self.grid
        fine = np.concatenate([np.linspace(a, b, factor + 1)[:-1] for a, b in zip(g[:-1], g[1:])] + [[1.0]])
        mesh = None if self.mesh is None else tuple(fine)
        return DirectCollocation(self.intervals * factor, self.degree, self.scheme, mesh, self.ipopt)

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"intervals": self.intervals, "degree": self.degree, "scheme": self.scheme,
                "mesh": None if self.mesh is None else list(self.mesh), "ipopt": self.ipopt.to_dict()}


@dataclass(frozen=True)
class PhaseCollocation:
    """Switching-time (phase) transcription: the default method, for the physical problem.

    The torque (or, in the angle formulation, the joint-angle rate) is
    piecewise constant on ``2 * strokes`` phases of free durations, each cut
    into ``per_phase`` graded Radau intervals; switches sit at phase
    boundaries, anywhere in the period (see :mod:`swimoc.ocp.layout`).  No
    regularisation: ``|tau~| <= tau_bound`` and nothing else.

    Parameters
    ----------
    strokes : int
        Largest number M of strokes per period in the start families
        (``square1..squareM``, ``mixed2..mixedM``); the NLP has 2M phases.
    per_phase : int
        Intervals per phase of the final level; the convergence table adds the
        level ``2 * per_phase`` when ``refine`` is set.
    degree : int
        Radau degree.
    grading : float
        Ratio of consecutive interval lengths inside a phase (>= 1; the shortest
        right after a switch, where the tail relaxes).
    screen_modes, screen_per_phase : int
        The cheap screening resolution every start is solved at first.
    screen_max_iter : int or None
        IPOPT iteration cap of the screening level (None: ``ipopt.max_iter``).
        A start that reaches it is stopped and listed with status
        ``'screen_iteration_cap'``; it is solved again without the cap (same
        guess, so the uncapped result) only if its last iterate's objective
        is within the refinement's pruning gap of the best converged start's,
        or if no start converged (:mod:`swimoc.ocp.screening`).  Depends on
        iteration counts and values only: deterministic.
    keep : int
        Best distinct screened optima refined at the final resolution.
    refine : bool
        Also solve at ``2 * per_phase`` (warm-started): the reported optimum
        is the finest level, the table shows the convergence.
    formulation : {'torque', 'angle'}
        ``'angle'`` (internal swimmer): the joint angle is driven through its
        rate and the joint torque computed and bounded.
    tie_break : float
        Weight of a tiny term that makes idle phase boundaries unique while
        screening; the final level is polished with weight 0.
    controls : {'auto', 'phase', 'interval'}
        The control is constant on each phase (bang-bang optima: thrust,
        lateral, turn; ``'auto'``) or on each interval (``efficiency`` under
        ``'auto'``; phases then last at most 3/P of the period, so that no long
        interval hides a switch).
    transitions : bool
        After screening, give every switch a short phase of its own with a
        free level (a pause or a partial torque): the optimum holds such
        pauses while the tail relaxes.  The families then have ``4n`` phases.
    max_refinements : int
        While the re-simulation disagrees by more than 0.5 %, double the
        intervals per phase and solve again (warm-started), at most this often
        (default 1: at small torque bounds the stroke families lie within the
        default mesh's discretisation error of each other).
    ipopt : IpoptOptions
    pieces : int or None
        Phases (pieces of constant control, each of free duration) of every
        family's NLP; default ``2 n`` for the family of ``n`` strokes.  The
        internal swimmer's angle formulation uses many (``2 n`` pieces make
        the joint-angle rate constant on each half stroke, a restricted control
        space; with ``pieces`` phases it is any piecewise-constant rate with
        that many pieces, which converges to the physical optimum as
        ``pieces`` grows: the convergence table).
    max_pieces : int or None
        Continuation over the pieces (:mod:`swimoc.ocp.continuation`): the
        optimum at ``pieces`` is refined by doubling the pieces (every piece
        cut in two, warm-started) up to ``max_pieces``; None: no continuation.
    pieces_rtol : float
        The continuation stops early when one doubling gains less than this
        (relative).
    """

    strokes: int = 4
    per_phase: int = 6
    degree: int = 3
    grading: float = 1.5
    screen_modes: int = 4
    screen_per_phase: int = 3
    screen_max_iter: int | None = 60
    keep: int = 2
    refine: bool = False
    formulation: str = "torque"
    tie_break: float = 0.0
    controls: str = "auto"
    transitions: bool = True
    max_refinements: int = 1
    ipopt: IpoptOptions = IpoptOptions(max_iter=300)
    pieces: int | None = None
    max_pieces: int | None = None
    pieces_rtol: float = 1e-3

    def phase_controls(self, problem) -> bool:
        """True if the control is constant on each phase for ``problem``."""
        if self.controls == "auto":
            return problem.objective != "efficiency"
        return self.controls == "phase"

    def __post_init__(self) -> None:
        for name, lo in (("strokes", 1), ("per_phase", 1), ("degree", 1), ("screen_modes", 2),
                         ("screen_per_phase", 1), ("keep", 1), ("max_refinements", 0)):
            object.__setattr__(self, name, _positive_int(name, getattr(self, name), lo))
        if self.degree > 9:
            raise ValueError(f"degree must be <= 9, got {self.degree}")
        g = float(self.grading)
        if not (math.isfinite(g) and 1.0 <= g <= 4.0):
            raise ValueError(f"grading must be in [1, 4], got {self.grading!r}")
        object.__setattr__(self, "grading", g)
        if self.controls not in ("auto", "phase", "interval"):
            raise ValueError(f"controls must be 'auto', 'phase' or 'interval', got {self.controls!r}")
        if self.formulation not in ("torque", "angle"):
            raise ValueError(f"formulation must be 'torque' or 'angle', got {self.formulation!r}")
        tb = float(self.tie_break)
        if not (math.isfinite(tb) and tb >= 0):
            raise ValueError(f"tie_break must be finite and >= 0, got {self.tie_break!r}")
        object.__setattr__(self, "tie_break", tb)
        if not isinstance(self.ipopt, IpoptOptions):
            raise ValueError(f"ipopt must be an IpoptOptions, got {type(self.ipopt).__name__}")
        if self.screen_max_iter is not None:
            object.__setattr__(self, "screen_max_iter", _positive_int("screen_max_iter", self.screen_max_iter))
        if self.pieces is not None:
            object.__setattr__(self, "pieces", _positive_int("pieces", self.pieces, 2 * self.strokes))
        if self.max_pieces is not None:
            object.__setattr__(self, "max_pieces", _positive_int("max_pieces", self.max_pieces, self.phases))
        pr = float(self.pieces_rtol)
        if not (math.isfinite(pr) and pr >= 0):
            raise ValueError(f"pieces_rtol must be finite and >= 0, got {self.pieces_rtol!r}")
        object.__setattr__(self, "pieces_rtol", pr)

    @property
    def phases(self) -> int:
        """Number of phases of the largest family: ``pieces``, or ``2 * strokes``."""
        return self.pieces if self.pieces is not None else 2 * self.strokes

    @property
    def intervals(self) -> int:
        """Intervals of the final level (before ``refine``)."""
        return self.phases * self.per_phase

    @property
    def scheme(self) -> str:
        """Collocation points (Radau IIA)."""
        return "radau"

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"kind": "phase_collocation", "strokes": self.strokes, "phases": self.phases,
                "per_phase": self.per_phase, "intervals": self.intervals, "degree": self.degree,
                "grading": self.grading, "screen_modes": self.screen_modes,
                "screen_per_phase": self.screen_per_phase, "screen_max_iter": self.screen_max_iter,
                "keep": self.keep, "refine": self.refine,
                "formulation": self.formulation, "tie_break": self.tie_break, "scheme": "radau",
                "controls": self.controls, "transitions": self.transitions,
                "max_refinements": self.max_refinements, "pieces": self.pieces,
                "max_pieces": self.max_pieces, "pieces_rtol": self.pieces_rtol,
                "ipopt": self.ipopt.to_dict()}
