"""Objectives of the gait OCP, written once over values that numpy and CasADi both accept.

An :class:`Objective` maps the cycle quantities ``CycleValues(dQ, dphi,
energy)`` of a periodic orbit, in the problem's frame (mean beat axis ``e_a``,
see :mod:`swimoc.ocp.problem`), to a number.  The same object evaluates a
re-simulated orbit (floats) and builds the NLP's objective (CasADi
expressions): the code is written with ``+ - * /`` only.

Registered in :data:`swimoc.registry.objectives` when the registry exists
(otherwise in the module-level :data:`OBJECTIVES_BY_NAME`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

__all__ = ["CycleValues", "Objective", "OBJECTIVES_BY_NAME", "get_objective", "THRUST", "LATERAL", "TURN",
           "EFFICIENCY"]


@dataclass(frozen=True)
class CycleValues:
    """Cycle quantities of one periodic orbit (floats or CasADi expressions).

    Attributes
    ----------
    dQx, dQy : displacement per cycle in the problem frame
    dphi : net rotation per cycle
    energy : actuation work per cycle ``int tau~ * rate dt``
    axis : (float, float)
        Unit mean beat axis ``e_a`` (head-first is ``-e_a``).
    sense : int
        +1 / -1 (lateral: towards ``+e_a^perp``; turn: counter-clockwise).
    """

    dQx: Any
    dQy: Any
    dphi: Any
    energy: Any
    axis: tuple[float, float] = (1.0, 0.0)
    sense: int = 1

    @property
    def thrust(self):
        """Head-first displacement ``-dQ . e_a``."""
        return -(self.axis[0] * self.dQx + self.axis[1] * self.dQy)

    @property
    def lateral(self):
        """``sense * dQ . e_a^perp``."""
        return self.sense * (-self.axis[1] * self.dQx + self.axis[0] * self.dQy)


@dataclass(frozen=True)
class Objective:
    """A named objective: ``value(CycleValues)`` (to be maximised).

    Attributes
    ----------
    name : str
    formula : callable
        ``CycleValues -> value`` with arithmetic only (numpy and CasADi).
    description : str
    scales_like_torque_squared : bool
        True if the objective scales as ``tau_bound**2`` at small torque
        (thrust, lateral, turn); efficiency tends to a constant.
    displacement : bool
        True if the objective is a displacement per cycle (thrust, lateral),
        so that the first-order theory's displacement bound applies to it.
    """

    name: str
    formula: Callable[[CycleValues], Any]
    description: str
    scales_like_torque_squared: bool = True
    displacement: bool = False

    def value(self, q: CycleValues):
        """The objective of the cycle ``q``."""
        return self.formula(q)

    @property
    def swimmers(self) -> tuple[str, ...]:
        """Swimmer families it makes sense for (read from :mod:`swimoc.registry`, the one vocabulary)."""
        from swimoc.registry import swimmer, swimmer_names

        return tuple(n for n in swimmer_names() if self.name in swimmer(n).objectives)


THRUST = Objective("thrust", lambda q: q.thrust,
                   "head-first displacement per cycle along the mean beat axis, -dQ . e_a", displacement=True)
LATERAL = Objective("lateral", lambda q: q.lateral,
                    "displacement per cycle perpendicular to the mean beat axis, sense * dQ . e_a^perp",
                    displacement=True)
TURN = Objective("turn", lambda q: q.sense * q.dphi, "net rotation of the cargo per cycle, sense*dphi")
EFFICIENCY = Objective("efficiency", lambda q: q.thrust / q.energy,
                       "thrust per unit actuation work (thrust / E), with a thrust floor",
                       scales_like_torque_squared=False)

#: Every objective by name (also in :data:`swimoc.registry.objectives` when present).
OBJECTIVES_BY_NAME = {o.name: o for o in (THRUST, LATERAL, TURN, EFFICIENCY)}


def _register() -> None:
    try:
        from swimoc import registry
    except ImportError:  # the registry lands separately; the module-level table serves meanwhile
        return
    reg = getattr(registry, "objectives", None)
    if reg is None:
        return
    for obj in OBJECTIVES_BY_NAME.values():
        try:
            if obj.name not in reg:
                reg.register(obj.name, obj)
        except (AttributeError, TypeError):
            return


def get_objective(name: str) -> Objective:
    """The :class:`Objective` called ``name`` (ValueError naming the choices otherwise)."""
    try:
        return OBJECTIVES_BY_NAME[name]
    except KeyError:
        raise ValueError(f"unknown objective {name!r}; choose one of {tuple(OBJECTIVES_BY_NAME)}") from None


_register()
