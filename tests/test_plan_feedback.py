"""The pursuit feedback law on the cycle map (swimoc.planning.feedback) and gait libraries (small cases)."""

import math

import numpy as np
import pytest

from swimoc.planning.execute import Noise
from swimoc.planning.feedback import PursuitOptions, choose, pursuit
from swimoc.planning.library import REST_SPEC, GaitLibrary, library_from_gaits
from swimoc.planning.motion import repeat_pose_np
from swimoc.planning.problem import Target

V, U = 1e-3, 1e-3  # synthetic speed per cycle and turn per cycle


def _lib() -> GaitLibrary:
    """Forward is -x (as for the internal swimmer); 'ccw' turns by +U, 'cw' by -U per cycle."""
    dQ = np.array([[-V, 0.0], [-V, 0.0], [-V, 0.0]])
    return GaitLibrary(swimmer="internal", names=("straight", "ccw", "cw"), specs=("s", "l", "r"), dQ=dQ,
                       dphi=np.array([0.0, U, -U]), torque=np.zeros(3), cruise=0, torque_max=1.0)


def _map_plant(lib, log):
    """A noise-free plant that plays the library's own rigid motion (records the specs it is given)."""
    index = {s: i for i, s in enumerate(lib.specs)}

    def plant(spec, n, state):
        log.append((spec, n))
        if spec == REST_SPEC:
            poses = np.repeat(state.pose[None], n + 1, axis=0)
        else:
            i = index[spec]
            poses = np.vstack([state.pose[None], repeat_pose_np(state.pose, lib.dQ[i], lib.dphi[i], np.arange(1, n + 1))])
        state.pose = poses[-1].copy()
        return {"cycle_poses": poses, "samples": poses}

    return plant


def test_choose_turns_toward_a_side_target():
    # rotating the forward direction (-1, 0) by theta gives (-cos theta, -sin theta): a target at +y
    # needs theta < 0 (clockwise), one at -y counter-clockwise; straight ahead needs no turn
    lib, opts = _lib(), PursuitOptions()
    assert lib.names[choose(lib, (0.0, 0.0, 0.0), (-0.5, 0.05), 5, opts)[0]] == "cw"
    assert lib.names[choose(lib, (0.0, 0.0, 0.0), (-0.5, -0.05), 5, opts)[0]] == "ccw"
    g, miss = choose(lib, (0.0, 0.0, 0.0), (-0.5, 0.0), 5, opts)
    assert lib.names[g] == "straight" and miss < 1e-12
    # the same target seen from a swimmer turned by pi: mirror image, the other sense
    assert lib.names[choose(lib, (0.0, 0.0, math.pi), (0.5, -0.05), 5, opts)[0]] == "cw"


def test_pursuit_noise_free_stops_on_arrival():
    lib, log = _lib(), []
    tol = 0.05
    r = pursuit(lib, None, Target(-0.4, 0.03), Noise(), tol=tol, options=PursuitOptions(k=5, r_near=0.1),
                plant=_map_plant(lib, log))
    assert r.arrived and r.success
    # it stops at the first decision inside the disc: within tol, but not deeper than one near-zone step
    assert tol - V * 1.0001 < r.pose_error["position"] <= tol
    # a target at +y: the law turns clockwise first, and never needs to wait without noise
    assert log[0][0] == "r" and r.wait_cycles == 0
    assert sum(r.entry_cycles.values()) == r.cycles


def test_pursuit_waits_near_the_target_when_pointing_away():
    lib, log = _lib(), []
    # 0.1 L to the side and slightly behind: no turn of radius V/U = 1 L comes within 0.03
    r = pursuit(lib, None, Target(0.02, 0.1), Noise(), options=PursuitOptions(k=3, r_near=0.3, max_factor=0.5),
                plant=_map_plant(lib, log))
    assert log[0] == (REST_SPEC, 1) and r.wait_cycles > 0 and not r.arrived


@pytest.mark.parametrize("field,value", [("k", 0), ("k_near", -1), ("aim", 0.0), ("max_factor", math.inf)])
def test_pursuit_options_reject_bad_values(field, value):
    with pytest.raises(ValueError, match=field):
        PursuitOptions(**{field: value})


def test_library_and_full_model_pursuit_are_reproducible():
    from swimoc.gaits import Sinusoid
    from swimoc.params import Params

    P = Params.paper(0.2, 0.7)
    s = 0.9
    gaits = {"straight": Sinusoid(0.6), "ccw": Sinusoid(0.5, offset=-s * 0.5, phase=math.asin(s)),
             "cw": Sinusoid(0.5, offset=s * 0.5, phase=-math.asin(s))}
    lib = library_from_gaits("internal", P, gaits, "straight", torque_max=0.3, scale=False)
    assert np.all(lib.torque <= 0.3)
    # the paper (Section 4.2): beating about a negative mean angle turns counter-clockwise
    assert lib.dphi[1] > 0 > lib.dphi[2]
    with pytest.raises(ValueError, match="alpha"):
        library_from_gaits("internal", P, {"x": Sinusoid(0.5, offset=0.2)}, "x", torque_max=0.3, scale=False)
    noise = Noise.from_cargo(5e-6, 25e-6, 10.0, 298.15)
    target = Target(-0.03, 0.0)
    opts = PursuitOptions(k=2, k_near=2, r_near=0.01, max_factor=1.5)
    a = pursuit(lib, P, target, noise, seed=3, tol=0.01, options=opts, steps_per_period=8)
    b = pursuit(lib, P, target, noise, seed=3, tol=0.01, options=opts, steps_per_period=8)
    c = pursuit(lib, P, target, noise, seed=4, tol=0.01, options=opts, steps_per_period=8)
    assert a.cycles > 0 and np.array_equal(a.final_pose, b.final_pose) and a.cycles == b.cycles
    assert not np.array_equal(a.final_pose, c.final_pose)
    # without noise the full model cruises straight onto a target ahead and stops there
    q = pursuit(lib, P, Target(-0.02, 0.0), Noise(), tol=0.005, options=PursuitOptions(k=4, max_factor=1.5),
                steps_per_period=8)
    assert q.arrived and q.pose_error["position"] <= 0.005
    assert q.entry_cycles["straight"] == q.cycles and q.wait_cycles == 0


def test_cycle_map_plant_diffuses_at_the_stated_rates():
    from swimoc.planning.execute import ScheduleState
    from swimoc.planning.feedback import cycle_map_plant

    lib = _lib()
    noise = Noise(D_r=0.01, D_t=0.002)
    plant = cycle_map_plant(lib, noise)
    n, m = 10, 4000
    ends = []
    rng = np.random.default_rng(11)
    for _ in range(m):
        st = ScheduleState(c=None, pose=np.zeros(3), rng=rng)
        plant(REST_SPEC, n, st)
        ends.append(st.pose)
    ends = np.array(ends)
    # free diffusion: var = 2 D n per coordinate; the sample variance has relative std sqrt(2/m) = 2.2 %
    np.testing.assert_allclose(ends.var(axis=0), [2 * noise.D_t * n] * 2 + [2 * noise.D_r * n], rtol=0.1)
    # without noise it is the closed-form repeated motion
    st = ScheduleState(c=None, pose=np.array([0.1, -0.2, 0.3]), rng=rng)
    out = cycle_map_plant(lib, Noise())("l", 7, st)
    np.testing.assert_allclose(out["cycle_poses"][-1], repeat_pose_np([0.1, -0.2, 0.3], lib.dQ[1], lib.dphi[1], [7])[0],
                               atol=1e-14)


def test_closed_loop_trials_rejects_an_unknown_controller():
    from swimoc.planning.closed_loop import closed_loop_trials

    with pytest.raises(ValueError, match="controller"):
        closed_loop_trials(None, Noise(D_r=1e-4), controller="magic")


def test_cli_plan_closed_loop_pursuit_json(capsys):
    import json

    from swimoc.cli import main

    rc = main(["plan", "internal", "--target=-0.1,0.005", "--noise-cargo", "5,25,10", "--closed-loop", "5",
               "--controller", "pursuit", "--trials", "2", "--steps-per-period", "8", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    cl = out["closed_loop"]
    assert cl["trials"] == 2 and cl["controller"] == "pursuit" and cl["k"] == 5
    assert cl["success_rate"] == np.mean([r["pose_error"]["position"] <= cl["tol"] for r in cl["runs"]])
    assert 0.0 <= cl["arrived_rate"] <= 1.0 and cl["open_loop"]["trials"] == 2
    # every run stays under the joint-torque bound of the library, transients included
    assert max(r["torque_peak"] for r in cl["runs"]) <= cl["library"]["torque_max"]
