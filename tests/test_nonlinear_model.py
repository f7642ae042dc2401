"""Nonlinear tail (issue #12): basis, rigid-body drag, DAE contract, solvers, small-deflection agreement."""

import numpy as np
import pytest

from swimoc.gaits.sinusoid import Sinusoid
from swimoc.params import Params
from swimoc.physics.external import ExternalSwimmer
from swimoc.physics.internal import InternalSwimmer
from swimoc.physics.nonlinear import NonlinearExternalSwimmer, NonlinearInternalSwimmer, angle_basis
from swimoc.physics.nonlinear.orbit import mapped_collocation_orbit, nonlinear_orbit
from swimoc.solvers import periodic_orbit, simulate

P = Params.paper(0.15, 0.4)


# ------------------------------------------------------------------ basis
def test_basis_is_orthonormal_in_bending_energy_and_integrates_exactly():
    b = angle_basis(7)
    d1 = b.modes(b.s, 1)
    assert np.allclose((d1 * b.w) @ d1.T, np.eye(7), atol=1e-13)
    assert np.allclose(b.psi[:, 0] * 0, 0) and np.allclose(b.modes(np.array(0.0)), 0.0)
    for k in range(b.n_quad):  # S integrates polynomials of degree < n_quad exactly
        assert np.allclose(b.S @ b.s**k, b.s ** (k + 1) / (k + 1), atol=1e-13)


def test_centreline_of_a_circular_arc():
    """vartheta = kappa s (psi_0 = s): the centreline is an arc of radius 1/kappa."""
    b = angle_basis(4)
    kappa = 2.5
    c = np.zeros(4)
    c[0] = kappa
    s = np.linspace(0, 1, 7)
    x, y = b.centreline(c, s)
    assert np.allclose(x, np.sin(kappa * s) / kappa, atol=1e-13)
    assert np.allclose(y, (1 - np.cos(kappa * s)) / kappa, atol=1e-13)


@pytest.mark.parametrize("bad", [0, 41, 2.5, True])
def test_bad_mode_count_is_rejected(bad):
    with pytest.raises(ValueError, match="modes"):
        angle_basis(bad)


# -------------------------------------------------------- rigid-body drag
def test_rigid_straight_tail_drag_is_resistive_force_theory():
    """Straight tail: tangential drag gamma, normal drag 1, rotation about the joint 1/3 (per eps)."""
    m = NonlinearExternalSwimmer(P, "torque", modes=3)
    dae = m.dae
    f = dae.functions()["alg"]
    x = np.zeros(dae.nx)

    def g(**v):
        z = np.zeros(dae.nz)
        for k, val in v.items():
            z[dae.iz(k)] = val
        return np.array(f(x, z, [0.0])).ravel()

    p = P
    assert g(ux=1.0)[dae.z_names.index("ux")] == pytest.approx(p.gamma + p.eta)
    assert g(uy=1.0)[dae.z_names.index("uy")] == pytest.approx(1.0 + p.eta)
    # moment about the joint for a pure rotation: tail 1/3 + cargo eta_rot + eta rho^2
    assert g(phidot=1.0)[dae.z_names.index("phidot")] == pytest.approx(1 / 3 + p.eta_rot + p.eta * p.rho**2)


def test_dae_contract_and_names():
    for cls, drive, extra_x, extra_z in [(NonlinearExternalSwimmer, "angle", (), ()),
                                         (NonlinearExternalSwimmer, "torque", ("phi",), ("phidot",)),
                                         (NonlinearInternalSwimmer, "angle", ("phi",), ("phidot",)),
                                         (NonlinearInternalSwimmer, "torque", ("alpha", "phi"), ("phidot", "alphadot"))]:
        m = cls(P, drive, modes=3)
        dae = m.dae
        assert dae.x_names == ("c0", "c1", "c2") + extra_x + ("Qx", "Qy")
        assert dae.z_names == ("ux", "uy") + extra_z + ("cdot0", "cdot1", "cdot2")
        dae.algebraic_solution()  # raises unless the balances are affine in the velocities
        assert m.describe()["model"] == "nonlinear"


# ---------------------------------------------------------------- solvers
def test_mapped_orbit_equals_the_generic_collocation_orbit_and_time_stepping():
    m = NonlinearExternalSwimmer(P, modes=4, n_quad=8)
    gait = Sinusoid(1.0)
    a = mapped_collocation_orbit(m, gait, intervals=8)
    b = periodic_orbit(m, gait, intervals=8)  # swimoc.solvers, unchanged
    assert np.allclose(a.dQ, b.dQ, rtol=0, atol=1e-12)
    assert np.allclose(a.torque, b.torque, rtol=0, atol=1e-10)
    sim = simulate(m, gait, periods=4, steps_per_period=24)
    assert np.allclose(sim.dQ_per_cycle[-1], a.dQ, rtol=0, atol=2e-4 * abs(a.dQ[0]))


def test_internal_torque_drive_reproduces_angle_drive():
    """Drive the hinge by the torque the angle drive needed: the same orbit comes back."""
    from swimoc.gaits.spline import PeriodicSpline

    pa = Params.paper(0.2, 0.7)
    ang = nonlinear_orbit(NonlinearInternalSwimmer(pa, "angle", modes=5), Sinusoid(0.6, offset=0.3), intervals=16,
                          estimate_error=False)
    tau = PeriodicSpline(ang.t[:-1], ang.torque[:-1])
    tor = nonlinear_orbit(NonlinearInternalSwimmer(pa, "torque", modes=5), tau, intervals=16, estimate_error=False)
    assert np.max(np.abs(tor.sample("alpha") - ang.sample("alpha"))) < 2e-3
    assert tor.dphi == pytest.approx(ang.dphi, rel=2e-2)


def test_error_estimate_bounds_the_error():
    m = NonlinearExternalSwimmer(Params.paper(0.15, 10.0), modes=6)
    gait = Sinusoid(1.0)
    o = nonlinear_orbit(m, gait, intervals=16)
    ref = mapped_collocation_orbit(NonlinearExternalSwimmer(Params.paper(0.15, 10.0), modes=10), gait, intervals=32)
    err = np.max(np.abs(o.dQ - ref.dQ)) / np.max(np.abs(ref.dQ))
    assert err <= o.convergence["error_estimate"] < 1e-3


# ------------------------------------------------ small-deflection agreement
@pytest.mark.parametrize("swimmer, drive, gait, angle", [("external", "angle", Sinusoid(1e-3), "torque"),
                                                         ("external", "torque", Sinusoid(4e-3), "phi"),
                                                         ("internal", "angle", Sinusoid(1e-3, offset=0.5), "torque"),
                                                         ("internal", "torque", Sinusoid(3e-3), "alpha")])
def test_small_deflection_dynamics_equals_the_linear_model(swimmer, drive, gait, angle):
    """At amplitude 1e-3 the tail tip, the torque and the joint velocity are the linear model's to O(A^2).

    Both on the same collocation grid (same K, degree); the tangent-angle space is the
    derivative of the linear Galerkin space, so the linearised equations are the same.
    """
    pa = Params.paper(0.2, 0.7)
    lin_cls, nl_cls = (ExternalSwimmer, NonlinearExternalSwimmer) if swimmer == "external" else \
        (InternalSwimmer, NonlinearInternalSwimmer)
    lin = periodic_orbit(lin_cls(pa, drive, 6), gait, method="collocation", intervals=16)
    nl = mapped_collocation_orbit(nl_cls(pa, drive, modes=5), gait, intervals=16)
    for name in ("tip", "uy", angle):
        a, b = np.asarray(nl.sample(name)), np.asarray(lin.sample(name))
        assert np.max(np.abs(a - b)) < 1e-5 * np.max(np.abs(b)), name


# ------------------------------------------------------------ registry, CLI
def test_registered_for_both_swimmers_and_cli_reports_an_error_estimate(capsys):
    import json

    from swimoc import registry
    from swimoc.cli import main

    for name, cls in (("external", NonlinearExternalSwimmer), ("internal", NonlinearInternalSwimmer)):
        assert "nonlinear" in registry.model_names(name)
        assert isinstance(registry.make_model(name, P, "torque", 4, model="nonlinear"), cls)
    assert main(["simulate", "external", "--model", "nonlinear", "--rho", "0.15", "--eps", "10", "--modes", "6",
                 "--intervals", "16", "--gait", "sine:amplitude=1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["model"] == "nonlinear" and 0 < out["error_estimate"] < 1e-3
    ref = mapped_collocation_orbit(NonlinearExternalSwimmer(Params.paper(0.15, 10.0), modes=10), Sinusoid(1.0),
                                   intervals=32).dQ
    assert abs(out["dQ"][0] - ref[0]) <= out["error_estimate"] * abs(ref[0])


def test_external_torque_with_nonzero_mean_turns_the_cargo_at_the_rigid_rate():
    """A torque mean m turns the cargo by dphi = m / T0 per cycle as eps -> 0 (T0: the swimmer's rotational
    resistance, swimoc.theory.external.T0); the orbit is not rejected (the nonlinear tail's zero-rotation
    torques have nonzero means in general)."""
    from swimoc.gaits import parse_gait_spec
    from swimoc.theory.external import T0

    p = Params.paper(0.15, 0.05)
    m = NonlinearExternalSwimmer(p, "torque", modes=3)
    o = mapped_collocation_orbit(m, parse_gait_spec("expr:0.3 + 0.5*sin(2*pi*t)"), intervals=16)
    assert o.dphi == pytest.approx(0.3 / T0(p), rel=1e-4)
