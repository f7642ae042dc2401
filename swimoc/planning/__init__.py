"""Motion planning: steer a swimmer to a target pose by sequencing gait cycles (open and closed loop).

* :mod:`~swimoc.planning.family` -- gait families (parameters -> gait, SPEC);
* :mod:`~swimoc.planning.cyclemap` -- per-cycle rigid motion as a smooth CasADi map, with measured error;
* :mod:`~swimoc.planning.motion` -- closed-form composition of repeated cycles;
* :mod:`~swimoc.planning.problem` -- targets, obstacles, options;
* :mod:`~swimoc.planning.nlp`, :mod:`~swimoc.planning.guess`, :mod:`~swimoc.planning.plan` -- the planner;
* :mod:`~swimoc.planning.execute` -- full-model simulation of a schedule (with Brownian noise);
* :mod:`~swimoc.planning.closed_loop` -- receding-horizon control under noise.
"""

from swimoc.planning.cyclemap import CycleMap, atlas_cycle_map, first_order_cycle_map, orbit_cycle_map
from swimoc.planning.family import ExternalSineFamily, InternalSineFamily, family_for
from swimoc.planning.plan import Plan, Run, default_cycle_map, default_torque_bound, plan
from swimoc.planning.problem import Obstacle, PlanOptions, Target

__all__ = ["plan", "Plan", "Run", "PlanOptions", "Target", "Obstacle", "CycleMap", "orbit_cycle_map",
           "first_order_cycle_map", "atlas_cycle_map", "InternalSineFamily", "ExternalSineFamily", "family_for",
           "default_cycle_map", "default_torque_bound"]
