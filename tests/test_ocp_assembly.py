"""The block-assembled NLP derivatives (swimoc.ocp.assembly) against CasADi's AD of the whole NLP graph.

The phase NLPs hand IPOPT a constraint Jacobian and a Lagrangian Hessian gathered from per-block
derivatives; here both are compared, entry by entry and structurally, with CasADi's own derivatives of
the assembled NLP's expression graph, at random points (no IPOPT run).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.ocp.assembly import Block, Kernel, assemble


def _reference(solver, n_w: int, n_g: int, n_p: int):
    """Jacobian and upper-triangular Lagrangian Hessian by CasADi's AD of ``nlp_f``/``nlp_g``."""
    x, p = ca.MX.sym("x", n_w), ca.MX.sym("p", n_p)
    lf, lg = ca.MX.sym("lf"), ca.MX.sym("lg", n_g)
    f = solver.get_function("nlp_f")(x, p)
    g = solver.get_function("nlp_g")(x, p)
    J = ca.Function("J", [x, p], [ca.jacobian(g, x)])
    H = ca.Function("H", [x, p, lf, lg], [ca.triu(ca.hessian(lf * f + ca.dot(lg, g), x)[0])])
    return J, H


def _compare(solver, n_w: int, n_g: int, n_p: int, x0: np.ndarray, p0: np.ndarray, rng) -> None:
    J_ref, H_ref = _reference(solver, n_w, n_g, n_p)
    lf, lg = 0.7, rng.standard_normal(n_g)
    J = solver.get_function("nlp_jac_g")(x0, p0)[1]
    H = solver.get_function("nlp_hess_l")(x0, p0, lf, lg)
    Jr, Hr = J_ref(x0, p0), H_ref(x0, p0, lf, lg)
    for A, B in ((J, Jr), (H, Hr)):
        a, b = np.array(ca.densify(A)), np.array(ca.densify(B))
        assert np.max(np.abs(a - b)) <= 1e-11 * max(np.max(np.abs(b)), 1.0)
        # the assembled pattern holds every structural nonzero of the reference (nothing dropped)
        nz_b = np.abs(b) > 0
        assert np.all(np.array(ca.DM(A.sparsity(), 1))[nz_b] == 1)


def test_toy_blocks_with_shared_unknowns():
    """A chain r_k = x_{k+1} - c_k x_k^2 sin(x_k) over 6 columns sharing x_k, and an ends block with the
    objective: the summed Hessian entries on the shared unknowns and the Jacobian are CasADi's."""
    n = 6
    xk, xn, c, p = ca.SX.sym("xk"), ca.SX.sym("xn"), ca.SX.sym("c"), ca.SX.sym("p", 2)
    chain = Block(Kernel(ca.vertcat(xk, xn), c, p, ca.vertcat(xn - c * xk**2 * ca.sin(xk), xk * xn)),
                  np.vstack([np.arange(n), np.arange(1, n + 1)]), np.linspace(0.5, 1.5, n)[None, :])
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    ends = Block(Kernel(ca.vertcat(a, b), ca.SX(0, 1), p, a * b - p[0], p[1] * a**2 * b + ca.exp(a - b)),
                 np.array([[0], [n]]), np.zeros((0, 1)))
    nlp, derivs = assemble([chain, ends], n + 1, 2)
    solver = ca.nlpsol("toy", "ipopt", nlp, dict(derivs, ipopt={"print_level": 0, "sb": "yes"}, print_time=False))
    rng = np.random.default_rng(1)
    _compare(solver, n + 1, 2 * n + 1, 2, rng.standard_normal(n + 1), np.array([0.3, 1.7]), rng)


def test_block_index_must_be_distinct_per_column():
    x = ca.SX.sym("x", 2)
    bad = Block(Kernel(x, ca.SX(0, 1), ca.SX.sym("p", 0), x[0] * x[1]), np.array([[0], [0]]), np.zeros((0, 1)))
    with pytest.raises(ValueError, match="distinct"):
        assemble([bad], 2, 0)


@pytest.mark.parametrize("swimmer,objective,formulation", [("external", "thrust", "torque"),
                                                           ("internal", "turn", "angle")])
def test_phase_nlp_derivatives_match_casadi(swimmer, objective, formulation):
    """Both formulations of a small phase NLP (3 modes, 4 phases, 2 intervals per phase; the angle
    formulation adds the left-end algebraics and the torque bound rows)."""
    from swimoc.ocp.formulation import Formulation
    from swimoc.ocp.options import IpoptOptions
    from swimoc.ocp.phase_nlp import PhaseNLP, Scales

    p = Params.paper(0.15, 0.4) if swimmer == "external" else Params.paper(0.2, 0.7)
    problem = GaitOCP(swimmer, p, objective, tau_max=0.05, nodes=3)
    form = Formulation.build(problem, formulation, 3)
    rng = np.random.default_rng(2)
    ref = {n: 0.1 + rng.random(8) for n in form.names + form.z_names}
    nlp = PhaseNLP(problem, form, 4, 2, 3, 1.5, Scales.from_samples(form, ref, 0.05), IpoptOptions())
    x0 = rng.standard_normal(nlp.n_w)
    x0[nlp.layout.offsets["H"]:] = 0.25
    _compare(nlp.solver, nlp.n_w, nlp.n_g, 3, x0, np.array([0.02, 1.0, 1e-3]), rng)


def test_shared_interval_kernel_gives_the_fresh_build():
    """A phase NLP whose interval kernel comes from another NLP of the search (another mesh and phase
    count, the same formulation and scales) has the values and derivatives of a fresh build."""
    from swimoc.ocp.formulation import Formulation
    from swimoc.ocp.options import IpoptOptions
    from swimoc.ocp.phase_nlp import PhaseNLP, Scales

    problem = GaitOCP("external", Params.paper(0.15, 0.4), "thrust", tau_max=0.05, nodes=3)
    form = Formulation.build(problem, "torque", 3)
    rng = np.random.default_rng(3)
    scales = Scales.from_samples(form, {n: 0.1 + rng.random(8) for n in form.names + form.z_names}, 0.05)
    kernels: dict = {}
    PhaseNLP(problem, form, 2, 2, 3, 1.5, scales, IpoptOptions(), kernels=kernels)
    assert len(kernels) == 1
    shared = PhaseNLP(problem, form, 4, 3, 3, 1.2, scales, IpoptOptions(), kernels=kernels)
    fresh = PhaseNLP(problem, form, 4, 3, 3, 1.2, scales, IpoptOptions())
    assert len(kernels) == 1 and shared.n_g == fresh.n_g
    x0 = rng.standard_normal(fresh.n_w)
    x0[fresh.layout.offsets["H"]:] = 0.25
    p0, lg = np.array([0.02, 1.0, 1e-3]), rng.standard_normal(fresh.n_g)
    for name, args in (("nlp_g", (x0, p0)), ("nlp_jac_g", (x0, p0)), ("nlp_hess_l", (x0, p0, 0.7, lg))):
        a = shared.solver.get_function(name)(*args)
        b = fresh.solver.get_function(name)(*args)
        a, b = (a if isinstance(a, (list, tuple)) else [a]), (b if isinstance(b, (list, tuple)) else [b])
        for u, v in zip(a, b):
            assert u.sparsity() == v.sparsity()
            assert np.array_equal(np.array(ca.densify(u)), np.array(ca.densify(v)))
    np.testing.assert_array_equal(shared.lbg, fresh.lbg)
    np.testing.assert_array_equal(shared.ubg, fresh.ubg)


def test_search_integrates_each_control_once_per_modes():
    """The search's shooting cache (swimoc.ocp.shooting.shoot_cached): the same control at the same modes is
    integrated once; a tighter tolerance continues Newton from the stored orbit's start; another control or
    other modes integrate anew."""
    from types import SimpleNamespace

    from swimoc.ocp.shooting import shoot_cached as _shot

    calls = []

    class FakeShooting:
        def orbit(self, edges, controls, x0, max_newton, tol):
            calls.append((tuple(controls), dict(x0), tol))
            return SimpleNamespace(periodicity_residual=tol / 10, samples={"a": np.array([len(calls), 0.0])})

    nlp = SimpleNamespace(form=SimpleNamespace(kind="angle"))
    shooters = {("angle", 4): FakeShooting(), ("angle", 8): FakeShooting()}
    u = {"edges": np.array([0.0, 0.5, 1.0]), "controls": np.array([1.0, -1.0]), "samples": {"a": np.array([7.0])}}
    first = _shot(shooters, None, nlp, 4, u, tol=1e-9)
    assert _shot(shooters, None, nlp, 4, u, tol=1e-9) is first and len(calls) == 1
    tight = _shot(shooters, None, nlp, 4, u, tol=1e-12)
    assert len(calls) == 2 and calls[-1][1] == {"a": 1.0} and tight is not first  # from the stored start
    assert _shot(shooters, None, nlp, 4, u, tol=1e-11) is tight and len(calls) == 2
    _shot(shooters, None, nlp, 8, u, tol=1e-9)
    _shot(shooters, None, nlp, 4, dict(u, controls=np.array([1.0, -0.5])), tol=1e-9)
    assert len(calls) == 4 and calls[-1][1] == {"a": 7.0}


def test_refinement_skips_screened_optima_that_cannot_catch_up():
    """A screened optimum more than PRUNE_GAP below the best, even with its own mesh error
    (|objective - exact|) added, is not refined; one within reach is; the best always is."""
    from types import SimpleNamespace

    from swimoc.ocp.search import PRUNE_GAP, _worth_refining

    def cand(J, Jx):
        return SimpleNamespace(objective=J, exact_objective=Jx, score=Jx)

    best = cand(1.02, 1.0)
    near = cand(0.95, 0.93)              # reach 0.97 >= 0.9
    far = cand(0.85, 0.84)               # reach 0.86 < 0.9
    rough = cand(0.87, 0.80)             # reach 0.94: its mesh error keeps it in
    assert PRUNE_GAP == 0.10
    assert _worth_refining([best, near, far, rough]) == [best, near, rough]
    assert _worth_refining([far]) == [far]
