"""The internal swimmer's physical OCP (phase transcription) and the stability of its orbits.

* the **angle formulation** (joint angle driven through its rate, joint torque
  computed and bounded; a servo realises it) converges, holds the torque and
  angle bounds on the re-simulated orbit, and reports the Floquet multipliers
  of the servo loop (stable by construction: alpha is prescribed);
* the periodic shooting that validates both formulations against the
  independent collocation orbit solver (its own Floquet analysis): under an
  open-loop joint torque the orbit is UNSTABLE (the mean joint angle drifts,
  issue #8), under a prescribed angle the tail relaxes.

rho = 0.2, eps = 0.7, tau_bound = the peak joint torque of
alpha = 0.3 + 0.8 sin(2 pi t).  Tiny resolutions (3 modes, one stroke family,
3 intervals per phase) keep the module short.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from swimoc import InternalSwimmer, Params, periodic_orbit
from swimoc.gaits import PeriodicSpline, PiecewiseConstant
from swimoc.ocp import GaitOCP
from swimoc.ocp.options import PhaseCollocation
from swimoc.ocp.shooting import Shooting
from swimoc.registry import reference_torque

TINY = PhaseCollocation(strokes=1, per_phase=3, screen_per_phase=2, screen_modes=3, keep=1, transitions=False,
                        max_refinements=0, formulation="angle")


@pytest.fixture(scope="module")
def params():
    return Params.paper(0.2, 0.7)


@pytest.fixture(scope="module")
def angle_turn(params):
    pr = GaitOCP("internal", params, "turn", tau_max=reference_torque("internal", params), nodes=3)
    return pr.solve(TINY)


def test_angle_formulation_converges_holds_bounds_and_is_stable(angle_turn):
    res = angle_turn
    assert res.success, (res.return_status, res.message)
    assert res.formulation == "angle" and res.dphi > 0
    rs, pr = res.resimulated, res.problem
    # the joint torque is computed (not the control): its bound is checked on the re-simulated orbit
    assert rs["torque_peak"] <= pr.tau_max * (1 + 1e-3) and rs["bound_excess"] <= 1e-3
    assert rs["angle_peak"] <= pr.alpha_limit * (1 + 1e-3)
    assert rs["objective_error"] < 5e-3
    assert res.ratio_vs_baseline > 1.2  # beats the best offset sinusoid within the same bounds
    # servo-realised: alpha is prescribed (named, multiplier 1 by construction), the rest relaxes
    assert res.stable is True and len(res.floquet_multipliers) == rs["modes"]  # the tail modes
    assert np.all(np.abs(res.floquet_multipliers) < 1)
    assert rs["neutral_multipliers"]["joint angle alpha (prescribed by the servo)"] == pytest.approx(1.0)
    assert "servo" in res.realisation and "stable" in res.realisation
    assert "joint angle driven through its rate" in res.problem_solved
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert d["stable"] is True and d["formulation"] == "angle" and len(d["floquet_multipliers"]) == rs["modes"]


def _triangle(a0=-0.9, a1=0.9, t1=0.3):
    return np.array([0.0, t1, 1.0]), np.array([(a1 - a0) / t1, (a0 - a1) / (1 - t1)]), a0


def test_servo_loop_against_the_collocation_orbit(params):
    """Shooting under a prescribed triangle alpha(t) (the angle formulation's validation) against the
    collocation orbit solver: same rotation, and both say the servo loop relaxes (stable by construction)."""
    pr = GaitOCP("internal", params, "turn", tau_max=0.3, nodes=4)
    edges, rates, a0 = _triangle()
    orb = Shooting(pr, "angle", 4, {"alpha": 1.0}, 1.0).orbit(edges, rates, {"alpha": a0})
    assert orb.periodicity_residual < 1e-9 and orb.stable
    assert orb.neutral == {"joint angle alpha (prescribed by the servo)": pytest.approx(1.0)}
    g = PeriodicSpline(edges[:-1], np.array([a0, a0 + rates[0] * edges[1]]), degree=1)
    ref = periodic_orbit(InternalSwimmer(params, "angle", 4), g, method="collocation", intervals=400)
    assert orb.dphi == pytest.approx(ref.dphi, rel=1e-2)
    assert np.max(np.abs(orb.floquet_multipliers)) < 1e-6
    assert np.max(np.abs(ref.floquet_multipliers)) < 1e-6


def test_open_loop_joint_torque_is_unstable_and_says_so(params):
    """Shooting under a piecewise-constant joint torque: its leading Floquet multiplier agrees with the
    collocation solver's Floquet analysis, and exceeds 1 (the mean joint angle drifts open loop)."""
    pr = GaitOCP("internal", params, "turn", tau_max=0.3, nodes=4)
    edges, torque = np.array([0.0, 0.4, 1.0]), np.array([0.3, -0.2])
    orb = Shooting(pr, "torque", 4, {"alpha": 1.0}, 1.0).orbit(edges, torque, {})
    ref = periodic_orbit(InternalSwimmer(params, "torque", 4), PiecewiseConstant(edges, torque),
                         method="collocation", intervals=400)
    lead, lead_ref = np.max(np.abs(orb.floquet_multipliers)), np.max(np.abs(ref.floquet_multipliers))
    assert lead == pytest.approx(lead_ref, rel=1e-3)
    assert lead > 1.0 and orb.stable is False
    assert orb.dphi == pytest.approx(ref.dphi, rel=1e-2)


def test_rate_box_is_inactive_and_warns_when_reached(angle_turn, params, monkeypatch):
    """The NLP boxes the joint-angle rate (RATE_CAP x the best sinusoid's peak rate), a bound the physical
    problem does not have: the default optimum stays inside it and says nothing; one that reaches it says so."""
    from swimoc.ocp import phase_nlp

    assert not any("joint-angle rate reached" in w for w in angle_turn.warnings)
    scale = angle_turn.starts[0].nlp.scales.c  # the best sinusoid's peak rate (every level shares the scales)
    assert np.max(np.abs(angle_turn.tau_knots)) < 0.25 * phase_nlp.RATE_CAP * scale  # the rates: far inside
    monkeypatch.setattr(phase_nlp, "RATE_CAP", 0.6)  # below the sinusoid's own peak rate: must bind
    pr = GaitOCP("internal", params, "turn", tau_max=reference_torque("internal", params), nodes=3)
    res = pr.solve(TINY)
    msgs = [w for w in res.warnings if "joint-angle rate reached the NLP's box" in w]
    assert len(msgs) == 1 and "0.6 x the best sinusoid's peak rate" in msgs[0]
