"""External swimmer: solvers against each other, convergence, asymptotics, the paper's claims."""

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import jn_zeros

from swimoc import ExternalSwimmer, Params, PeriodicSpline, Sinusoid, periodic_orbit, simulate, velocity_modulated
from swimoc.gaits import Expression
from swimoc.solvers.orbit_collocation import collocation_orbit
from swimoc.solvers.spectral import spectral_orbit
from swimoc.theory import external as th

P = Params.paper(0.15, 0.4)


@pytest.fixture(scope="module")
def angle_model():
    return ExternalSwimmer(P, "angle", 10)


@pytest.fixture(scope="module")
def torque_model():
    return ExternalSwimmer(P, "torque", 10)


def test_three_solvers_agree_angle_drive(angle_model):
    gait = velocity_modulated(2.0, 0.5)
    spec = spectral_orbit(angle_model, gait)
    col = collocation_orbit(angle_model, gait, intervals=128)
    sim = simulate(angle_model, gait, periods=3, steps_per_period=200)
    assert np.allclose(col.dQ, spec.dQ, rtol=0, atol=1e-8 * np.linalg.norm(spec.dQ))
    # the transient from a straight tail is over after one period (relaxation time eps / lam_1)
    assert np.allclose(sim.dQ_per_cycle[-1], spec.dQ, rtol=0, atol=1e-8 * np.linalg.norm(spec.dQ))
    assert abs(col.torque_max - spec.torque_max) < 1e-3 * spec.torque_max


def test_transient_from_bent_tail_converges_to_orbit(angle_model):
    gait = Sinusoid(1.5)
    ref = periodic_orbit(angle_model, gait).dQ
    c0 = np.zeros(angle_model.nodes)
    c0[0] = 0.2  # a strongly bent initial tail
    sim = simulate(angle_model, gait, periods=4, steps_per_period=100, c0=c0)
    err = np.abs(sim.dQ_per_cycle - ref).max(axis=1)
    assert err[0] > 1e-4  # a real transient
    assert err[-1] < 1e-8 * np.linalg.norm(ref)


def test_torque_drive_solvers_agree(torque_model):
    gait = Sinusoid(2.0, phase=0.3)
    spec = spectral_orbit(torque_model, gait)
    col = collocation_orbit(torque_model, gait, intervals=128)
    assert np.allclose(col.dQ, spec.dQ, atol=1e-8 * np.linalg.norm(spec.dQ), rtol=0)
    assert abs(np.mean(spec.sample("phi"))) < 1e-12  # orientation anchor: cycle mean of phi = 0
    assert spec.torque_max == pytest.approx(2.0, rel=1e-6)


def test_tail_grid_convergence_is_spectral():
    gait = Sinusoid(3.0)
    ref = spectral_orbit(ExternalSwimmer(P, "angle", 14), gait).dQ[0]
    errs = [abs(spectral_orbit(ExternalSwimmer(P, "angle", n), gait).dQ[0] - ref) for n in (2, 3, 4, 5)]
    assert errs[-1] < 1e-7 * abs(ref)
    assert all(b < 0.2 * a for a, b in zip(errs, errs[1:])), errs


@pytest.mark.parametrize("A", [1.0, 3.0, 6.0])
@pytest.mark.parametrize("eps", [0.1, 0.4])
def test_default_resolution_within_1e3_of_converged(A, eps):
    p = Params.paper(0.15, eps)
    gait = Sinusoid(A)
    default = periodic_orbit(ExternalSwimmer(p, "angle"), gait).dQ
    fine = spectral_orbit(ExternalSwimmer(p, "angle", 14), gait, n_time=2048).dQ
    assert np.linalg.norm(default - fine) < 1e-3 * np.linalg.norm(fine)


def test_collocation_time_convergence_order(angle_model):
    gait = velocity_modulated(3.0, 0.5)
    ref = spectral_orbit(angle_model, gait, n_time=1024).dQ
    errs = [np.linalg.norm(collocation_orbit(angle_model, gait, intervals=K).dQ - ref) for K in (12, 24, 48)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 4.0), orders  # Radau IIA degree 3: order 5


def test_time_step_convergence_order(angle_model):
    gait = Sinusoid(2.0)
    ref = spectral_orbit(angle_model, gait, n_time=1024).dQ
    errs = [np.linalg.norm(simulate(angle_model, gait, periods=2, steps_per_period=s).dQ_per_cycle[-1] - ref)
            for s in (20, 40)]
    assert np.log2(errs[0] / errs[1]) > 4.0, errs


def test_spectral_time_convergence_for_spline_gait(angle_model):
    # a C2 gait: algebraic, not spectral, convergence in n_time -- but convergent
    t = np.linspace(0, 1, 9)[:-1]
    gait = PeriodicSpline(t, np.sin(2 * np.pi * t) + 0.3 * np.cos(4 * np.pi * t))
    vals = [spectral_orbit(angle_model, gait, n_time=n).dQ for n in (64, 128, 256, 512)]
    diffs = [np.linalg.norm(a - b) for a, b in zip(vals, vals[1:])]
    assert diffs[-1] < 0.2 * diffs[0] and diffs[-1] < 1e-6


def test_sinusoid_has_no_lateral_displacement(angle_model):
    for A in (0.5, 2.0, 5.0):
        dq = periodic_orbit(angle_model, Sinusoid(A)).dQ
        assert abs(dq[1]) < 1e-13 * max(1.0, abs(dq[0])) + 1e-15


@pytest.mark.parametrize("drive", ["angle", "torque"])
def test_ratio_to_first_order_tends_to_one(drive):
    """numerical / first-order -> 1 as eps -> 0.

    Measured: the relative error of eps*DeltaQ_1 shrinks like eps^2, not eps (the
    O(eps^2) term of DeltaQ vanishes for these time-reversal-symmetric gaits), for both drives;
    an asymmetric gait has an O(eps) relative error (next test)."""
    gait = velocity_modulated(1.0, 0.5) if drive == "angle" else Sinusoid(2.0, phase=0.4)
    errs = []
    for eps in (0.0125, 0.025, 0.05):
        p = Params.paper(0.15, eps)
        num = periodic_orbit(ExternalSwimmer(p, drive), gait).dQ
        fo = th.dQ_first_order(p, gait, drive=drive)
        errs.append(np.linalg.norm(num - fo) / np.linalg.norm(fo))
    errs = np.array(errs)
    assert errs[0] < 1e-4
    rates = np.log2(errs[1:] / errs[:-1])
    assert np.all(np.abs(rates - 2.0) < 0.1), rates


def test_first_order_error_is_order_eps_for_an_asymmetric_gait():
    """The O(eps^2) relative error above holds only for time-reversal-symmetric gaits.

    phi = sin(2 pi t) + 0.5 sin(4 pi t) has no time about which it is even: its second-order term does
    not vanish (it drifts sideways at O(eps^2), which the first order misses), so the relative error of
    eps*DeltaQ_1 shrinks like eps (measured rates 1.01, 1.04)."""
    from swimoc.gaits import Fourier

    gait = Fourier(a0=0.0, cos=(), sin=(1.0, 0.5))
    errs = []
    for eps in (0.0125, 0.025, 0.05):
        p = Params.paper(0.15, eps)
        num = periodic_orbit(ExternalSwimmer(p, "angle"), gait).dQ
        fo = th.dQ_first_order(p, gait, drive="angle")
        errs.append(np.linalg.norm(num - fo) / np.linalg.norm(fo))
    rates = np.log2(np.array(errs[1:]) / np.array(errs[:-1]))
    assert np.all(np.abs(rates - 1.0) < 0.1), rates


def test_direction_switch_near_first_zero_of_J1():
    j11 = jn_zeros(1, 1)[0]
    for eps, tol in ((0.1, 0.15), (0.4, 0.5)):
        model = ExternalSwimmer(Params.paper(0.15, eps), "angle")
        f = lambda A: periodic_orbit(model, Sinusoid(A)).dQ[0]  # noqa: E731
        assert f(j11 - 0.6) < 0 < f(j11 + 0.6)  # head-first below, tail-first above the switch
        A_star = brentq(f, j11 - 0.6, j11 + 0.6, xtol=1e-6)
        assert abs(A_star - j11) < tol


def test_velocity_modulated_gait_moves_laterally_with_paper_sign(angle_model):
    gait = velocity_modulated(1.0, 0.5)  # phidot small for phi > 0, large for phi < 0 (Fig. 3)
    dq = periodic_orbit(angle_model, gait).dQ
    dq_m = periodic_orbit(angle_model, -gait).dQ
    assert dq[1] > 0 and dq[0] < 0  # positive vertical displacement, head-first
    assert dq_m[1] == pytest.approx(-dq[1], rel=1e-10)
    assert dq_m[0] == pytest.approx(dq[0], rel=1e-10)


def test_torque_drive_reproduces_leading_order_angle():
    """phi -> phi0 = phi_in + T0^-1 int tau~ as eps -> 0, with an O(eps) error."""
    gait = Sinusoid(2.0)
    t = np.arange(256) / 256
    errs = []
    for eps in (0.02, 0.04, 0.08):
        p = Params.paper(0.15, eps)
        orbit = periodic_orbit(ExternalSwimmer(p, "torque"), gait)
        phi0 = th.phi0_from_torque(p, gait, t)[0]
        errs.append(np.max(np.abs(orbit.sample("phi") - phi0)) / np.max(np.abs(phi0)))
    assert errs[0] < 0.02
    rates = np.log2(np.array(errs[1:]) / np.array(errs[:-1]))
    assert np.all(np.abs(rates - 1.0) < 0.15), rates


def test_torque_drive_inverts_angle_drive(angle_model, torque_model):
    """The torque of a prescribed-angle orbit, prescribed back, gives back the angle and dQ."""
    gait = velocity_modulated(1.2, 0.4)
    a = spectral_orbit(angle_model, gait, n_time=512)
    tau = PeriodicSpline(a.t, a.torque)
    b = spectral_orbit(torque_model, tau, n_time=512, phi_mean=float(np.mean(a.sample("phi"))))
    assert np.max(np.abs(b.sample("phi") - a.sample("phi"))) < 1e-5
    assert np.allclose(b.dQ, a.dQ, atol=1e-5 * np.linalg.norm(a.dQ), rtol=0)


def test_first_order_torque_is_T0_phidot_at_small_eps():
    p = Params.paper(0.15, 0.01)
    orbit = periodic_orbit(ExternalSwimmer(p, "angle"), Sinusoid(1.0))
    expected = th.T0(p) * Sinusoid(1.0)(orbit.t, 1)
    assert np.max(np.abs(orbit.torque - expected)) < 0.02 * np.max(np.abs(expected))


def test_bad_inputs_are_rejected(angle_model):
    with pytest.raises(ValueError, match="drive"):
        ExternalSwimmer(P, "speed")
    with pytest.raises(ValueError, match="nodes"):
        ExternalSwimmer(P, "angle", 0)
    with pytest.raises(TypeError, match="params"):
        ExternalSwimmer({"eps": 0.4}, "angle")
    with pytest.raises(ValueError, match="periodic"):
        Expression("sin(t)")
    with pytest.raises(ValueError, match="n_time"):
        spectral_orbit(angle_model, Sinusoid(1.0), n_time=33)
    with pytest.raises(ValueError, match="method"):
        periodic_orbit(angle_model, Sinusoid(1.0), method="magic")

    class NanGait:
        def __call__(self, t, derivative=0):
            return np.full(np.shape(t), np.nan)

    with pytest.raises(ValueError, match="NaN"):
        periodic_orbit(angle_model, NanGait())
    with pytest.raises(ValueError, match="periods"):
        simulate(angle_model, Sinusoid(1.0), periods=0)


def test_orbit_sample_interpolates_and_stores(angle_model, tmp_path):
    gait = velocity_modulated(1.0, 0.5)
    orbit = periodic_orbit(angle_model, gait)
    t = np.array([0.0, 0.1234, 1.5, 2.77])
    assert np.allclose(orbit.sample("phi", t), gait(t), atol=1e-12)  # trigonometric interpolation
    assert np.allclose(orbit.sample("Q", np.array([0.0, 1.0, 3.0])), np.outer(orbit.dQ, [0, 1, 3]), atol=1e-14)
    from swimoc.io import load_arrays

    arrays, meta = load_arrays(orbit.save(tmp_path / "orbit"))
    assert np.array_equal(arrays["dQ"], orbit.dQ)
    assert meta["summary"]["dQ"] == list(orbit.dQ) and meta["provenance"]["swimoc"]
