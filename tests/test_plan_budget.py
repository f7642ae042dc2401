"""The steering budget (swimoc.planning.budget): closed forms and the joint-angle-jump artefact."""

import math

import numpy as np
import pytest

from swimoc.params import Params
from swimoc.planning.budget import alpha_jump_artefact, noise_budget
from swimoc.planning.execute import Noise
from swimoc.planning.library import GaitLibrary


def test_noise_budget_closed_forms():
    v, u = 2e-3, 5e-4
    lib = GaitLibrary(swimmer="internal", names=("s", "l", "r"), specs=("a", "b", "c"),
                      dQ=np.array([[-v, 0.0], [-v * math.cos(0.1), v * math.sin(0.1)], [-v, 0.0]]),
                      dphi=np.array([0.0, u, -u]), torque=np.zeros(3), cruise=0, torque_max=1.0)
    noise = Noise(D_r=1e-4, D_t=1e-5)
    b = noise_budget(lib, noise, distance=2.0, final=0.3)
    n = 2.0 / v  # 1000 cycles
    assert b["travel_cycles"] == pytest.approx(1000.0)
    assert b["heading_control_cycles"] == pytest.approx(2e-4 / 2.5e-7)           # 800 cycles
    assert b["heading_std_travel"] == pytest.approx(math.sqrt(0.2))
    assert b["lateral_std_heading"] == pytest.approx(v * math.sqrt(2e-4 * n**3 / 3))
    assert b["final_lateral_std"] == pytest.approx(math.sqrt(2e-5 * 150.0))
    assert b["cone"] == pytest.approx(0.05)  # directions 0 and 0.1 rad: half-width 0.05
    assert b["cone_lateral_final"] == pytest.approx(v * math.sin(0.05) * 150.0)


def test_alpha_jump_credits_a_turn_a_smooth_ramp_does_not():
    P = Params.paper(0.2, 0.7)
    # no offset: jump and ramp are the same gait, no direction change
    z = alpha_jump_artefact(P, offset=0.0, cycles=8, steps_per_period=16)
    assert abs(z["direction_change_jump_deg"]) < 0.05 and abs(z["direction_change_ramp_deg"]) < 0.05
    a = alpha_jump_artefact(P, offset=0.4, cycles=8, steps_per_period=16)
    # the jump rotates the tail with no counter-rotation of the cargo: a ~16 deg new direction;
    # with alpha continuous the cargo counter-rotates during the ramp and the direction barely moves
    assert abs(a["direction_change_jump_deg"]) > 10.0
    assert abs(a["direction_change_ramp_deg"]) < 0.3 * abs(a["direction_change_jump_deg"])
    assert a["heading_change_during_ramp"] < -0.1
