"""The internal swimmer's DEFAULT optimal-control problem is the physical one (issue #8).

``GaitOCP('internal', ...).solve()`` without a method, and ``swimoc optimize internal --objective
turn|thrust``, solve ``|tau~| <= tau_max``, ``|alpha| <= alpha_max`` and periodicity and nothing else, in
the angle formulation (alpha driven through its rate, piecewise constant on pieces of free duration; the
joint torque computed and bounded); the torque-rate limit stays an explicit actuator option.

Checked on tiny resolutions (4 modes, 4 pieces): the optimum holds the torque bound on the
re-simulated gait (sampled densely, and right after every switch of the rate), it reports its
stability under the ideal servo and under the open-loop joint torque, it converges across two meshes,
and it is the same with one thread.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from swimoc import Params
from swimoc.ocp import GaitOCP, TorqueRate
from swimoc.ocp.options import DirectCollocation, PhaseCollocation
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]
MODES = 4


def _problem(objective="turn"):
    p = Params.paper(0.2, 0.7)
    return GaitOCP("internal", p, objective, tau_max=reference_torque("internal", p), nodes=MODES)


#: The default method on a tiny resolution (4 pieces, the one-stroke starts), without the continuation over
#: the pieces (tests/test_ocp_continuation.py).
TINY = {"strokes": 1, "keep": 1, "pieces": 4, "per_phase": 3, "screen_per_phase": 2, "screen_modes": MODES,
        "max_refinements": 0, "max_pieces": None}


def _tiny(problem, per_phase=3):
    """The default method on a tiny resolution (4 pieces, ``per_phase`` intervals each)."""
    return replace(problem.physical_method(), **{**TINY, "per_phase": per_phase})


@pytest.fixture(scope="module")
def tiny_turn():
    pr = _problem()
    return pr.solve(_tiny(pr))


def test_default_internal_problem_is_physical():
    """No method: the angle formulation of the physical problem (no rate limit); the rate limit only when
    asked for, and then stated."""
    for objective in ("turn", "thrust"):
        pr = _problem(objective)
        assert pr.physical_default and pr.torque_rate is None
        m = pr.physical_method()
        assert isinstance(m, PhaseCollocation) and m.formulation == "angle" and m.pieces >= 8
    import argparse

    from swimoc.products.ocp_cli import _build, add_optimize_parser

    parser = argparse.ArgumentParser()
    add_optimize_parser(parser.add_subparsers(dest="command", required=True))
    for objective in ("turn", "thrust"):
        problem, method = _build(parser.parse_args(["optimize", "internal", "--objective", objective]))
        assert isinstance(method, PhaseCollocation) and method.formulation == "angle"
        assert problem.torque_rate is None
    problem, method = _build(parser.parse_args(["optimize", "internal", "--ramp", "0.05"]))
    assert isinstance(method, DirectCollocation) and problem.torque_rate == TorqueRate(ramp=0.05)


def test_default_optimum_holds_the_bound_and_reports_both_stabilities(tiny_turn):
    res = tiny_turn
    assert res.success, (res.return_status, res.message)
    pr, rs = res.problem, res.resimulated
    assert "no torque-rate limit" in res.problem_solved and "joint angle driven through its rate" in res.problem_solved
    assert "4 pieces of free duration" in res.problem_solved
    # not continued over the pieces: the restricted control space is said in the warnings too
    assert any("restricted control space" in w and "max_pieces" in w for w in res.warnings)
    # the joint torque of the re-simulated gait (dense samples and right after every rate switch)
    assert rs["bound_excess"] <= 1e-3 and rs["torque_peak"] <= pr.tau_max * (1 + 1e-3)
    assert rs["angle_peak"] <= pr.alpha_limit * (1 + 1e-3)
    assert rs["objective_error"] < 5e-3
    assert res.dphi > 0 and res.ratio_vs_baseline > 1.2
    # realisation: servo on alpha; ideal-servo multipliers (stable: alpha prescribed) and open loop
    assert res.stable is True and "servo" in res.realisation
    ol = res.open_loop
    assert ol is not None and ol["stable"] in (True, False) and ol["leading"] > 0
    assert ol["stable"] == (ol["leading"] < 1.0)
    assert ("UNSTABLE" if not ol["stable"] else "stable") in res.realisation.split("open-loop")[1]
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert d["open_loop_stability"]["stable"] == ol["stable"] and d["formulation"] == "angle"


def test_default_optimum_converges_across_two_meshes(tiny_turn):
    """Two meshes of the same pieces and modes (screening, then 1.5x the intervals per phase): the
    discretisation error (the NLP's objective against the exact objective of its control by shooting)
    shrinks on the finer one, to below the 0.5 % re-simulation tolerance; the convergence table lists both."""
    rows = [r for r in tiny_turn.convergence if r.regularisation == "none"]
    assert len(rows) >= 2 and rows[0].modes == rows[1].modes == MODES and rows[1].per_phase > rows[0].per_phase
    screen = [c for c in tiny_turn.starts if c.level == "screen" and c.success]
    fine = [c for c in tiny_turn.starts if c.level == "fine" and c.success]
    assert screen and fine
    err = lambda c: abs(c.objective - c.exact_objective) / abs(c.exact_objective)  # noqa: E731
    assert min(err(c) for c in fine) < min(err(c) for c in screen)
    assert tiny_turn.resimulated["objective_error"] < 5e-3


_CHILD = """
import json
from dataclasses import replace
from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.registry import reference_torque
p = Params.paper(0.2, 0.7)
pr = GaitOCP("internal", p, "turn", tau_max=reference_torque("internal", p), nodes={modes})
res = pr.solve(replace(pr.physical_method(), **{tiny!r}))
print(json.dumps({{"objective": res.objective_value, "success": res.success}}))
"""


def test_same_optimum_with_one_thread(tiny_turn):
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + [v for v in [env.get("PYTHONPATH")] if v])
    out = subprocess.run([sys.executable, "-c", _CHILD.format(modes=MODES, tiny=TINY)], env=env, capture_output=True,
                         text=True, timeout=300, check=True).stdout
    d = json.loads(out.strip().splitlines()[-1])
    assert d["success"] and tiny_turn.success
    assert d["objective"] == pytest.approx(tiny_turn.objective_value, rel=1e-4)
    assert np.isfinite(d["objective"])
