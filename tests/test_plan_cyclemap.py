"""Cycle maps, rigid-motion composition and cargo diffusion (swimoc.planning, swimoc.physics.brownian)."""

import math

import casadi as ca
import numpy as np
import pytest

from swimoc import InternalSwimmer, Params, periodic_orbit
from swimoc.gaits import parse_gait_spec
from swimoc.physics.brownian import cargo_diffusion, rotational_diffusion, translational_diffusion
from swimoc.planning import InternalSineFamily, orbit_cycle_map
from swimoc.planning.motion import repeat_pose, repeat_pose_np


@pytest.fixture(scope="module")
def cmap():
    return orbit_cycle_map(Params.paper(0.2, 0.7), "internal", sizes=(5, 7), check_points=2)


def test_brownian_coefficients_stokes_einstein_debye():
    kT = 1.380649e-23 * 298.15
    a, mu = 5e-6, 1.0e-3
    assert rotational_diffusion(298.15, mu, a) == pytest.approx(kT / (8 * math.pi * mu * a**3), rel=1e-14)
    assert translational_diffusion(298.15, mu, a) == pytest.approx(kT / (6 * math.pi * mu * a), rel=1e-14)
    # the round value: 1.3e-3 rad^2/s, 1.3e-4 per period at 10 Hz (mu = 1 mPa s)
    d = cargo_diffusion(5e-6, 25e-6, 10.0, 298.15, mu)
    assert d.D_r == pytest.approx(1.31e-3, rel=5e-3) and d.D_r_nd == pytest.approx(1.31e-4, rel=5e-3)
    assert d.D_t / d.D_r == pytest.approx(4 * a**2 / 3, rel=1e-12)  # ratio independent of kT and mu
    assert d.D_t_nd == pytest.approx(d.D_t / (25e-6**2 * 10.0), rel=1e-14)
    with pytest.raises(ValueError, match="frequency"):
        cargo_diffusion(5e-6, 25e-6, -1.0)


def test_repeat_pose_matches_cycle_by_cycle_composition():
    dQ, d = np.array([-1.5e-3, 4e-4]), 2.7e-4
    pose = np.array([0.1, -0.2, 0.3])
    x = pose.copy()
    for _ in range(777):
        c, s = math.cos(x[2]), math.sin(x[2])
        x = x + np.array([c * dQ[0] - s * dQ[1], s * dQ[0] + c * dQ[1], d])
    np.testing.assert_allclose(repeat_pose_np(pose, dQ, d, 777), x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.array(repeat_pose(ca.DM(pose), dQ, d, 777)).ravel(), x, atol=1e-12)
    # straight runs (d = 0) and semigroup property in continuous n
    np.testing.assert_allclose(repeat_pose_np(pose, dQ, 0.0, 10.0)[:2],
                               pose[:2] + 10 * np.array([[math.cos(0.3), -math.sin(0.3)],
                                                         [math.sin(0.3), math.cos(0.3)]]) @ dQ, atol=1e-14)
    mid = repeat_pose_np(pose, dQ, d, 123.4)
    np.testing.assert_allclose(repeat_pose_np(mid, dQ, d, 76.6), repeat_pose_np(pose, dQ, d, 200.0), atol=1e-12)


def test_family_starts_every_cycle_at_alpha_zero():
    fam = InternalSineFamily()
    for p in ([0.5, -0.9], [0.8, 0.3], [0.2, 0.0]):
        g = parse_gait_spec(fam.spec(p))
        assert abs(float(g(0.0))) < 1e-14 and float(g(0.0, 1)) > 0
        assert float(np.max(np.abs(g(np.linspace(0, 1, 1001))))) < math.pi / 2


def test_cycle_map_interpolates_orbits_and_states_its_error(cmap):
    model = InternalSwimmer(Params.paper(0.2, 0.7), "angle")
    # exact at grid nodes
    p = [cmap.grid[0][2], cmap.grid[1][3]]
    orb = periodic_orbit(model, cmap.family.gait(p))
    v = cmap.evaluate(p)
    assert v["dQx"] == pytest.approx(orb.dQ[0], rel=1e-9) and v["dphi"] == pytest.approx(orb.dphi, abs=1e-12)
    # the stated error is measured, and small enough for planning (< 1 % of |dQ|)
    assert cmap.error["n_points"] == 2 and cmap.error["dQ_rel"] < 1e-2
    # a fresh off-grid point: the interpolant agrees with a direct solve to the same order
    q = [0.61, -0.47]
    orb = periodic_orbit(model, cmap.family.gait(q))
    w = cmap.evaluate(q)
    assert np.hypot(w["dQx"] - orb.dQ[0], w["dQy"] - orb.dQ[1]) / np.hypot(*orb.dQ) < 1e-2
    assert abs(w["dphi"] - orb.dphi) < 1e-2 * abs(orb.dphi)
    assert abs(w["torque"] - orb.torque_max) < 1e-2 * orb.torque_max
    # outside the box the map is clamped (a B-spline would silently return 0 there)
    assert np.array(cmap([0.9, 0.0])).ravel()[0] == pytest.approx(np.array(cmap([0.82, 0.0])).ravel()[0])


def test_cycle_map_store_round_trip(cmap, tmp_path):
    from swimoc.planning import CycleMap

    path = cmap.save(tmp_path / "m")
    again = CycleMap.load(path)
    np.testing.assert_array_equal(np.array(again([0.5, 0.1])), np.array(cmap([0.5, 0.1])))
    assert again.error["dQ_rel"] == cmap.error["dQ_rel"]
