"""Internal swimmer: solvers, convergence, the paper's turning claims, asymptotics, bad input."""

import numpy as np
import pytest

from swimoc import InternalSwimmer, Params, PeriodicSpline, Sinusoid, periodic_orbit, simulate, velocity_modulated
from swimoc.solvers.orbit_collocation import collocation_orbit
from swimoc.theory.internal import InternalTheory

P = Params.paper(0.2, 0.7)


@pytest.fixture(scope="module")
def model():
    return InternalSwimmer(P, "angle")


def test_orbit_matches_time_integration(model):
    gait = Sinusoid(0.8, offset=-0.3)
    orbit = periodic_orbit(model, gait)
    sim = simulate(model, gait, periods=4, steps_per_period=100)
    # the periodic regime: dphi per cycle and dQ in the frame of the cycle start
    assert sim.dphi_per_cycle[-1] == pytest.approx(orbit.dphi, rel=1e-5)
    assert np.allclose(sim.dQ_cycle_frame[-1], orbit.dQ, rtol=0, atol=1e-5 * np.linalg.norm(orbit.dQ))


@pytest.mark.parametrize("gait", [Sinusoid(1.5), Sinusoid(1.0, offset=0.5), velocity_modulated(1.45, 0.5)],
                         ids=["sin1.5", "0.5+sin", "vm1.45"])
def test_default_resolution_within_2e3(gait):
    ref = collocation_orbit(InternalSwimmer(P, "angle", 12), gait, intervals=128)
    d = periodic_orbit(InternalSwimmer(P, "angle"), gait)
    assert abs(np.linalg.norm(d.dQ) - np.linalg.norm(ref.dQ)) < 2e-3 * np.linalg.norm(ref.dQ)
    scale = max(abs(ref.dphi), 1e-3 * np.linalg.norm(ref.dQ))
    assert abs(d.dphi - ref.dphi) < 2e-3 * scale


def test_grid_and_time_convergence():
    gait = Sinusoid(1.0, offset=-0.4)
    ref = collocation_orbit(InternalSwimmer(P, "angle", 12), gait, intervals=128).dphi
    errs_n = [abs(collocation_orbit(InternalSwimmer(P, "angle", n), gait, intervals=128).dphi - ref)
              for n in (2, 3, 4)]
    assert errs_n[2] < 0.1 * errs_n[0]
    m = InternalSwimmer(P, "angle", 12)
    errs_k = [abs(collocation_orbit(m, gait, intervals=k).dphi - ref) for k in (8, 16)]
    assert np.log2(errs_k[0] / errs_k[1]) > 4.0  # Radau IIA d=3: order 5


@pytest.mark.parametrize("offset, sense", [(-0.4, +1), (0.4, -1)])
def test_offset_sinusoid_turns_with_paper_sense(model, offset, sense):
    """alpha* < 0 turns counter-clockwise, alpha* > 0 clockwise (sign of W)."""
    orbit = periodic_orbit(model, Sinusoid(0.7, offset=offset))
    assert np.sign(orbit.dphi) == sense


def test_symmetric_gait_does_not_turn_and_moves_head_first(model):
    orbit = periodic_orbit(model, Sinusoid(1.2))
    assert abs(orbit.dphi) < 1e-12
    # head-first along the mean axis: the cargo moves along -e_phi_mean (tail behind it)
    phi_mean = np.mean(orbit.sample("phi"))
    direction = np.arctan2(orbit.dQ[1], orbit.dQ[0])
    assert abs(np.angle(np.exp(1j * (direction - (np.pi + phi_mean))))) < 0.05


def test_velocity_modulation_turns_and_mirror_turns_back(model):
    gait = velocity_modulated(1.2, 0.5)  # alphadot much larger when alpha < 0
    a, b = periodic_orbit(model, gait), periodic_orbit(model, -gait)
    assert a.dphi > 0 and b.dphi == pytest.approx(-a.dphi, rel=1e-8)


def test_first_order_ratio_tends_to_one():
    """dphi: relative error O(eps^2); |dQ|: O(eps) (measured rates)."""
    gait = velocity_modulated(1.0, 0.5)
    e_phi, e_q = [], []
    for eps in (0.025, 0.05, 0.1):
        p = Params.paper(0.2, eps)
        th = InternalTheory(p)
        orbit = periodic_orbit(InternalSwimmer(p, "angle"), gait)
        e_phi.append(abs(orbit.dphi / th.dphi_first_order(gait) - 1))
        fq = th.dQ_first_order(gait)
        e_q.append(np.linalg.norm(orbit.dQ - fq) / np.linalg.norm(fq))
    r_phi = np.log2(np.array(e_phi[1:]) / np.array(e_phi[:-1]))
    r_q = np.log2(np.array(e_q[1:]) / np.array(e_q[:-1]))
    assert e_phi[0] < 1e-3 and e_q[0] < 5e-3
    assert np.all(r_phi > 1.8), r_phi
    assert np.all(r_q > 0.8), r_q


def test_leading_order_phidot():
    """phidot = varphi0(alpha) alphadot + O(eps)."""
    gait = Sinusoid(1.0, offset=0.2)
    errs = []
    for eps in (0.01, 0.02):
        p = Params.paper(0.2, eps)
        orbit = periodic_orbit(InternalSwimmer(p, "angle"), gait)
        lead = InternalTheory(p).varphi0(gait(orbit.t)) * gait(orbit.t, 1)
        errs.append(np.max(np.abs(orbit.sample("phidot") - lead)) / np.max(np.abs(lead)))
    assert errs[0] < 0.05
    assert 1.7 < errs[1] / errs[0] < 2.3  # linear in eps


def test_curved_path_lies_on_circle(model):
    orbit = periodic_orbit(model, Sinusoid(0.8, offset=-0.3))
    pts = orbit.path(200)
    centre, radius = orbit.circle()
    assert np.allclose(np.linalg.norm(pts - centre, axis=1), radius, rtol=1e-10)
    # the composition rule against a time integration over 3 cycles (after 2 cycles of transient)
    sim = simulate(model, Sinusoid(0.8, offset=-0.3), periods=5, steps_per_period=100)
    q = sim.trajectory["Q"][:, ::100].T
    phi2 = sim.trajectory["phi"][200]
    c, s = np.cos(phi2), np.sin(phi2)
    R = np.array([[c, -s], [s, c]])
    pred = q[2] + (R @ orbit.path(3).T).T
    assert np.allclose(pred, q[2:], atol=1e-4 * np.linalg.norm(orbit.dQ))


def test_torque_drive_inverts_angle_drive(model):
    gait = Sinusoid(0.8, offset=-0.2)
    a = periodic_orbit(model, gait, intervals=64)
    tau = PeriodicSpline(a.t[:-1], a.torque[:-1])
    b = periodic_orbit(InternalSwimmer(P, "torque"), tau, intervals=64)
    # the zero-mean joint torque leaves the mean joint angle free at leading order, so
    # compare the realised alpha with the prescribed one up to the orbit's own mean
    alpha_b = b.sample("alpha")
    assert np.max(np.abs(alpha_b - gait(b.t))) < 2e-3
    assert b.dphi == pytest.approx(a.dphi, rel=2e-2)


def test_bad_inputs(model):
    with pytest.raises(ValueError, match="alpha"):
        periodic_orbit(model, Sinusoid(1.6))
    with pytest.raises(ValueError, match="alpha"):
        periodic_orbit(model, Sinusoid(1.0, offset=0.6))
    with pytest.raises(ValueError, match="alpha"):
        periodic_orbit(InternalSwimmer(P, "torque"), Sinusoid(5.0))
    with pytest.raises(ValueError, match="rho"):
        Params.paper(0.0, 0.7)
    with pytest.raises(ValueError, match="eps"):
        Params.paper(0.2, -0.7)


def test_torque_drive_leading_order_angle():
    """Realised alpha -> alpha0 of the torque (alphadot0 = tau~ / T(alpha0)) as eps -> 0, O(eps)."""
    gait = Sinusoid(0.3, phase=0.4)
    errs = []
    for eps in (0.02, 0.04):
        p = Params.paper(0.2, eps)
        orbit = periodic_orbit(InternalSwimmer(p, "torque"), gait)
        alpha = orbit.sample("alpha")
        a0 = InternalTheory(p).alpha0_from_torque(gait, alpha_mean=float(np.mean(alpha[:-1])))
        errs.append(np.max(np.abs(alpha - a0(orbit.t))) / np.max(np.abs(alpha)))
    assert errs[0] < 0.02
    assert 1.6 < errs[1] / errs[0] < 2.4


def test_orbit_warm_start_across_drives(model):
    """An angle-drive orbit warm-starts the torque-drive solve (variables matched by name)."""
    gait = Sinusoid(0.8, offset=-0.2)
    a = periodic_orbit(model, gait)
    tau = PeriodicSpline(a.t[:-1], a.torque[:-1])
    torque_model = InternalSwimmer(P, "torque")
    warm = periodic_orbit(torque_model, tau, guess=a)
    cold = periodic_orbit(torque_model, tau)
    assert warm.convergence["newton_iterations"] < cold.convergence["newton_iterations"]
    assert warm.dphi == pytest.approx(cold.dphi, rel=1e-8)
    assert np.allclose(warm.dQ, cold.dQ, rtol=0, atol=1e-10)
