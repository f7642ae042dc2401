"""The long-budget step of problems/plan_reachability.py: policy truncation and the joining of partial runs."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from swimoc.planning.execute import Noise
from swimoc.planning.reachability import Controls, ReachOptions, solve_reachability

ROOT = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location("swimoc_plan_reachability_script",
                                                  ROOT / "problems" / "plan_reachability.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


CTL = Controls(("fwd", "ccw", "idle"), np.array([[-0.02, 0.0], [-0.015, 0.002], [0.0, 0.0]]), np.array([0.0, 0.03, 0.0]))
NOISE = Noise(D_r=2e-4, D_t=2e-5)


def test_truncated_policy_is_the_policy_solved_at_the_shorter_budget():
    # The DP policy with s steps left does not depend on the total budget: the first steps of a
    # long solve must be (bit for bit) the policy of a solve at the short budget, and so its values.
    mod = _script()
    o = ReachOptions(tol=0.05, budget=40, step=4, h=0.05, radius=0.8, keep_policy=True, record=(20,))
    long = solve_reachability(CTL, NOISE, o)
    short = solve_reachability(CTL, NOISE, ReachOptions(tol=0.05, budget=20, step=4, h=0.05, radius=0.8,
                                                        keep_policy=True))
    t = mod._truncate(long, 20)
    assert t.options.budget == 20 and t.options.steps == 5 and t.policy.shape == short.policy.shape
    assert np.array_equal(t.policy, short.policy)
    assert np.allclose(long.values[0], short.values[-1], atol=0, rtol=0)
    r = np.array([-0.3, 0.05])
    assert t.action(r, 5) == short.action(r, 5)
    with pytest.raises(ValueError, match="multiple of the DP step"):
        mod._truncate(long, 22)


def test_long_result_joins_parts_and_labels_partial_runs():
    mod = _script()

    def run(seed, ok, cycles, err):
        return {"seed": seed, "success": ok, "cycles": cycles, "pose_error": {"position": err}, "wall_s": 2.0}

    parts = [{"full_model": {"runs": [run(0, True, 100, 0.04), run(2, False, 500, 0.3)], "wall_s": 10.0}},
             {"full_model": {"runs": [run(1, True, 300, 0.045), run(3, True, 200, 0.01), run(5, True, 400, 0.02)],
                             "wall_s": 12.0}}]
    out = mod.long_result(parts, seeds=8)
    assert [r["seed"] for r in out["runs"]] == [0, 1, 2, 3, 5]
    assert (out["successes"], out["finished"], out["complete"]) == (4, 5, False)
    assert out["success_rate"] == pytest.approx(0.8)
    assert out["arrival_cycles_median"] == 250.0 and out["arrival_cycles_max"] == 400
    assert out["failed_cycles"] == [500] and out["position_error_median"] == pytest.approx(0.04)
    assert out["wall_s_parts"] == [10.0, 12.0] and out["wall_s_cpu_total"] == pytest.approx(10.0)
    with pytest.raises(ValueError, match="part"):
        mod._part("2/2")
