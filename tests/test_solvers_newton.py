"""The condensed Newton's fast paths (issue #11) solve the same equations as the plain ones.

Plain references: a dense solve of each interval's whole stage system (no
[core; quadrature] split), full Jacobians at every iterate (no residual-only
check), the monodromy from the Jacobians at the solution, and no algebraic
projection of a cold start.
"""

from __future__ import annotations

import numpy as np
import pytest

from swimoc import ExternalSwimmer, InternalSwimmer, Params, Sinusoid, periodic_orbit
from swimoc.solvers.collocation import CollocationScheme


def _solver(model, K=8):
    from swimoc.solvers.periodic_newton import CondensedNewton

    dae, psym = model.parametric_dae()
    return CondensedNewton(dae, psym, CollocationScheme(3, "radau"), K)


def test_quadrature_states_are_the_ones_nothing_else_depends_on():
    from swimoc.solvers.periodic_newton import _quadrature_states

    p = Params.paper(0.2, 0.7)
    names = lambda m: [m.dae.x_names[i] for i in _quadrature_states(m.dae)]  # noqa: E731
    assert names(InternalSwimmer(p, "angle", 5)) == ["phi", "Qx", "Qy"]
    assert names(InternalSwimmer(p, "torque", 5)) == ["phi", "Qx", "Qy"]  # alpha feeds back: not quadrature
    assert names(ExternalSwimmer(p, "angle", 5)) == ["Qx", "Qy"]


@pytest.mark.parametrize("drive", ["angle", "torque"])
def test_block_triangular_condensation_equals_the_dense_stage_solve(drive):
    model = InternalSwimmer(Params.paper(0.2, 0.7), drive, 5)
    s = _solver(model)
    K, d, nx, nz = s.K, s.d, s.nx, s.nz
    rng = np.random.default_rng(2)
    xs, X, Z = rng.normal(scale=0.1, size=(nx, K)), rng.normal(scale=0.1, size=(nx, K * d)), \
        rng.normal(scale=0.1, size=(nz, K * d))
    tau = np.asarray(CollocationScheme(3, "radau").tau)
    t = (np.arange(K)[:, None] / K + tau[None, 1:] / K).ravel()
    u = model.inputs(Sinusoid(0.5, offset=0.2), t)
    res, R, e, close, x_end, A = s._evaluate(xs, X, Z, u, model.param_values(), np.zeros(nx))
    assert s.nq > 0 and np.all(A[:, :s.nc, s.nc:] == 0.0)  # block lower triangular in this order
    a, S, M, Ea = s._condense(R, e, A)
    rhs = np.concatenate([-R[:, :, None], -np.broadcast_to(s.Bx, (K,) + s.Bx.shape)], axis=2)
    ref = np.linalg.solve(A, rhs)  # the whole stage system of every interval
    np.testing.assert_allclose(a, ref[:, :, 0], rtol=0, atol=1e-12 * np.abs(ref[:, :, 0]).max())
    np.testing.assert_allclose(S, ref[:, :, 1:], rtol=0, atol=1e-12 * np.abs(ref[:, :, 1:]).max())
    # the Jacobian scatter: the stage rows against finite differences of the residual
    h, col = 1e-5, int(s.iperm[1 * nx + 0])  # stage 1 of interval 0, state 0, in the solver's order
    Rpm = []
    for sign in (1.0, -1.0):
        X2 = X.copy()
        X2[0, 1] += sign * h
        Rpm.append(s._evaluate(xs, X2, Z, u, model.param_values(), np.zeros(nx), False)[1][0])
    fd = (Rpm[0] - Rpm[1]) / (2 * h)  # central difference: error O(h^2)
    np.testing.assert_allclose(fd, A[0, :, col], rtol=0, atol=1e-7 * np.abs(A[0, :, col]).max())


def test_fast_paths_leave_the_orbit_unchanged(monkeypatch):
    """Residual-only final checks, the reused monodromy and the projected cold start: the same orbit."""
    import swimoc.solvers.periodic_newton as pn

    model = InternalSwimmer(Params.paper(0.2, 0.7), "angle", 6)
    gait = Sinusoid(1.2, offset=-0.2)
    ev, kinds = pn.CondensedNewton._evaluate, []
    monkeypatch.setattr(pn.CondensedNewton, "_evaluate", lambda self, *a: kinds.append(a[6:] == (False,)) or ev(self, *a))
    fast = periodic_orbit(model, gait, intervals=16)
    assert any(kinds)  # residual-only checks were used
    monkeypatch.setattr(pn.CondensedNewton, "_evaluate", ev)
    monkeypatch.setattr(pn, "PREDICT_SAFETY", np.inf)  # full Jacobians at every point
    monkeypatch.setattr(pn, "MONODROMY_RESIDUAL", -1.0)  # the monodromy at the solution
    orig = pn.CondensedNewton.solve
    monkeypatch.setattr(pn.CondensedNewton, "solve", lambda self, *a, project=None, **k: orig(self, *a, **k))
    plain = periodic_orbit(model, gait, intervals=16)
    np.testing.assert_allclose(fast.dQ, plain.dQ, rtol=0, atol=1e-12 * np.linalg.norm(plain.dQ))
    assert fast.dphi == pytest.approx(plain.dphi, rel=1e-10, abs=1e-15)
    assert fast.error_estimate == pytest.approx(plain.error_estimate, rel=1e-3)
    np.testing.assert_allclose(np.sort(np.abs(fast.floquet_multipliers)), np.sort(np.abs(plain.floquet_multipliers)),
                               rtol=1e-8, atol=1e-14)
    assert fast.stable == plain.stable and fast.residual <= 1e-10
