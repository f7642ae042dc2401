"""Periodic optimal control of the internally actuated swimmer (swimoc.ocp).

rho = 0.2, eps = 0.7 (the paper's Figs. 5-6); the joint-torque bound is the
peak joint torque of alpha = 0.3 + 0.8 sin(2 pi t).  Small meshes (6 modes,
K = 30) keep the module around twenty seconds.
"""

from __future__ import annotations

import numpy as np
import pytest

from swimoc import InternalSwimmer, Params, Sinusoid, periodic_orbit
from swimoc.ocp import DirectCollocation, GaitOCP, TorqueRate

NODES = 6


@pytest.fixture(scope="module")
def params():
    return Params.paper(0.2, 0.7)


@pytest.fixture(scope="module")
def tau_max(params):
    return periodic_orbit(InternalSwimmer(params, "angle"), Sinusoid(0.8, 0.3)).torque_max


@pytest.fixture(scope="module")
def turn(params, tau_max):
    return GaitOCP("internal", params, "turn", tau_max=tau_max, nodes=NODES, torque_rate=TorqueRate()).solve(DirectCollocation(intervals=30))


def test_turn_beats_offset_sinusoid(turn, tau_max):
    res = turn
    assert res.success, res.message
    assert res.dphi > 0  # counter-clockwise (default sense)
    assert res.baseline.family == "offset-sine-angle"
    assert res.baseline.dphi > 0 and res.baseline.parameters["offset"] < 0  # paper: alpha* < 0 turns CCW
    assert res.ratio_vs_baseline > 1.2
    assert res.torque_max <= tau_max * (1 + 1e-6)
    # |alpha| <= alpha_max < pi/2 on the whole grid
    _, alpha = res.sample("alpha")
    assert np.max(np.abs(alpha)) <= res.problem.alpha_limit + 1e-6 < np.pi / 2


def test_turn_resimulation(turn):
    res = turn
    rs = res.resimulated
    assert rs["ok"] and rs["dphi_error"] < 0.01
    # the angle-drive re-simulation on the realised alpha(t) agrees too
    assert rs["angle"]["dphi_error"] < 0.01
    # first-order theory: reported, same sign (its size is off at eps = 0.7: second-order turning)
    fo = res.first_order
    assert fo["dphi"] > 0 and "realised" in fo
    assert fo["ratio_to_resimulated"] == pytest.approx(fo["objective"] / rs["objective"])


def test_turn_clockwise_sense(params, tau_max):
    res = GaitOCP("internal", params, "turn", tau_max=tau_max, nodes=4, sense=-1, torque_rate=TorqueRate()).solve(
        DirectCollocation(intervals=20), start="sine")
    assert res.success, res.message
    assert res.dphi < 0 and res.objective_value == pytest.approx(-res.dphi)


def test_internal_thrust_frame_and_gait(params, tau_max):
    ocp = GaitOCP("internal", params, "thrust", tau_max=tau_max, nodes=4, torque_rate=TorqueRate())
    res = ocp.solve(DirectCollocation(intervals=20), start="square1")
    assert res.success, res.message
    assert res.dQ[0] < 0 and res.objective_value == pytest.approx(-res.dQ[0])
    t, phi = res.sample("phi")
    assert abs(np.trapezoid(phi, t)) < 1e-3  # frame: cycle-mean phi = 0
    assert res.ratio_vs_baseline > 1.2
    assert res.resimulated["objective_error"] < 0.01
    # the optimal joint torque re-fed into the torque-driven orbit (warm-started) reproduces dQ
    orbit = res.resimulated["orbit"]
    assert orbit.model["drive"] == "torque"
    assert 0.9 < res.first_order["ratio_to_resimulated"] < 1.1


def test_turn_gait_refed_into_periodic_orbit(turn, params):
    """The optimal joint torque (exact piecewise-linear spline) fed to the torque-driven orbit solver, cold start."""
    orbit = periodic_orbit(InternalSwimmer(params, "torque", NODES), turn.gait, intervals=60)
    assert orbit.dphi == pytest.approx(turn.dphi, rel=0.01)
    assert np.max(np.abs(orbit.sample("alpha"))) < np.pi / 2
