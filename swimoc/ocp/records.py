"""Typed records of a phase-transcription solve: candidates, convergence rows, validations."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

__all__ = ["Candidate", "ConvergenceRow", "Validation"]


@dataclass(frozen=True, eq=False)
class Candidate:
    """One IPOPT run from one start at one resolution.

    ``w`` (the scaled primal vector) and ``nlp`` stay out of :meth:`to_dict`.
    """

    start: str
    description: str
    level: str
    modes: int
    intervals: int
    success: bool
    return_status: str
    ipopt_status: str
    objective: float
    iterations: int
    wall_s: float
    max_violation: float
    order: int
    exact_objective: float = float("nan")
    w: np.ndarray = field(repr=False, default=None)
    nlp: Any = field(repr=False, default=None)

    def to_dict(self) -> dict:
        """JSON-ready dict (no arrays)."""
        return {"start": self.start, "description": self.description, "level": self.level, "modes": self.modes,
                "intervals": self.intervals, "success": self.success, "return_status": self.return_status,
                "ipopt_status": self.ipopt_status, "objective": float(self.objective),
                "iterations": int(self.iterations), "wall_s": float(self.wall_s),
                "max_violation": float(self.max_violation), "exact_objective": float(self.exact_objective)}

    @property
    def score(self) -> float:
        """The ranking value: the exact (shooting) objective of the candidate's control when known."""
        return self.exact_objective if np.isfinite(self.exact_objective) else self.objective

    @property
    def status(self) -> int:
        """0 success, 1 failure, 2 trivial point refused (the convention of :attr:`OCPResult.status`)."""
        return 0 if self.success else (2 if self.return_status == "trivial_solution" else 1)

    def raise_for_status(self) -> "Candidate":
        """Return self if successful, else raise :class:`~swimoc.ocp.result.OCPError`."""
        if not self.success:
            from swimoc.ocp.result import OCPError

            raise OCPError(f"start {self.start} ({self.level}): {self.return_status}", self.return_status)
        return self

    def get(self, key: str, default=None):
        """Mapping-style access to :meth:`to_dict` (compatibility with the old dict candidates)."""
        return self.to_dict().get(key, default)

    def __getitem__(self, key: str):
        return self.to_dict()[key]


@dataclass(frozen=True)
class ConvergenceRow:
    """One row of the convergence table: the regularisation, the resolution and the objective."""

    regularisation: str
    modes: int
    per_phase: int
    intervals: int
    objective: float
    iterations: int
    peak_rate: float | None = None
    pieces: int | None = None
    exact_objective: float | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict (``peak_rate``: the largest ``|dtau~/dt|`` of a torque-rate level, else None;
        ``pieces``: the phases of a level of the continuation over pieces
        (:mod:`swimoc.ocp.continuation`), with ``exact_objective`` the re-simulated objective of its
        control; None elsewhere)."""
        return asdict(self)


@dataclass(frozen=True, eq=False)
class Validation:
    """Re-simulation of an optimum (physical units) and the checks made on it.

    ``ok`` requires the objective within :data:`RESIM_TOL` of the optimiser's
    and every bound held on the re-simulated orbit to 1e-3 relative.
    """

    objective: float
    dQ: tuple[float, float]
    dphi: float
    energy: float
    objective_error: float
    torque_peak: float
    bound_excess: float
    angle_peak: float | None
    angle_excess: float
    ok: bool
    stable: bool
    floquet_multipliers: tuple
    neutral_multipliers: dict
    newton_iterations: int
    periodicity_residual: float
    modes: int
    method: str
    wall_s: float
    status: str = ""
    orbit: Any = field(repr=False, default=None)

    def to_dict(self) -> dict:
        """JSON-ready dict (multipliers as ``[re, im]`` pairs; no orbit)."""
        return {"objective": self.objective, "dQ": list(self.dQ), "dphi": self.dphi, "energy": self.energy,
                "objective_error": self.objective_error, "error": self.objective_error,
                "torque_peak": self.torque_peak, "torque_max": self.torque_peak, "bound_excess": self.bound_excess,
                "angle_peak": self.angle_peak, "angle_excess": self.angle_excess, "ok": self.ok,
                "stable": self.stable,
                "floquet_multipliers": [[float(np.real(m)), float(np.imag(m))] for m in self.floquet_multipliers],
                "neutral_multipliers": dict(self.neutral_multipliers), "newton_iterations": self.newton_iterations,
                "periodicity_residual": self.periodicity_residual, "modes": self.modes, "method": self.method,
                "wall_s": self.wall_s, "status": self.status}

    @property
    def success(self) -> bool:
        """True if the re-simulation ran and passed every check (``ok``); the reason otherwise in :attr:`status`."""
        return bool(self.ok)

    def raise_for_status(self) -> "Validation":
        """Return self if ``ok``, else raise :class:`~swimoc.ocp.result.OCPError` (status ``'resimulation_mismatch'``)."""
        if not self.ok:
            from swimoc.ocp.result import OCPError

            raise OCPError(self.status or f"re-simulation check failed (objective error {self.objective_error:.3g}, "
                           f"bound excess {self.bound_excess:.3g})", "resimulation_mismatch")
        return self

    def get(self, key: str, default=None):
        """Mapping-style access (the orbit under ``'orbit'``)."""
        if key == "orbit":
            return self.orbit
        return self.to_dict().get(key, default)

    def __getitem__(self, key: str):
        if key == "orbit":
            return self.orbit
        return self.to_dict()[key]

    def __contains__(self, key) -> bool:
        return key == "orbit" or key in self.to_dict()

    def keys(self):
        """Keys of :meth:`to_dict` (plus ``'orbit'``)."""
        return list(self.to_dict()) + ["orbit"]

    def items(self):
        """Items of :meth:`to_dict` (plus the orbit)."""
        return list(self.to_dict().items()) + [("orbit", self.orbit)]
