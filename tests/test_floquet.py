"""Floquet multipliers of periodic orbits, against independent computations."""

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

import casadi as ca

from swimoc import ExternalSwimmer, InternalSwimmer, Params, Sinusoid, periodic_orbit
from swimoc.cli import main


def _dominant(m, k):
    m = np.asarray(m)
    return m[np.argsort(-np.abs(m))][:k]


def test_external_multipliers_are_exp_A_and_collocation_agrees():
    """LTI core: the monodromy is expm(A); the collocation scheme's monodromy converges to it."""
    p = Params.paper(0.15, 20.0)  # large eps: slow tail modes, multipliers of order one
    model = ExternalSwimmer(p, "torque", 4)
    spec = periodic_orbit(model, Sinusoid(1.0))
    A = model.dae.core.reduced()[0]
    ref = _dominant(np.linalg.eigvals(scipy.linalg.expm(A)), 2)
    assert spec.neutral == {"mean_angle (phi)": 1.0}
    assert spec.floquet_multipliers[0] == 1.0
    rest = spec.floquet_multipliers[1:]
    assert np.allclose(_dominant(rest, 2), ref, rtol=1e-10, atol=1e-14)
    col = periodic_orbit(model, Sinusoid(1.0), method="collocation", intervals=32, guess=spec)
    assert col.neutral == spec.neutral
    assert np.allclose(_dominant(col.floquet_multipliers[1:], 2), ref, rtol=1e-7, atol=1e-12)
    assert spec.stable and col.stable
    assert 0.01 < abs(ref[0]) < 0.99  # a non-trivial check


def test_internal_torque_multipliers_match_variational_equation():
    """Internal torque drive: eigenvalues of the monodromy from a fine time stepping of the variational equation."""
    p = Params.paper(0.2, 2.0)
    model = InternalSwimmer(p, "torque", 3)
    gait = Sinusoid(0.5)
    orbit = periodic_orbit(model, gait, intervals=32)
    dae = model.dae
    f = dae.algebraic_solution().ode  # explicit ODE x' = f(x, u)
    x, u = ca.SX.sym("x", dae.nx), ca.SX.sym("u", dae.nu)
    J = ca.Function("J", [x, u], [ca.jacobian(f(x, u), x)])
    per = [i for i, q in enumerate(dae.periodic) if q]
    n = dae.nx

    def rhs(t, y):
        uu = model.inputs(gait, np.array([t]))[:, 0]
        xx = y[:n]
        Phi = y[n:].reshape(n, n)
        return np.concatenate([np.array(f(xx, uu)).ravel(), (np.array(J(xx, uu)) @ Phi).ravel()])

    def jac(t, y):  # Newton matrix of the implicit integrator (the second-derivative coupling left out)
        Jx = np.array(J(y[:n], model.inputs(gait, np.array([t]))[:, 0]))
        return scipy.linalg.block_diag(Jx, np.kron(Jx, np.eye(n)))

    y0 = np.concatenate([orbit.trajectory.x[:, 0], np.eye(n).ravel()])
    sol = solve_ivp(rhs, (0.0, 1.0), y0, method="Radau", jac=jac, rtol=1e-10, atol=1e-12)
    assert np.allclose(sol.y[:n, -1][per], orbit.trajectory.x[per, -1], atol=1e-7)
    M = sol.y[n:, -1].reshape(n, n)[np.ix_(per, per)]
    ref = _dominant(np.linalg.eigvals(M), 2)
    got = _dominant(orbit.floquet_multipliers, 2)
    assert orbit.neutral == {}
    assert np.allclose(got, ref, rtol=1e-6, atol=1e-9), (got, ref)
    assert orbit.stable == bool(np.max(np.abs(ref)) < 1)


def test_angle_drive_orbits_are_stable_and_json_reports_multipliers(capsys):
    rc = main(["simulate", "internal", "--rho", "0.2", "--eps", "0.7", "--gait", "sine:amplitude=0.8,offset=-0.3",
               "--json"])
    import json

    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["stable"] is True and out["status"] == "success"
    mult = np.array(out["floquet_multipliers"])
    assert mult.shape[1] == 2 and np.max(np.hypot(mult[:, 0], mult[:, 1])) < 1
    assert out["error_estimate"] <= out["error_detail"]["tol"]
