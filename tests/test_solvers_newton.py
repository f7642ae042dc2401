"""The condensed Newton's fast paths (issue #11) solve the same equations as the plain ones.

Plain references: a dense solve of each interval's whole stage system,
assembled independently from the collocation residuals (no elimination of
the algebraic unknowns, no [core; quadrature] split), full Jacobians at every
iterate (no residual-only check), the monodromy from the Jacobians at the
solution, and no algebraic projection of a cold start.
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
    from swimoc.solvers.newton_stage import quadrature_states

    p = Params.paper(0.2, 0.7)
    names = lambda m: [m.dae.x_names[i] for i in quadrature_states(m.dae)]  # noqa: E731
    assert names(InternalSwimmer(p, "angle", 5)) == ["phi", "Qx", "Qy"]
    assert names(InternalSwimmer(p, "torque", 5)) == ["phi", "Qx", "Qy"]  # alpha feeds back: not quadrature
    assert names(ExternalSwimmer(p, "angle", 5)) == ["Qx", "Qy"]


def _dense_interval_steps(model, scheme, xs, Xst, Zst, u):
    """Reference Newton step of every interval: the whole stage system, assembled and solved densely.

    From :func:`swimoc.solvers.collocation.collocation_residuals` and CasADi's Jacobians of them in
    the stage unknowns ``V = (X_1..X_d, Z_1..Z_d)`` and the start ``x0``: ``dV = a + S dx0`` with
    ``a = -Jv^-1 R``, ``S = -Jv^-1 Jx``.  Returns ``R, a, S, cond(Jv)`` per interval (DAE order).
    """
    import casadi as ca

    from swimoc.solvers.collocation import collocation_residuals, dae_callables

    dae, psym = model.parametric_dae()
    d, nx, nz, nu, K = scheme.degree, dae.nx, dae.nz, dae.nu, xs.shape[1]
    ode, alg = dae_callables(dae, psym)
    x0 = ca.SX.sym("x0", nx)
    X = [ca.SX.sym(f"X{j}", nx) for j in range(d)]
    Z = [ca.SX.sym(f"Z{j}", nz) for j in range(d)]
    U = ca.SX.sym("U", nu, d)
    res, _ = collocation_residuals(ode, alg, scheme, 1.0 / K, x0, X, Z, [U[:, j] for j in range(d)])
    R, V = ca.vertcat(*res), ca.vertcat(*X, *Z)
    f = ca.Function("ref", [x0, V, U, psym], [R, ca.jacobian(R, V), ca.jacobian(R, x0)])
    out = []
    for k in range(K):
        Vk = np.concatenate([Xst[:, k * d:(k + 1) * d].T.ravel(), Zst[:, k * d:(k + 1) * d].T.ravel()])
        Rk, Jv, Jx = (np.array(v, dtype=float) for v in f(xs[:, k], Vk, u[:, k * d:(k + 1) * d],
                                                          model.param_values()))
        out.append((Rk.ravel(), -np.linalg.solve(Jv, Rk.ravel()), -np.linalg.solve(Jv, Jx), np.linalg.cond(Jv)))
    return out


@pytest.mark.parametrize("drive,dense_quadrature", [("angle", False), ("torque", False), ("angle", True)])
def test_structured_stage_elimination_equals_the_dense_stage_solve(drive, dense_quadrature):
    """Algebraic unknowns eliminated per stage, quadrature states by substitution: the dense step exactly."""
    model = InternalSwimmer(Params.paper(0.2, 0.7), drive, 5)
    s = _solver(model)
    if dense_quadrature:  # the fallback for quadrature states that feed back on themselves
        s._sweeps = None
    K, d, nx, nz, ncx = s.K, s.d, s.nx, s.nz, s.ncx
    scheme = CollocationScheme(3, "radau")
    rng = np.random.default_rng(2)
    xs, X, Z = rng.normal(scale=0.1, size=(nx, K)), rng.normal(scale=0.1, size=(nx, K * d)), \
        rng.normal(scale=0.1, size=(nz, K * d))
    t = (np.arange(K)[:, None] / K + scheme.tau[None, 1:] / K).ravel()
    u = model.inputs(Sinusoid(0.5, offset=0.2), t)
    o = s.order
    with s._lock:
        s._load(u, model.param_values())
        res, Rf, Rg, e, close, J = s._evaluate(xs.T[:, o].copy(), X.T[:, o].copy(), Z.T.copy(), np.zeros(nx))
    dX, dZ, M, Ea = s._condense(Rf, Rg, J)
    ref = _dense_interval_steps(model, scheme, xs, X, Z, u)
    inv = s.inv
    for k, (R, a, S, cond) in enumerate(ref):
        # residual rows per stage: the nx rates, then the nz algebraic rows
        Rref = R.reshape(d, nx + nz)
        np.testing.assert_allclose(Rf[k][:, inv], Rref[:, :nx], rtol=0, atol=1e-13 * np.abs(R).max())
        np.testing.assert_allclose(Rg.reshape(K, d, nz)[k], Rref[:, nx:], rtol=0, atol=1e-13 * np.abs(R).max())
        aX, aZ = a[:d * nx].reshape(d, nx), a[d * nx:].reshape(d, nz)
        SX, SZ = S[:d * nx].reshape(d, nx, nx), S[d * nx:].reshape(d, nz, nx)
        # two backward-stable solves of the same system agree to about cond(Jv) eps
        rel = cond * np.finfo(float).eps
        tol_a, tol_S = rel * np.abs(a).max(), rel * np.abs(S).max()
        np.testing.assert_allclose(dX[k, :, inv, 0].T, aX, rtol=0, atol=tol_a)
        np.testing.assert_allclose(dZ[k, :, :, 0], aZ, rtol=0, atol=tol_a)
        np.testing.assert_allclose(dX[k, :, inv][:, :, 1:][:, :, inv].transpose(1, 0, 2), SX, rtol=0, atol=tol_S)
        np.testing.assert_allclose(dZ[k, :, :, 1:], SZ[:, :, o[:ncx]], rtol=0, atol=tol_S)
        assert np.all(np.abs(SZ[:, :, o[ncx:]]) <= tol_S)  # the algebraic unknowns ignore the quadrature starts
        # the interval map (Radau: the last stage is the interval end)
        np.testing.assert_allclose(M[k][np.ix_(inv, inv)], SX[-1], rtol=0, atol=tol_S)


def test_nilpotency_index_of_the_quadrature_block():
    import casadi as ca

    from swimoc.solvers.newton_stage import nilpotency_index

    chain = ca.Sparsity.triplet(3, 3, [1, 2], [0, 1])  # x2 <- x1 <- x0: three substitution passes
    assert nilpotency_index(chain, 3) == 3
    assert nilpotency_index(ca.Sparsity.triplet(3, 3, [1, 2], [0, 0]), 3) == 2  # Q <- phi
    assert nilpotency_index(ca.Sparsity(3, 3), 3) == 1
    assert nilpotency_index(ca.Sparsity.triplet(2, 2, [0, 1], [1, 0]), 2) is None  # a cycle
    assert nilpotency_index(ca.Sparsity.triplet(2, 2, [1], [1]), 2) is None  # depends on itself


def test_fast_paths_leave_the_orbit_unchanged(monkeypatch):
    """Residual-only final checks, the reused monodromy and the projected cold start: the same orbit."""
    import swimoc.solvers.periodic_newton as pn

    model = InternalSwimmer(Params.paper(0.2, 0.7), "angle", 6)
    gait = Sinusoid(1.2, offset=-0.2)
    ev, kinds = pn.CondensedNewton._evaluate, []
    monkeypatch.setattr(pn.CondensedNewton, "_evaluate", lambda self, *a: kinds.append(not a[4]) or ev(self, *a))
    fast = periodic_orbit(model, gait, intervals=16)
    assert any(kinds)  # residual-only checks were used
    monkeypatch.setattr(pn.CondensedNewton, "_evaluate", ev)
    monkeypatch.setattr(pn, "PREDICT_SAFETY", np.inf)  # full Jacobians at every point
    monkeypatch.setattr(pn, "PREDICT_SAFETY_WITHOUT_MONODROMY", np.inf)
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


def test_compiled_stage_functions_equal_the_virtual_machine(monkeypatch):
    """The C-compiled stage functions (swimoc.solvers.jit) evaluate the same numbers as CasADi's VM."""
    import swimoc.solvers.jit as jit
    from swimoc.solvers.newton_stage import StageFunctions, stage_functions

    model = InternalSwimmer(Params.paper(0.2, 0.7), "angle", 5)
    dae, psym = model.parametric_dae()
    fast = stage_functions(dae, psym)
    if not fast.compiled:
        pytest.skip(f"stage functions not compiled here ({jit.STATUS})")
    monkeypatch.setattr(jit, "ENABLED", False)
    vm = StageFunctions(dae, psym)
    assert not vm.compiled
    rng = np.random.default_rng(3)
    args = [rng.normal(scale=0.3, size=vm.jac.size_in(i)) for i in range(vm.jac.n_in())]
    args[3] = model.param_values()
    args[4] = np.asarray(vm.pfun(args[3]), dtype=float)
    for fn_fast, fn_vm in ((fast.jac, vm.jac), (fast.res, vm.res)):
        for a, b in zip(fn_fast.call(args), fn_vm.call(args)):
            a, b = np.array(a, dtype=float), np.array(b, dtype=float)
            np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-14 * max(1.0, np.abs(b).max()))


def test_solve_without_casadi_buffers_gives_the_same_orbit():
    """The ordinary CasADi call (no buffer interface, e.g. an older CasADi) gives the buffered solve's numbers."""
    model = InternalSwimmer(Params.paper(0.2, 0.7), "angle", 5)
    s = _solver(model)
    K, d, nx, nz = s.K, s.d, s.nx, s.nz
    scheme = CollocationScheme(3, "radau")
    t = (np.arange(K)[:, None] / K + scheme.tau[None, 1:] / K).ravel()
    u = model.inputs(Sinusoid(0.9, offset=-0.2), t)
    args = (np.zeros((nx, K)), np.zeros((nx, K * d)), np.zeros((nz, K * d)), u, model.param_values(), np.zeros(nx),
            1e-10, 30)
    ref = s.solve(*args, project=model.dae.algebraic_solution())
    s._buffers = {"jac": None, "res": None}
    got = s.solve(*args, project=model.dae.algebraic_solution())
    assert got["iters"] == ref["iters"] and got["res"] <= 1e-10
    for key in ("xs", "Xst", "Zst"):
        np.testing.assert_allclose(got[key], ref[key], rtol=0, atol=1e-14 * np.abs(ref[key]).max())
    np.testing.assert_allclose(got["monodromy"](), ref["monodromy"](), rtol=0, atol=1e-12)
