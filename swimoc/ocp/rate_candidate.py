"""Typed outcome of one start of the rate-limited transcription (:mod:`swimoc.ocp.solve`), and the
Floquet stability of its re-simulated optimum (:func:`orbit_stability`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["StartCandidate", "RateStability", "orbit_stability"]


@dataclass(frozen=True, eq=False)
class StartCandidate:
    """One IPOPT run of the rate-limited NLP from one start (or a start that could not be built).

    Attributes
    ----------
    start, description : str
        The start's name and what it is.
    success : bool
        True for a converged, non-trivial point (scipy's convention with
        :attr:`return_status` and :attr:`message`).
    return_status : str
        IPOPT's status, or ``'trivial_solution'``, ``'start_failed'``, ``'continuation_failed'``.
    ipopt_status : str
        IPOPT's own status (before the trivial-point check).
    objective, torque_max, max_violation : float
        Objective, peak ``|tau~|`` and constraint violation of the point (nan if none).
    iterations : int
    wall_s : float
    message : str
        Why a start failed to be built ('' otherwise).
    raw, nlp : RawSolution, CollocationNLP
        The solver's primal point and the NLP it belongs to (not in :meth:`to_dict`).
    """

    start: str
    description: str = ""
    success: bool = False
    return_status: str = "start_failed"
    ipopt_status: str = ""
    objective: float = float("nan")
    iterations: int = 0
    wall_s: float = 0.0
    torque_max: float = float("nan")
    max_violation: float = float("nan")
    message: str = ""
    raw: Any = field(repr=False, default=None)
    nlp: Any = field(repr=False, default=None)

    @property
    def status(self) -> int:
        """0 success, 1 failure, 2 trivial point refused (as :attr:`OCPResult.status`)."""
        return 0 if self.success else (2 if self.return_status == "trivial_solution" else 1)

    def raise_for_status(self) -> "StartCandidate":
        """Return self if successful, else raise :class:`~swimoc.ocp.result.OCPError`."""
        if not self.success:
            from swimoc.ocp.result import OCPError

            raise OCPError(self.message or f"start {self.start}: {self.return_status}", self.return_status)
        return self

    def to_dict(self) -> dict:
        """JSON-ready dict (the keys of the former dict candidates; no arrays)."""
        if self.raw is None:  # a start that could not be built
            return {"start": self.start, "success": bool(self.success), "return_status": self.return_status,
                    "message": self.message, "iterations": int(self.iterations), "wall_s": float(self.wall_s)}
        return {"start": self.start, "description": self.description, "success": bool(self.success),
                "return_status": self.return_status, "ipopt_status": self.ipopt_status,
                "objective": float(self.objective), "iterations": int(self.iterations),
                "wall_s": float(self.wall_s), "torque_max": float(self.torque_max),
                "max_violation": float(self.max_violation)}

    def get(self, key: str, default=None):
        """Mapping-style access to :meth:`to_dict` (compatibility with the former dict candidates)."""
        return self.to_dict().get(key, default)

    def __getitem__(self, key: str):
        return self.to_dict()[key]

    @classmethod
    def of_run(cls, nlp, raw, start, problem, scale: float, trivial_fraction: float) -> "StartCandidate":
        """The candidate of IPOPT's point ``raw`` from ``start``; a trivial point is refused.

        Trivial: objective at most ``trivial_fraction * scale`` or peak torque at
        most ``trivial_fraction * tau_max`` (IPOPT reports the zero gait, a
        stationary point, as a success).
        """
        J = float(nlp.quantities(raw.w)[0])
        u = nlp.unpack(raw.w)
        tmax = float(np.max(np.abs(u["xs"][:, -1]))) if raw.w.size else 0.0
        tmax = max(tmax, float(np.max(np.abs(u["X"][:, :, -1]), initial=0.0)))
        trivial = (not np.isfinite(J)) or J <= trivial_fraction * scale or tmax <= trivial_fraction * problem.tau_max
        status = "trivial_solution" if raw.success and trivial else raw.return_status
        return cls(start=start.name, description=start.description, success=bool(raw.success and not trivial),
                   return_status=status, ipopt_status=raw.return_status, objective=J, iterations=raw.iterations,
                   wall_s=raw.wall_s, torque_max=tmax, max_violation=raw.max_violation, raw=raw, nlp=nlp)


@dataclass(frozen=True)
class RateStability:
    """Floquet stability of a rate-limited optimum's re-simulated periodic orbit.

    Attributes
    ----------
    stable : bool or None
        Every non-neutral multiplier inside the unit circle (None only when no
        orbit could be re-simulated; :attr:`status` says why).
    floquet_multipliers : tuple of complex
        Multipliers of the periodic states under the optimum's open-loop torque,
        by decreasing modulus.
    neutral : dict
        The neutral multipliers, by name (phase, free mean angle).
    status : str
        '' when the multipliers were computed, else the reason they are missing.
    """

    stable: bool | None
    floquet_multipliers: tuple = ()
    neutral: dict = field(default_factory=dict)
    status: str = ""

    def realisation(self) -> str:
        """How the stored rate-limited optimum must be realised (and whether it is stable that way)."""
        if self.stable is None:
            return (f"apply the open-loop torque tau~(t) of `gait` (piecewise linear on the mesh); its Floquet "
                    f"stability is unknown ({self.status}).")
        # the neutral multipliers (exactly 1, by symmetry) come first (swimoc.solvers.floquet)
        mu = np.abs(np.asarray(self.floquet_multipliers[len(self.neutral):]))
        lead = float(np.max(mu)) if mu.size else 0.0
        s = (f"apply the open-loop torque tau~(t) of `gait` (piecewise linear on the mesh). Under it the "
             f"periodic orbit is {'stable' if self.stable else 'UNSTABLE'} (largest non-neutral Floquet "
             f"multiplier |mu| = {lead:.4g}")
        return s + (")." if self.stable else "): open loop it drifts away; realise it with feedback.")


def orbit_stability(orbit, refloquet=None) -> RateStability:
    """The :class:`RateStability` of a re-simulated orbit (``OrbitResult``).

    Parameters
    ----------
    orbit : OrbitResult or None
        The re-simulation (:func:`swimoc.ocp.validate.resimulate`'s ``orbit``).
    refloquet : callable, optional
        ``refloquet(orbit) -> OrbitResult`` with the multipliers, for solvers
        that do not compute them by default (the nonlinear tail's collocation,
        re-solved from the converged orbit with ``floquet=True``).

    Returns
    -------
    RateStability
        ``stable = None`` with the reason in ``status`` when there is no orbit
        or the multipliers could not be computed.
    """
    if orbit is None:
        return RateStability(None, status="the re-simulation failed, so the orbit's stability is unknown")
    if getattr(orbit, "stable", None) is None and refloquet is not None:
        try:
            orbit = refloquet(orbit)
        except Exception as exc:  # noqa: BLE001 - reported, never returned as an answer
            return RateStability(None, status=f"Floquet multipliers could not be computed: {exc}")
    if getattr(orbit, "stable", None) is None or orbit.floquet_multipliers is None:
        return RateStability(None, status=f"the re-simulation ({getattr(orbit, 'method', '?')}) has no Floquet "
                                          "multipliers")
    mult = tuple(complex(m) for m in np.asarray(orbit.floquet_multipliers).ravel())
    return RateStability(bool(orbit.stable), mult, dict(getattr(orbit, "neutral", None) or {}))
