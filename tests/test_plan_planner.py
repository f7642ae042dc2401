"""The run-length planner on the cycle map (swimoc.planning.plan)."""

import math

import numpy as np
import pytest

from swimoc import InternalSwimmer, Params, periodic_orbit
from swimoc.gaits import parse_gait_spec
from swimoc.planning import Obstacle, orbit_cycle_map, plan
from swimoc.planning.problem import parse_obstacle, parse_target

P = Params.paper(0.2, 0.7)


@pytest.fixture(scope="module")
def cmap():
    return orbit_cycle_map(P, "internal", sizes=(5, 7), check_points=0)


def _compose(cmap, runs, deltas=None):
    """Cycle-by-cycle composition of the map's rigid motions (independent of the closed form).

    ``deltas``: the plan's gait-change offsets, applied at the start of each run.
    """
    x = np.zeros(3)
    for j, r in enumerate(runs):
        if deltas is not None:
            d = deltas[j]
            c, s = math.cos(x[2]), math.sin(x[2])
            x = x + np.array([c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]])
        v = cmap.evaluate(r.p)
        for _ in range(r.cycles):
            c, s = math.cos(x[2]), math.sin(x[2])
            x = x + np.array([c * v["dQx"] - s * v["dQy"], s * v["dQx"] + c * v["dQy"], v["dphi"]])
    return x


@pytest.mark.parametrize("target", [(-1.5, 0.4), (-2.0, -0.5, -0.3)])
def test_plan_reaches_target_on_the_map_with_integer_cycles(cmap, target):
    pl = plan("internal", P, target, cycle_map=cmap)
    assert pl.success, pl.message
    end = _compose(cmap, pl.runs, pl.transients)
    np.testing.assert_allclose(end[:2], target[:2], atol=1e-7)
    np.testing.assert_allclose(pl.predicted_pose, end, atol=1e-8)
    if len(target) == 3:
        assert abs(end[2] - target[2]) % (2 * math.pi) < 1e-7 or abs(end[2] - target[2]) % (2 * math.pi) > 2 * math.pi - 1e-7
    assert all(isinstance(r["cycles"], int) and r["cycles"] > 0 for r in pl.schedule)
    assert pl.cycles == sum(r["cycles"] for r in pl.schedule) == len(pl.predicted_path) - 1
    # the fewest-cycles plan is no longer than the Dubins-like guess it started from
    assert pl.cycles <= min(s["objective"] for s in pl.starts if s["status"] == "Solve_Succeeded") + len(pl.runs)


def test_torque_bound_holds_for_every_gait(cmap):
    pl = plan("internal", P, (-1.5, 0.6), cycle_map=cmap, transients=0)
    assert pl.success
    model = InternalSwimmer(P, "angle")
    ref = periodic_orbit(model, parse_gait_spec("sine:amplitude=0.8")).torque_max
    assert pl.torque_max == pytest.approx(ref, rel=1e-12)
    for r in pl.schedule:  # re-solved from the SPEC string alone
        tq = periodic_orbit(model, parse_gait_spec(r["gait"])).torque_max
        assert tq <= ref * (1 + 1e-2)  # within the map's torque error


def test_keep_out_disc_along_within_cycle_path(cmap):
    obs = Obstacle(-2.0, 0.05, 0.1)
    pl = plan("internal", P, (-4.0, 0.0), obstacles=[obs], cycle_map=cmap, transients=0)
    assert pl.success, pl.message
    free = plan("internal", P, (-4.0, 0.0), cycle_map=cmap, transients=0)
    X = free.predicted_path[:, :2]
    assert np.min(np.hypot(X[:, 0] - obs.x, X[:, 1] - obs.y)) < obs.radius + P.rho  # the disc is in the way
    assert pl.predicted_clearance() >= -1e-6
    # independent: every within-cycle cargo position (the orbit's path, rotated onto each cycle start) is outside
    model = InternalSwimmer(P, "angle")
    k = 0
    worst = np.inf
    for r in pl.runs:
        orb = periodic_orbit(model, cmap.family.gait(r.p))
        q = np.vstack([orb.trajectory["Qx"], orb.trajectory["Qy"]])
        for i in range(r.cycles):
            x, y, ph = pl.predicted_path[k + i]
            c, s = math.cos(ph), math.sin(ph)
            pts = np.array([x + c * q[0] - s * q[1], y + s * q[0] + c * q[1]])
            worst = min(worst, float(np.min(np.hypot(pts[0] - obs.x, pts[1] - obs.y))))
        k += r.cycles
    assert worst >= obs.radius + P.rho - 2e-3  # map error of the positions ~1e-3 L


def test_waypoint_and_energy_objective(cmap):
    pl = plan("internal", P, (-2.0, 0.0), waypoints=[(-1.0, 0.3)], cycle_map=cmap, transients=0)
    assert pl.success
    X = pl.predicted_path[:, :2]
    assert np.min(np.hypot(X[:, 0] + 1.0, X[:, 1] - 0.3)) < 2e-3  # passes through (a cycle start at it)
    fast = plan("internal", P, (-1.0, 0.2), cycle_map=cmap, transients=0)
    slow = plan("internal", P, (-1.0, 0.2), cycle_map=cmap, objective="energy", cycles=int(fast.cycles * 1.3),
                transients=0)
    assert slow.success and slow.cycles == int(fast.cycles * 1.3)
    np.testing.assert_allclose(slow.predicted_pose[:2], [-1.0, 0.2], atol=1e-7)
    work = lambda p: sum(r.cycles * cmap.evaluate(r.p)["work"] for r in p.runs)  # noqa: E731
    assert work(slow) < work(fast)


def test_bad_input_names_the_parameter(cmap):
    with pytest.raises(ValueError, match="--target"):
        parse_target("1,2,3,4")
    with pytest.raises(ValueError, match="radius"):
        parse_obstacle("1,2,-1")
    with pytest.raises(ValueError, match="torque_max"):
        plan("internal", P, (-1, 0), cycle_map=cmap, torque_max=1e-3)
    with pytest.raises(ValueError, match="swimmer"):
        plan("bogus", P, (-1, 0), cycle_map=cmap)
