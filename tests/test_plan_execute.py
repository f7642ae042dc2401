"""Full-model execution of schedules, cargo noise (Euler-Maruyama), closed loop, CLI (swimoc.planning)."""

import json
import math

import numpy as np
import pytest

from swimoc import InternalSwimmer, Params, simulate
from swimoc.cli import main
from swimoc.planning import InternalSineFamily, Run, orbit_cycle_map, plan
from swimoc.planning.closed_loop import head_of, receding_horizon, tail_of
from swimoc.planning.execute import Noise, ScheduleState, run_schedule

P = Params.paper(0.2, 0.7)
FAM = InternalSineFamily()


@pytest.fixture(scope="module")
def cmap():
    return orbit_cycle_map(P, "internal", sizes=(5, 7), check_points=0)


def _run(p, n):
    return Run(tuple(p), n, FAM.spec(p))


def test_chunked_playback_equals_one_time_stepper_run():
    g = [0.7, -0.5]
    state = ScheduleState(c=None, pose=np.zeros(3))
    out = run_schedule("internal", P, [_run(g, 37)], state, steps_per_period=16)  # chunks 32 + 4 + 1
    sim = simulate(InternalSwimmer(P, "angle"), FAM.gait(g), periods=37, steps_per_period=16)
    tr = sim.trajectory
    np.testing.assert_allclose(out["cycle_poses"][-1], [tr["Qx"][-1], tr["Qy"][-1], tr.outputs["phi"][-1]],
                               rtol=0, atol=1e-11)
    assert out["cycle_poses"].shape == (38, 3)


def test_euler_maruyama_noise_statistics_and_seeds():
    g, n, seeds = [0.5, 0.0], 4, 300  # straight gait: dphi = 0 exactly by symmetry
    model_free = ScheduleState(c=None, pose=np.zeros(3))
    det = run_schedule("internal", P, [_run(g, n)], model_free, steps_per_period=8)["cycle_poses"][-1]
    ends = []
    for s in range(seeds):
        st = ScheduleState(c=None, pose=np.zeros(3), rng=np.random.default_rng(s))
        ends.append(run_schedule("internal", P, [_run(g, n)], st, Noise(D_r=2e-3), steps_per_period=8)
                    ["cycle_poses"][-1])
    ends = np.array(ends)
    var = np.var(ends[:, 2] - det[2], ddof=1)
    assert var == pytest.approx(2 * 2e-3 * n, rel=0.25)  # 4 sigma of the variance estimate is ~0.33
    ends_t = []
    for s in range(seeds):
        st = ScheduleState(c=None, pose=np.zeros(3), rng=np.random.default_rng(s))
        ends_t.append(run_schedule("internal", P, [_run(g, n)], st, Noise(D_t=1e-3), steps_per_period=8)
                      ["cycle_poses"][-1])
    d = np.array(ends_t)[:, :2] - det[:2]
    assert np.var(d[:, 0], ddof=1) == pytest.approx(2e-3 * n, rel=0.25)
    assert np.var(d[:, 1], ddof=1) == pytest.approx(2e-3 * n, rel=0.25)
    # reproducible per seed
    a = run_schedule("internal", P, [_run(g, 2)], ScheduleState(None, np.zeros(3), np.random.default_rng(7)),
                     Noise(1e-3, 1e-4), steps_per_period=8)["cycle_poses"]
    b = run_schedule("internal", P, [_run(g, 2)], ScheduleState(None, np.zeros(3), np.random.default_rng(7)),
                     Noise(1e-3, 1e-4), steps_per_period=8)["cycle_poses"]
    np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="D_r"):
        Noise(D_r=-1.0)


def test_plan_validated_by_the_full_model_with_transients(cmap):
    pl = plan("internal", P, (-0.5, 0.0, 0.03), cycle_map=cmap)
    assert pl.success and "transients included" in pl.message
    ex = pl.simulate()
    L = pl.path_length()
    # full model, continuous actuation: within 2 % of the path length and 0.05 rad (issue #13), in fact far better
    assert ex.pose_error["position"] < 0.02 * L and ex.pose_error["heading"] < 0.05
    assert ex.pose_error["position"] < 2e-3 and ex.pose_error["heading"] < 2e-3
    assert ex.max_deviation < 5e-3
    rep = ex.reproduction
    # re-simulated cycle by cycle from its own SPECs: periodic orbits alone miss by the transient error ...
    assert rep["transient_error"]["heading"] > 5e-3
    # ... which the measured gait-change offsets account for
    assert rep["residual_with_transients"]["position"] < 0.05 * rep["transient_error"]["position"]
    assert rep["residual_with_transients"]["heading"] < 0.05 * rep["transient_error"]["heading"]
    assert ex.torque_peak <= pl.torque_max * 1.02


def test_schedule_slicing():
    runs = [_run([0.5, 0.0], 5), _run([0.6, 0.1], 7)]
    assert [r.cycles for r in head_of(runs, 8)] == [5, 3]
    assert [r.cycles for r in tail_of(runs, 8)] == [4]
    assert sum(r.cycles for r in head_of(runs, 8) + tail_of(runs, 8)) == 12


def test_closed_loop_mechanics(cmap):
    pl = plan("internal", P, (-0.12, 0.0), cycle_map=cmap, transients=0)
    assert pl.success and pl.cycles < 120
    # without noise, re-planning every k cycles from the exact state follows the plan to the target
    quiet = receding_horizon(pl, Noise(), k=25, seed=0, steps_per_period=16)
    assert quiet.replans >= 2 and quiet.failed_replans == 0
    assert quiet.pose_error["position"] < 5e-3
    # under noise: seeded and reproducible, and every executed cycle accounted for
    a = receding_horizon(pl, Noise(D_r=1.5e-4, D_t=8e-6), k=25, seed=3, steps_per_period=16)
    b = receding_horizon(pl, Noise(D_r=1.5e-4, D_t=8e-6), k=25, seed=3, steps_per_period=16)
    np.testing.assert_array_equal(a.final_pose, b.final_pose)
    assert sum(r["cycles"] for r in a.executed) == a.cycles
    assert a.success == (a.pose_error["position"] <= 0.05)


def test_cli_plan_json_and_errors(capsys):
    rc = main(["plan", "external", "--target", "0.4,0.2", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    for key in ("success", "cycles", "schedule", "predicted_pose", "simulated_pose", "pose_error",
                "min_obstacle_clearance", "wall_s", "closed_loop"):
        assert key in out
    assert out["success"] and out["schedule"][0]["cycles"] > 0 and "gait" in out["schedule"][0]
    assert out["pose_error"]["position"] < 0.02 * out["path_length"]
    assert main(["plan", "internal", "--target", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--target" in err[0]
    assert main(["plan", "internal", "--target=-0.2,0", "--closed-loop", "0"]) == 2
    assert "--closed-loop" in capsys.readouterr().err


def test_run_schedule_reports_and_warns_on_time_step_error():
    """The stepper's error estimate reaches the schedule: too few steps per period warn (naming the option),
    and at 16 steps the estimate bounds the actual error of the cycle-start poses against 64 steps."""
    import warnings

    from swimoc.planning.execute import TIME_STEP_WARN, ScheduleState, run_schedule

    def play(steps):
        st = ScheduleState(c=None, pose=np.zeros(3), rng=None)
        return run_schedule("internal", Params.paper(0.2, 0.7), [Run((), 2, "sine:amplitude=0.8")], st, steps_per_period=steps)

    with pytest.warns(RuntimeWarning, match="steps_per_period=4"):
        coarse = play(4)
    assert coarse["time_step_error"] > TIME_STEP_WARN
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        mid = play(16)
    fine = play(64)
    last = [np.diff(r["cycle_poses"][-2:], axis=0)[0] for r in (mid, fine)]  # the last cycle's rigid motion
    actual = np.linalg.norm(last[0] - last[1]) / np.linalg.norm(last[1][:2])
    assert 0.0 < mid["time_step_error"] < TIME_STEP_WARN
    assert actual <= mid["time_step_error"]
