"""What a motion-planning problem states: target, obstacles, waypoints, bounds, objective."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from swimoc.params import finite_float

__all__ = ["Target", "Obstacle", "PlanOptions", "OBJECTIVES", "parse_target", "parse_obstacle"]

#: Planner objectives.
OBJECTIVES = ("cycles", "energy")


@dataclass(frozen=True)
class Target:
    """Target pose in the lab frame (lengths in units of L): ``phi=None`` leaves the heading free."""

    x: float
    y: float
    phi: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", finite_float("target x", self.x))
        object.__setattr__(self, "y", finite_float("target y", self.y))
        if self.phi is not None:
            object.__setattr__(self, "phi", finite_float("target phi", self.phi))

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"x": self.x, "y": self.y, "phi": self.phi}


@dataclass(frozen=True)
class Obstacle:
    """Circular keep-out disc: centre ``(x, y)``, ``radius`` (units of L); the cargo disc must stay out."""

    x: float
    y: float
    radius: float

    def __post_init__(self) -> None:
        for name in ("x", "y", "radius"):
            object.__setattr__(self, name, finite_float(f"obstacle {name}", getattr(self, name)))
        if self.radius <= 0:
            raise ValueError(f"obstacle radius must be > 0, got {self.radius}")

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"x": self.x, "y": self.y, "radius": self.radius}


@dataclass(frozen=True)
class PlanOptions:
    """Options of the run-length planner.

    Attributes
    ----------
    objective : {'cycles', 'energy'}
        Fewest cycles (continuous relaxation, then integer counts), or least
        actuation work ``sum n_j work(p_j)`` at a given total ``cycles``.
    cycles : int, optional
        Total number of cycles M for ``objective='energy'``.
    torque_max : float, optional
        Bound on max |tau~| of every gait used (default: the reference gait's peak torque).
    segments : int
        Gait runs per leg (a leg ends at a waypoint or the target); more give more freedom.
    samples : int
        Points per run at which the keep-out constraints are imposed (the margin
        covers the path between samples and the within-cycle excursion).
    clearance : float
        Extra margin added to every keep-out radius (units of L).
    max_iter, tol, print_level : int, float, int
        IPOPT settings.
    max_cycles : float
        Upper bound on any run's cycle count.
    transients : int
        Iterations of the gait-change transient correction (internal swimmer):
        the rigid offsets ``delta_j`` are measured by the time stepper for the
        current gaits and the integer-stage NLP re-solved with them; 0 ignores
        transients (the plan is then exact only for the cycle map).
    terminal : {'hard', 'soft'}
        'hard': reach the target exactly; 'soft': closest approach (least squares,
        heading weighted 1e-2 rad^-2 against L^-2 ... scaled) within at most
        ``cycles_max`` cycles (the receding-horizon fallback when the target
        can no longer be reached without a loop).
    cycles_max : float, optional
        Bound on the total cycles for ``terminal='soft'``.
    """

    objective: str = "cycles"
    cycles: int | None = None
    torque_max: float | None = None
    segments: int = 3
    samples: int = 24
    clearance: float = 0.0
    max_iter: int = 500
    tol: float = 1e-9
    print_level: int = 0
    max_cycles: float = 1e5
    transients: int = 2
    terminal: str = "hard"
    cycles_max: float | None = None
    waypoints: tuple = field(default=())

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if self.objective == "energy" and (self.cycles is None or int(self.cycles) < 1):
            raise ValueError("objective 'energy' needs cycles = M >= 1")
        if int(self.segments) < 1 or int(self.samples) < 1:
            raise ValueError("segments and samples must be >= 1")
        if self.terminal not in ("hard", "soft"):
            raise ValueError(f"terminal must be 'hard' or 'soft', got {self.terminal!r}")
        if self.terminal == "soft" and not (self.cycles_max and self.cycles_max > 0):
            raise ValueError("terminal 'soft' needs cycles_max > 0")
        if self.torque_max is not None and not (self.torque_max > 0 and math.isfinite(self.torque_max)):
            raise ValueError(f"torque_max must be a positive number, got {self.torque_max!r}")


def _floats(text: str, what: str, counts: tuple) -> list[float]:
    parts = [s for s in text.replace(" ", "").split(",") if s]
    if len(parts) not in counts:
        raise ValueError(f"{what} must be {' or '.join(str(c) for c in counts)} comma-separated numbers, got {text!r}")
    try:
        return [float(s) for s in parts]
    except ValueError:
        raise ValueError(f"{what}: bad number in {text!r}") from None


def parse_target(text: str) -> Target:
    """``'X,Y'`` or ``'X,Y,PHI'`` -> :class:`Target`."""
    return Target(*_floats(text, "--target", (2, 3)))


def parse_obstacle(text: str) -> Obstacle:
    """``'X,Y,R'`` -> :class:`Obstacle`."""
    return Obstacle(*_floats(text, "--obstacle", (3,)))
