"""The planner's result: :class:`Plan` (a gait schedule of :class:`Run` s and its cycle-map prediction).

Produced by :func:`swimoc.planning.plan`; :func:`problem_statement` says what
was solved (restrictions, local optimality).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from swimoc.params import Params
from swimoc.planning.cyclemap import CycleMap
from swimoc.planning.problem import PlanOptions, Target

__all__ = ["Plan", "Run", "problem_statement"]


@dataclass(frozen=True)
class Run:
    """One run of a schedule: ``cycles`` repetitions of the gait ``spec`` (family parameters ``p``)."""

    p: tuple
    cycles: int
    spec: str
    heading: float | None = None
    describe: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """``{'gait': spec, 'cycles': n, 'params': {...}}``."""
        return {"gait": self.spec, "cycles": int(self.cycles), "params": dict(self.describe)}


@dataclass(frozen=True)
class Plan:
    """A planned gait schedule and its prediction by the cycle map.

    Attributes
    ----------
    runs : tuple of Run
        The run-length schedule (see :attr:`schedule`).
    predicted_path : (cycles + 1, 3) array
        Cycle-start poses (x, y, phi) predicted by the cycle map.
    success, status, message : bool, str, str
        Outcome of the integer-stage NLP (and of the relaxed one in ``relaxed``).
    relaxed : dict
        The continuous relaxation's solution (counts, objective, status).
    starts : list of dict
        Per start: label, status, objective.
    problem : dict
        What was solved (target, obstacles, waypoints, torque bound, objective, family, restrictions).
    """

    swimmer: str
    params: Params
    cycle_map: CycleMap
    target: Target
    obstacles: tuple
    waypoints: tuple
    options: PlanOptions
    torque_max: float
    runs: tuple
    predicted_path: np.ndarray
    success: bool
    status: str
    message: str
    relaxed: dict
    starts: list
    wall_s: float
    start_pose: tuple = (0.0, 0.0, 0.0)
    transients: np.ndarray | None = None
    start_tail: np.ndarray | None = None

    @property
    def schedule(self) -> list:
        """Run-length schedule: ``[{'gait': SPEC, 'cycles': n, 'params': {...}}, ...]``."""
        return [r.to_dict() for r in self.runs]

    @property
    def cycles(self) -> int:
        """Total number of cycles."""
        return int(sum(r.cycles for r in self.runs))

    @property
    def predicted_pose(self) -> np.ndarray:
        """Final pose (x, y, phi) predicted by the cycle map."""
        return self.predicted_path[-1].copy()

    def gait_per_cycle(self) -> np.ndarray:
        """Family parameters of every cycle, shape (cycles, d)."""
        rows = [np.tile(np.asarray(r.p, dtype=float), (r.cycles, 1)) for r in self.runs if r.cycles]
        return np.vstack(rows) if rows else np.zeros((0, self.cycle_map.family.dim))

    def path_length(self) -> float:
        """Length of the predicted cycle-start polyline (units of L)."""
        return float(np.sum(np.hypot(*np.diff(self.predicted_path[:, :2], axis=0).T)))

    def predicted_clearance(self) -> float:
        """min over cycles of ``|X_k - c| - R - r_cargo - excursion(p_k)`` (inf without obstacles)."""
        if not self.obstacles:
            return math.inf
        exc = np.array([self.cycle_map.evaluate(p)["excursion"] for p in self.gait_per_cycle()])
        X = self.predicted_path[:-1, :2]
        return float(min(np.min(np.hypot(X[:, 0] - o.x, X[:, 1] - o.y) - o.radius - self.params.rho - exc)
                         for o in self.obstacles))

    def simulate(self, noise=None, seed: int = 0, steps_per_period: int = 32):
        """Simulate the whole schedule with the full model (see :func:`swimoc.planning.execute.execute`)."""
        from swimoc.planning.execute import execute

        return execute(self, noise=noise, seed=seed, steps_per_period=steps_per_period)

    def to_xarray(self, swimmer=None):
        """Predicted cycle-start poses as an ``xarray.Dataset`` (coord t; CF units): :mod:`swimoc.xarray_io`."""
        from swimoc.xarray_io import plan_to_xarray

        return plan_to_xarray(self, swimmer)

    def _repr_html_(self) -> str:
        """Short HTML summary (what a notebook shows)."""
        from swimoc.xarray_io import result_html

        return result_html(self)

    def summary(self) -> dict:
        """JSON-ready summary (schedule, predicted pose, status, problem statement)."""
        return {"success": self.success, "status": self.status, "message": self.message, "cycles": self.cycles,
                "schedule": self.schedule, "predicted_pose": self.predicted_pose.tolist(),
                "predicted_clearance": self.predicted_clearance(), "path_length": self.path_length(),
                "torque_max": self.torque_max, "relaxed": self.relaxed, "starts": self.starts,
                "wall_s": self.wall_s, "cycle_map": self.cycle_map.to_dict(),
                "transients": None if self.transients is None else np.asarray(self.transients).tolist(),
                "problem": problem_statement(self)}


def problem_statement(p: Plan) -> dict:
    """What was solved, stated (restrictions included)."""
    fam = p.cycle_map.family
    return {"swimmer": p.swimmer, "target": p.target.to_dict(), "start_pose": list(p.start_pose),
            "obstacles": [o.to_dict() for o in p.obstacles], "waypoints": [list(w) for w in p.waypoints],
            "objective": p.options.objective, "cycles_given": p.options.cycles, "torque_bound": p.torque_max,
            "gait_family": type(fam).__name__, "family_box": {n: [lo, hi] for n, lo, hi in
                                                              zip(fam.names, fam.lower, fam.upper)},
            "runs_per_leg_max": p.options.segments, "keep_out": "cargo disc (radius rho) outside every disc, "
            "within-cycle path covered by the excursion margin", "optimality": "local optimum of the relaxed "
            "run-length NLP from the listed starts; integer counts re-solved (not a global optimum)"}
