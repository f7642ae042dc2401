"""Periodic optimal control of the externally actuated swimmer (swimoc.ocp).

Small meshes (6 tail modes, K = 20..80) keep the module around half a minute.
The problem is the paper's rho = 0.15, eps = 0.4 with the torque bound of the
sinusoid phi = sin(2 pi t).
"""

from __future__ import annotations

import numpy as np
import pytest

from swimoc import ExternalSwimmer, Params, Sinusoid, periodic_orbit, velocity_modulated
from swimoc.ocp import DirectCollocation, GaitOCP, IpoptOptions, OCPError, TorqueRate
from swimoc.ocp.transcription import CollocationNLP, RawSolution
from swimoc.theory.external import torque_bound_thrust

NODES = 6
#: Allowed excess over the leading-order bound eps |C| (tau_max/T0)^2: factor (1 + C_BOUND * eps).
C_BOUND = 1.0


@pytest.fixture(scope="module")
def params():
    return Params.paper(0.15, 0.4)


@pytest.fixture(scope="module")
def tau_max(params):
    return periodic_orbit(ExternalSwimmer(params, "angle"), Sinusoid(1.0)).torque_max


@pytest.fixture(scope="module")
def thrust(params, tau_max):
    ocp = GaitOCP("external", params, "thrust", tau_max=tau_max, nodes=NODES, torque_rate=TorqueRate())
    return ocp.solve(DirectCollocation(intervals=40, degree=3))


def test_thrust_beats_sinusoid_and_validates(thrust, params, tau_max):
    res = thrust
    assert res.success, res.message
    assert res.return_status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    # head-first along -e1, no lateral drift for the symmetric optimum
    assert res.dQ[0] < 0 and abs(res.dQ[1]) < 1e-3 * abs(res.dQ[0])
    assert res.objective_value == pytest.approx(-res.dQ[0])
    # the baseline is the sinusoid phi = sin(2 pi t) itself (it defines tau_max)
    assert res.baseline.parameters["amplitude"] == pytest.approx(1.0, rel=1e-3)
    assert res.ratio_vs_baseline > 1.2
    # re-simulation at finer resolution agrees within 1 %
    assert res.resimulated["ok"]
    assert res.resimulated["objective_error"] < 0.01
    # torque bound respected and used
    assert res.torque_max <= tau_max * (1 + 1e-6)
    assert res.torque_max > 0.99 * tau_max
    # below the leading-order bound times (1 + C eps)
    bound = torque_bound_thrust(params, tau_max)
    assert res.leading_order_bound == pytest.approx(bound)
    assert res.objective_value < bound * (1 + C_BOUND * params.eps)
    assert res.resimulated["objective"] < bound * (1 + C_BOUND * params.eps)
    # the first-order prediction (on phi0 = phi_in + T0^-1 int tau~) is close for this slow-ish gait
    assert 0.8 < res.first_order["ratio_to_resimulated"] < 1.25
    # every start is reported, the winner among them
    assert res.start_used in [s["start"] for s in res.starts]
    assert res.nlp_size["variables"] > 0 and res.nlp_size["constraints"] > 0


def test_gait_refed_into_periodic_orbit(thrust, params):
    res = thrust
    gait = res.gait
    # the torque is a piecewise-linear spline through the mesh values
    assert np.allclose(gait(res.knots[:-1]), res.tau_knots[:-1], atol=1e-12)
    orbit = periodic_orbit(ExternalSwimmer(params, "torque", NODES), gait, n_time=4096)
    assert np.linalg.norm(orbit.dQ - res.dQ) < 0.01 * np.linalg.norm(res.dQ)


def test_samples_by_name(thrust):
    res = thrust
    t, phi = res.sample("phi")
    assert t.shape == phi.shape and t[0] == 0.0 and t[-1] == pytest.approx(1.0)
    assert np.all(np.diff(t) > 0)
    _, tau = res.sample("tau")
    assert tau[0] == pytest.approx(0.0, abs=1e-9)  # phase anchor
    assert abs(np.trapezoid(phi, t)) < 1e-3  # mean phi = 0 (orientation anchor)
    _, Q = res.sample("Q")
    assert Q.shape == (2, t.size) and np.allclose(Q[:, 0], 0.0)
    for name in ("Qdot", "torque", "phidot", "ux", "uy", "tip", "v", "c0"):
        res.sample(name)
    with pytest.raises(KeyError):
        res.sample("nope")
    d = res.to_dict()
    for key in ("success", "return_status", "objective_value", "dQ", "dphi", "torque_max", "resimulated",
                "first_order", "baseline", "ratio_vs_baseline", "iterations", "wall_s", "gait", "start_used",
                "nlp_size"):
        assert key in d


def test_mesh_convergence(params, tau_max):
    ocp = GaitOCP("external", params, "thrust", tau_max=tau_max, nodes=NODES, torque_rate=TorqueRate())
    vals = [ocp.solve(DirectCollocation(intervals=K), start="square2", refine=False).objective_value
            for K in (20, 40, 80)]
    d1, d2 = abs(vals[1] - vals[0]), abs(vals[2] - vals[1])
    assert d2 < 0.5 * d1
    assert d2 / vals[2] < 5e-3


def test_mesh_convergence_study_of_the_physical_default(params, tau_max):
    """The product's mesh study (swimoc.products.ocp_report.mesh_convergence) on the physical default (no
    torque-rate limit): its rows say which rate bound each solve had (None: none), and a stated ramp is
    applied."""
    from swimoc.products.ocp_report import mesh_convergence

    ocp = GaitOCP("external", params, "thrust", tau_max=tau_max, nodes=NODES)
    assert ocp.torque_rate is None
    rows = mesh_convergence(ocp, intervals=(20,), start="square2", ramps=(None, 0.05), verbose=False)
    assert [r["ramp"] for r in rows] == [None, 0.05]
    assert all(r["success"] and r["objective"] > 0 for r in rows)


def test_lateral_beats_velocity_modulated(params, tau_max):
    ocp = GaitOCP("external", params, "lateral", tau_max=tau_max, nodes=NODES, torque_rate=TorqueRate())
    res = ocp.solve(DirectCollocation(intervals=40))
    assert res.success, res.message
    assert res.dQ[1] > 0  # towards +e2
    assert res.resimulated["objective_error"] < 0.01
    assert abs(np.trapezoid(res.sample("phi")[1], res.t)) < 1e-3  # mean phi = 0
    # independent check: velocity-modulated gaits with mean 0 scaled to the same peak torque
    model = ExternalSwimmer(params, "angle", NODES)
    from scipy.special import j1

    best = 0.0
    for m in (0.3, 0.5, 0.7, 0.9):
        g = velocity_modulated(1.0, m, -float(j1(m)))
        s = tau_max / periodic_orbit(model, g).torque_max
        best = max(best, periodic_orbit(model, velocity_modulated(s, m, -s * float(j1(m)))).dQ[1])
    assert res.objective_value > 1.2 * best
    assert res.ratio_vs_baseline > 1.2
    assert res.baseline.family == "modulated-angle"


def test_efficiency_beats_sinusoid(params, tau_max):
    ocp = GaitOCP("external", params, "efficiency", tau_max=tau_max, nodes=NODES, torque_rate=TorqueRate())
    res = ocp.solve(DirectCollocation(intervals=30), start="square2")
    assert res.success, res.message
    floor = res.baseline.extra["min_thrust"]
    assert -res.dQ[0] >= floor * (1 - 1e-6)
    assert res.objective_value == pytest.approx(-res.dQ[0] / res.energy)
    assert res.ratio_vs_baseline > 1.0
    # the dissipated energy is the actuation work, positive
    assert res.energy > 0 and res.resimulated["energy"] == pytest.approx(res.energy, rel=0.02)


def test_infeasible_problem_reports_failure(params):
    # |phi| <= 0.05 everywhere but a cycle mean of 0.3: infeasible
    ocp = GaitOCP("external", params, "thrust", tau_max=2.0, nodes=4, phi_max=0.05, phi_mean=0.3, torque_rate=TorqueRate())
    res = ocp.solve(DirectCollocation(intervals=16), start="square1")
    assert not res.success
    assert res.return_status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    assert "Infeasible" in res.return_status or "infeasib" in res.message.lower()
    with pytest.raises(OCPError):
        res.gait
    d = res.to_dict()
    assert d["success"] is False and d["gait"] is None


def test_trivial_point_is_refused(params, monkeypatch):
    """IPOPT reporting success at the zero gait (a stationary point) is turned into a failure."""
    ocp = GaitOCP("external", params, "thrust", tau_max=2.0, nodes=4, torque_rate=TorqueRate())

    def fake_solve(self, w0, obj_scale, min_thrust=0.0, verbose=False):
        w = np.zeros(self.n_w)
        return RawSolution(w=w, f=0.0, g=np.zeros(self.n_g), success=True, return_status="Solve_Succeeded",
                           iterations=3, wall_s=0.0, max_violation=0.0)

    monkeypatch.setattr(CollocationNLP, "solve", fake_solve)
    res = ocp.solve(DirectCollocation(intervals=16), start="zero")
    assert not res.success
    assert res.return_status == "trivial_solution"
    assert "trivial" in res.message
    with pytest.raises(OCPError):
        res.raise_for_status()


def test_zero_start_never_returns_the_zero_gait(params, tau_max):
    res = GaitOCP("external", params, "thrust", tau_max=tau_max, nodes=4, torque_rate=TorqueRate()).solve(
        DirectCollocation(intervals=20), start="zero")
    if res.success:  # IPOPT escaped the stationary point: a genuine gait
        assert res.objective_value > 0.5 * res.baseline.objective
        assert res.torque_max > 0.5 * tau_max
    else:
        assert res.return_status == "trivial_solution"


def test_ipopt_log_goes_to_stderr(params, capfd):
    ocp = GaitOCP("external", params, "thrust", tau_max=2.0, nodes=4, torque_rate=TorqueRate())
    res = ocp.solve(DirectCollocation(intervals=16, ipopt=IpoptOptions(print_level=5)), start="square1",
                    refine=False)
    out, err = capfd.readouterr()
    assert res.success
    assert out == ""
    assert "Ipopt" in err or "iter" in err


def test_user_mesh_and_legendre(params, tau_max):
    mesh = tuple(np.sort(np.concatenate([np.linspace(0, 1, 21), [0.01, 0.26, 0.51, 0.76]])))
    ocp = GaitOCP("external", params, "thrust", tau_max=tau_max, nodes=4, torque_rate=TorqueRate())
    res = ocp.solve(DirectCollocation(mesh=mesh), start="square2", refine=False)
    assert res.success and res.method.intervals == len(mesh) - 1
    assert res.resimulated["objective_error"] < 0.02
    res_l = ocp.solve(DirectCollocation(intervals=24, scheme="legendre"), start="square2", refine=False)
    assert res_l.success
    assert res_l.resimulated["objective_error"] < 0.02


def test_rate_bound_is_respected(thrust):
    res = thrust
    rmax = res.problem.torque_rate.rate_max(res.problem.tau_max)
    assert np.max(np.abs(res.rates)) <= rmax * (1 + 1e-6)
    assert np.allclose(np.diff(res.tau_knots) / np.diff(res.knots), res.rates, atol=1e-6 * rmax)


def test_rate_penalty_option(params, tau_max):
    ocp = GaitOCP("external", params, "thrust", tau_max=tau_max, nodes=4,
                  torque_rate=TorqueRate(ramp=0.05, penalty=1e-2))
    res = ocp.solve(DirectCollocation(intervals=20), start="square2", refine=False)
    assert res.success
    assert res.problem.to_dict()["torque_rate"]["penalty"] == 1e-2


def test_failed_resimulation_check_refines_the_mesh(params, tau_max):
    """A coarse unregularised optimum disagrees with its re-simulation; the mesh is refined until it agrees."""
    ocp = GaitOCP("external", params, "thrust", tau_max=tau_max, nodes=4, torque_rate=TorqueRate(ramp=None))
    coarse = ocp.solve(DirectCollocation(intervals=6, degree=2), start="square3", refine=False)
    assert coarse.success and not coarse.resimulated["ok"]
    assert any("disagrees" in w for w in coarse.warnings)
    res = ocp.solve(DirectCollocation(intervals=6, degree=2), start="square3")
    assert res.success and res.method.intervals > 6
    assert res.resimulated["ok"]
    assert any("refined" in w for w in res.warnings)


def test_warm_start_from_a_neighbours_optimum(thrust, params, tau_max):
    """solve(warm=...) adds the neighbour's optimum as start 'warm'; it converges to the same optimum."""
    near = GaitOCP("external", params, "thrust", tau_max=1.05 * tau_max, nodes=NODES, torque_rate=TorqueRate())
    res = near.solve(DirectCollocation(intervals=40, degree=3), start="square1", warm=thrust)
    warm = next(c for c in res.starts if c["start"] == "warm")
    assert warm["success"] and res.success
    cold = near.solve(DirectCollocation(intervals=40, degree=3), start="square2")
    assert warm["objective"] == pytest.approx(cold.objective_value, rel=1e-4)
    assert warm["iterations"] <= cold.iterations


def test_rate_limited_optimum_reports_its_floquet_stability(thrust):
    """Every optimum, rate-limited too, carries ``stable`` and the Floquet multipliers of its re-simulated
    orbit (spectral orbit, linear core): the external tail modes decay, the mean angle is neutral."""
    d = thrust.to_dict()
    assert d["stable"] is True and thrust.stable is True
    mu = np.array([complex(*m) for m in d["floquet_multipliers"]])
    assert mu.size > 1
    assert np.isclose(mu[0], 1.0)  # the neutral mean angle comes first
    assert np.all(np.abs(mu[1:]) < 1.0)
    assert "stable" in d["realisation"] and "open-loop torque" in d["realisation"]


def test_rate_limited_internal_optimum_reports_stability():
    """The internal rate-limited optimum's stability comes from its torque-drive collocation re-simulation
    (a tiny mesh: 4 modes, K = 20); an unstable orbit is said in the warnings and the realisation."""
    p = Params.paper(0.2, 0.7)
    res = GaitOCP("internal", p, "thrust", tau_max=0.3, nodes=4, torque_rate=TorqueRate()).solve(
        DirectCollocation(intervals=20), start="square1", refine=False)
    assert res.success, res.message
    d = res.to_dict()
    assert isinstance(d["stable"], bool) and len(d["floquet_multipliers"]) > 1
    mu = np.abs([complex(*m) for m in d["floquet_multipliers"]])
    assert d["stable"] == bool(np.max(mu) < 1.0)
    assert ("UNSTABLE" in d["realisation"]) == (not d["stable"])
    assert any("unstable" in w for w in d["warnings"]) == (not d["stable"])


def test_orbit_stability_without_multipliers_says_why():
    """No orbit, or a solver without multipliers (the nonlinear tail's collocation computes them on request):
    ``stable`` is None with the reason, or the ``refloquet`` re-solve supplies them."""
    from types import SimpleNamespace

    from swimoc.ocp.rate_candidate import orbit_stability

    none = orbit_stability(None)
    assert none.stable is None and "failed" in none.status and "unknown" in none.realisation()
    bare = SimpleNamespace(stable=None, floquet_multipliers=None, neutral={}, method="collocation")
    assert "no Floquet" in orbit_stability(bare).status
    full = SimpleNamespace(stable=False, floquet_multipliers=np.array([1.0, 1.5, 0.2]),
                           neutral={"mean_angle (phi)": 1.0}, method="collocation")
    st = orbit_stability(bare, refloquet=lambda orb: full)
    assert st.stable is False and st.floquet_multipliers == (1.0, 1.5, 0.2)
    assert "UNSTABLE" in st.realisation() and "1.5" in st.realisation()

    def broken(orb):
        raise RuntimeError("Newton failed")

    assert "Newton failed" in orbit_stability(bare, refloquet=broken).status
