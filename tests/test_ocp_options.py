"""Validation of the optimal-control problem and method records (no solves)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swimoc import Params
from swimoc.ocp import DEFAULT_ALPHA_MAX, DirectCollocation, GaitOCP, IpoptOptions, TorqueRate
from swimoc.ocp.starts import square_torque, upward_zero

P = Params.paper(0.15, 0.4)


def test_problem_is_frozen_and_hashable():
    ocp = GaitOCP("external", P, "thrust", tau_max=2.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        ocp.tau_max = 3.0
    assert hash(ocp) == hash(GaitOCP("external", P, "thrust", tau_max=2.0))
    # the default problem is the physical one: no torque-rate limit
    assert ocp.torque_rate is None and ocp.rate_limit.rate_max(2.0) is None
    assert GaitOCP("external", P, "thrust", tau_max=2.0, torque_rate=TorqueRate()).rate_limit.rate_max(2.0) \
        == pytest.approx(2 * 2.0 / 0.05)
    assert GaitOCP("internal", P, "turn", tau_max=1.0).alpha_limit == DEFAULT_ALPHA_MAX < math.pi / 2


@pytest.mark.parametrize("kw", [
    {"swimmer": "external", "objective": "turn"},
    {"swimmer": "internal", "objective": "lateral"},
    {"swimmer": "other", "objective": "thrust"},
    {"swimmer": "external", "objective": "thrust", "tau_max": 0.0},
    {"swimmer": "external", "objective": "thrust", "tau_max": float("nan")},
    {"swimmer": "internal", "objective": "turn", "alpha_max": math.pi / 2},
    {"swimmer": "internal", "objective": "turn", "alpha_max": -0.1},
    {"swimmer": "external", "objective": "thrust", "alpha_max": 1.0},
    {"swimmer": "internal", "objective": "turn", "phi_max": 1.0},
    {"swimmer": "external", "objective": "thrust", "phi_max": 0.0},
    {"swimmer": "external", "objective": "thrust", "sense": 2},
    {"swimmer": "external", "objective": "thrust", "nodes": 1},
    {"swimmer": "external", "objective": "thrust", "min_thrust": 0.01},
    {"swimmer": "internal", "objective": "turn", "alpha_mean": 1.3},
])
def test_invalid_problems(kw):
    kw = {"params": P, "tau_max": 1.0, **kw}
    with pytest.raises(ValueError):
        GaitOCP(**kw)


def test_options_validation():
    with pytest.raises(ValueError):
        TorqueRate(ramp=0.0)
    with pytest.raises(ValueError):
        TorqueRate(ramp=1.5)
    with pytest.raises(ValueError):
        TorqueRate(penalty=-1.0)
    assert TorqueRate(ramp=None).rate_max(1.0) is None
    with pytest.raises(ValueError):
        DirectCollocation(intervals=1)
    with pytest.raises(ValueError):
        DirectCollocation(scheme="euler")
    with pytest.raises(ValueError):
        DirectCollocation(mesh=(0.0, 0.6, 0.5, 1.0))
    with pytest.raises(ValueError):
        IpoptOptions(print_level=13)
    m = DirectCollocation(mesh=(0.0, 0.2, 0.7, 1.0))
    assert m.intervals == 3 and np.allclose(m.grid, [0.0, 0.2, 0.7, 1.0])
    r = m.refined(2)
    assert r.intervals == 6 and np.allclose(r.grid, [0.0, 0.1, 0.2, 0.45, 0.7, 0.85, 1.0])
    assert DirectCollocation().refined(2).intervals == 80
    # a float torque_rate is a ramp
    assert GaitOCP("external", P, "thrust", tau_max=1.0, torque_rate=0.1).torque_rate.ramp == 0.1


def test_square_torque_start():
    g = square_torque(2.0, 2, 0.05)
    t = np.linspace(0, 1, 4001)
    v = g(t)
    assert np.max(np.abs(v)) == pytest.approx(2.0)
    assert abs(g.mean()) < 1e-12
    assert v[0] == 0.0 and g(1e-3) > 0  # rising through zero at t = 0
    assert np.max(np.abs(g(t, 1))) <= 2 * 2.0 / 0.05 * (1 + 1e-9)
    skew = square_torque(2.0, 1, 0.05, duty=0.7)
    assert abs(skew.mean()) < 1e-12
    assert upward_zero(t, np.sin(2 * np.pi * (t - 0.3))) == pytest.approx(0.3, abs=1e-3)
