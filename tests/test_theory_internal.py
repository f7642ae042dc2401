"""Tests of the first-order theory of the internally actuated swimmer (swimoc.theory.internal).

Independent checks used here:

* the printed matrix (M) typed in from the paper;
* direct numerical solves of the leading- and first-order problems (beam BVP by
  ``scipy.integrate.solve_bvp`` with the balances (int2)-(int4) as boundary
  conditions, no closed forms, no ``M``; ``p1_alpha`` and ``dB/dalpha`` by finite
  differences);
* a fully symbolic re-derivation with sympy from the expanded equations
  (skipped if sympy is absent);
* the Stokes-area form (``swimoc.theory.stokes.area_integral``) against the time
  line integral;
* a direct simulation of the reduced model (int1)-(int4) at small eps.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_bvp, solve_ivp

from swimoc.params import Params
from swimoc.theory.internal import InternalTheory

TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------------------- gaits
def sinus(astar: float, amp: float, phase: float = 0.0):
    """alpha = a* + A sin(2 pi t + phase), exact derivatives."""

    def g(t, derivative=0):
        t = np.asarray(t, dtype=float)
        if derivative == 0:
            return astar + amp * np.sin(TWO_PI * t + phase)
        return amp * TWO_PI**derivative * np.sin(TWO_PI * t + phase + derivative * math.pi / 2)

    return g


def modulated(astar: float, amp: float, m: float):
    """alpha = a* + A sin(2 pi t + m cos(2 pi t)); for A, m > 0 it is fast where alpha < a*."""

    def g(t, derivative=0):
        t = np.asarray(t, dtype=float)
        w = TWO_PI * t
        th = w + m * np.cos(w)
        d1 = TWO_PI * (1.0 - m * np.sin(w))
        d2 = -m * TWO_PI**2 * np.cos(w)
        d3 = m * TWO_PI**3 * np.sin(w)
        s, c = np.sin(th), np.cos(th)
        if derivative == 0:
            return astar + amp * s
        if derivative == 1:
            return amp * c * d1
        if derivative == 2:
            return amp * (-s * d1**2 + c * d2)
        if derivative == 3:
            return amp * (-c * d1**3 - 3.0 * s * d1 * d2 + c * d3)
        raise ValueError("derivative must be 0..3")

    return g


def shifted(g, tau: float):
    return lambda t, derivative=0: g(np.asarray(t, dtype=float) + tau, derivative=derivative)


@pytest.fixture(scope="module")
def p():
    return Params.paper(0.2, 0.7)


@pytest.fixture(scope="module")
def th(p):
    return InternalTheory(p)


ALPHAS = np.array([-1.4, -0.9, -0.3, 0.0, 0.2, 0.5, 1.1, 1.5])


def rot(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


# ----------------------------------------------------------------------- leading order
def test_M_symmetric_and_matches_printed(th, p):
    eta, g, rho, er = p.eta, p.gamma, p.rho, p.eta_rot
    M = th.M(ALPHAS)
    assert M.shape == (3, 3) + ALPHAS.shape
    for k, a in enumerate(ALPHAS):
        printed = np.array(
            [
                [-(eta + g), 0.0, eta * rho * math.sin(a)],
                [0.0, -(eta + 1.0), eta * rho * math.cos(a) - 0.5],
                [eta * rho * math.sin(a), eta * rho * math.cos(a) - 0.5, -(er + eta * rho**2 + 1.0 / 3.0)],
            ]
        )
        np.testing.assert_allclose(M[..., k], printed, rtol=0, atol=1e-15)
        np.testing.assert_allclose(M[..., k], M[..., k].T, rtol=0, atol=0)
        assert np.all(np.linalg.eigvalsh(M[..., k]) < 0.0)  # -M is the rigid swimmer's resistance


def _leading_bvp(p: Params, alpha: float):
    """Solve y1'''' = -(u0y + x (phidot0 + 1)) with the leading-order balances (alphadot = 1)."""
    eta, g, rho, er = p.eta, p.gamma, p.rho, p.eta_rot
    sa, ca = math.sin(alpha), math.cos(alpha)

    def fun(x, z, q):
        ux, uy, ph = q
        return np.vstack([z[1], z[2], z[3], -(uy + x * (ph + 1.0))])

    def bc(za, zb, q):
        ux, uy, ph = q
        return np.array(
            [
                za[0],
                za[1],
                zb[2],
                zb[3],
                -(eta + g) * ux + eta * rho * sa * ph,
                -eta * uy + eta * rho * ca * ph - za[3],
                -(er + eta * rho**2) * ph + eta * rho * (sa * ux + ca * uy) + za[2],
            ]
        )

    x = np.linspace(0.0, 1.0, 41)
    sol = solve_bvp(fun, bc, x, np.zeros((4, x.size)), p=np.zeros(3), tol=1e-10, max_nodes=100000)
    assert sol.success
    return sol


def test_leading_order_matches_direct_solve(th, p):
    for a in (-1.2, -0.4, 0.0, 0.7, 1.3):
        sol = _leading_bvp(p, a)
        np.testing.assert_allclose(th.U0(a), sol.p, rtol=1e-8, atol=1e-11)
        xs = np.linspace(0.0, 1.0, 7)
        np.testing.assert_allclose(th.p1(xs, a), -sol.sol(xs)[0], rtol=1e-7, atol=1e-10)
    # M U0 = [0, 1/2, 1/3] in closed form, vectorised
    U = th.U0(ALPHAS)
    lhs = np.einsum("ijk,jk->ik", th.M(ALPHAS), U)
    np.testing.assert_allclose(lhs, np.array([[0.0], [0.5], [1.0 / 3.0]]) * np.ones(ALPHAS.size), atol=1e-14)
    # parity: U0x odd, U0y and varphi0 even, Phi0 odd with Phi0' = varphi0
    np.testing.assert_allclose(U * np.array([[-1.0], [1.0], [1.0]]), th.U0(-ALPHAS), atol=1e-15)
    a = np.linspace(-1.5, 1.5, 31)
    np.testing.assert_allclose(th.Phi0(-a), -th.Phi0(a), atol=1e-15)
    for ak in (-1.3, 0.4, 1.5):
        val, _ = quad(lambda s: float(th.varphi0(s)), 0.0, ak, epsabs=1e-14, epsrel=1e-13)
        assert th.Phi0(ak) == pytest.approx(val, rel=1e-12, abs=1e-15)
    for ak in (-1.1, 0.9):
        for j in range(2):
            val, _ = quad(lambda s: float(th.P(s)[j]), 0.0, ak, epsabs=1e-15, epsrel=1e-13)
            assert th.Pi(ak)[j] == pytest.approx(val, rel=1e-11, abs=1e-15)


def test_p1_solves_its_ode_and_bcs(th):
    x = np.linspace(0.0, 1.0, 11)[:, None]
    a = ALPHAS[None, :]
    U = th.U0(ALPHAS)
    np.testing.assert_allclose(th.p1(x, a, derivative=4), U[1] + (U[2] + 1.0) * x, atol=1e-14)
    for k in range(2):
        np.testing.assert_allclose(th.p1(0.0, ALPHAS, derivative=k), 0.0, atol=1e-15)
    for k in (2, 3):
        np.testing.assert_allclose(th.p1(1.0, ALPHAS, derivative=k), 0.0, atol=1e-15)
    # derivative consistency (finite differences in x) and the printed y1_xx(0), y1_xxx(0)
    h = 1e-6
    xm = np.array([0.3, 0.6])
    fd = (th.p1(xm + h, 0.4) - th.p1(xm - h, 0.4)) / (2 * h)
    np.testing.assert_allclose(th.p1(xm, 0.4, derivative=1), fd, rtol=1e-8)
    np.testing.assert_allclose(th.p1(0.0, ALPHAS, derivative=3), -(U[1] + 0.5 * (U[2] + 1.0)), atol=1e-15)
    np.testing.assert_allclose(th.p1(0.0, ALPHAS, derivative=2), U[1] / 2 + (U[2] + 1.0) / 3, atol=1e-15)


# ----------------------------------------------------------------------- first order
def test_b1_vanishes_and_rhs_convention(th):
    a = np.linspace(-1.5, 1.5, 101)
    assert np.all(th.b(a)[0] == 0.0)
    ra, rb = th.rhs(a)
    sign = np.array([[1.0], [-1.0], [-1.0]])
    np.testing.assert_array_equal(ra, sign * th.a(a))
    np.testing.assert_array_equal(rb, sign * th.b(a))
    M = th.M(a)
    np.testing.assert_allclose(np.einsum("ijk,jk->ik", M, th.A(a)), ra, atol=1e-14)
    np.testing.assert_allclose(np.einsum("ijk,jk->ik", M, th.B(a)), rb, atol=1e-14)
    # b2 = int p1, b3 = int x p1
    for ak in (-0.8, 0.5):
        b2, _ = quad(lambda x: float(th.p1(x, ak)), 0, 1)
        b3, _ = quad(lambda x: x * float(th.p1(x, ak)), 0, 1)
        np.testing.assert_allclose(th.b(ak)[1:], [b2, b3], rtol=1e-12)


def test_exact_alpha_derivatives(th):
    h = 1e-5
    a = np.array([-1.2, -0.2, 0.5, 1.3])
    np.testing.assert_allclose(th.dU0(a), (th.U0(a + h) - th.U0(a - h)) / (2 * h), rtol=1e-8, atol=1e-11)
    np.testing.assert_allclose(th.dB(a), (th.B(a + h) - th.B(a - h)) / (2 * h), rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(th.W(a), th.A(a)[2] - th.dB(a)[2], rtol=0, atol=1e-18)


def _second_order_bvp(p: Params, alpha: float, which: str, h: float = 1e-4):
    """Numerical (u1x, u1y, phidot1) for alphadot = 1, alphaddot = 0 ('A') or 0, 1 ('B')."""
    eta, g, rho, er = p.eta, p.gamma, p.rho, p.eta_rot
    sa, ca = math.sin(alpha), math.cos(alpha)
    s0 = _leading_bvp(p, alpha)
    ux0, uy0, ph0 = s0.p
    th0 = ph0 + 1.0

    def p1(x, k=0):  # p1 and its x-derivatives from the numeric y1 = -p1
        return -s0.sol(x)[k]

    if which == "A":
        sp, sm = _leading_bvp(p, alpha + h), _leading_bvp(p, alpha - h)

        def load(x):  # y1_t - u0x y1_x - gamma u0x (x-1) y1_xx with y1 = -p1
            p1a = -(sp.sol(x)[0] - sm.sol(x)[0]) / (2 * h)
            return -p1a + ux0 * p1(x, 1) + g * ux0 * (x - 1.0) * p1(x, 2)

        i1, _ = quad(lambda x: th0 * (-p1(x)), 0, 1, epsabs=1e-13)
        i2, _ = quad(lambda x: (uy0 + x * th0) * (-p1(x, 1)), 0, 1, epsabs=1e-13)
        bracket = g * i1 - (g - 1.0) * i2
    else:

        def load(x):  # alphadot = 0: y1 = 0, y1_t = -p1
            return -p1(x)

        bracket = 0.0

    def fun(x, z, q):
        ux, uy, ph = q
        return np.vstack([z[1], z[2], z[3], -(uy + x * ph + load(x))])

    def bc(za, zb, q):
        ux, uy, ph = q
        return np.array(
            [
                za[0],
                za[1],
                zb[2],
                zb[3],
                -(eta + g) * ux + eta * rho * sa * ph + bracket,
                -eta * uy + eta * rho * ca * ph - za[3],
                -(er + eta * rho**2) * ph + eta * rho * (sa * ux + ca * uy) + za[2],
            ]
        )

    x = np.linspace(0.0, 1.0, 41)
    sol = solve_bvp(fun, bc, x, np.zeros((4, x.size)), p=np.zeros(3), tol=1e-10, max_nodes=100000)
    assert sol.success
    return sol.p


def test_first_order_matches_direct_numerical_solve(th, p):
    alpha = 0.5
    A_num = _second_order_bvp(p, alpha, "A")
    B_num = _second_order_bvp(p, alpha, "B")
    np.testing.assert_allclose(th.A(alpha), A_num, rtol=1e-6, atol=1e-10)
    np.testing.assert_allclose(th.B(alpha), B_num, rtol=1e-6, atol=1e-10)
    # W = A^phi - dB^phi/dalpha with the derivative by differences of numerical solves
    h = 1e-3
    dBphi = (_second_order_bvp(p, alpha + h, "B")[2] - _second_order_bvp(p, alpha - h, "B")[2]) / (2 * h)
    assert th.W(alpha) == pytest.approx(A_num[2] - dBphi, rel=1e-5)


def test_symbolic_rederivation():
    """Re-derive a, b, A, B, W with sympy from the expanded (int1)-(int4), at one alpha."""
    sp = pytest.importorskip("sympy")
    pp = Params.paper(0.3, 0.5)
    thp = InternalTheory(pp)
    x, al, ad, add = sp.symbols("x alpha alphadot alphaddot", real=True)
    x1, x2, x3, x4 = sp.symbols("x1:5", real=True)
    eta, g, rho, er = (sp.nsimplify(v) for v in (pp.eta, pp.gamma, pp.rho, pp.eta_rot))
    Ux, Uy, Vp, dUx, dUy, dVp = sp.symbols("Ux Uy Vp dUx dUy dVp")
    chain = {Ux: dUx, Uy: dUy, Vp: dVp}

    def ddt(e):  # d/dt of an expression in (alpha, alphadot, U0(alpha)); no second alpha-derivatives needed
        out = sp.diff(e, al) * ad + sp.diff(e, ad) * add
        for u, du in chain.items():
            out += sp.diff(e, u) * du * ad
        return out

    def cantilever(f):
        f4 = f.subs(x, x4)
        return sp.integrate(sp.integrate(sp.integrate(sp.integrate(f4, (x4, x3, 1)), (x3, x2, 1)), (x2, 0, x1)), (x1, 0, x)).subs(x1, x)

    u0x, u0y, ph0 = Ux * ad, Uy * ad, Vp * ad
    thd0 = ph0 + ad
    y1 = sp.expand(-cantilever(u0y + x * thd0))
    u1x, u1y, ph1 = sp.symbols("u1x u1y ph1")
    f2 = u1y + x * ph1 + ddt(y1) - u0x * sp.diff(y1, x) - g * u0x * (x - 1) * sp.diff(y1, x, 2)
    y2 = sp.expand(-cantilever(sp.expand(f2)))
    bracket = sp.expand(g * sp.integrate(thd0 * y1, (x, 0, 1)) - (g - 1) * sp.integrate((u0y + x * thd0) * sp.diff(y1, x), (x, 0, 1)))
    assert bracket.coeff(add) == 0  # b1 = 0 identically
    s, c = sp.sin(al), sp.cos(al)
    eqs = [
        -(eta + g) * u1x + eta * rho * s * ph1 + bracket,
        -eta * u1y + eta * rho * c * ph1 - sp.diff(y2, x, 3).subs(x, 0),
        -(er + eta * rho**2) * ph1 + eta * rho * (s * u1x + c * u1y) + sp.diff(y2, x, 2).subs(x, 0),
    ]
    Mat, rhs = sp.linear_eq_to_matrix(eqs, [u1x, u1y, ph1])
    # a2, a3 as printed: y2_xxx(0) = u1y + ph1/2 - a2 ad^2 - b2 add, y2_xx(0) = -u1y/2 - ph1/3 + a3 ad^2 + b3 add
    r3 = sp.expand(sp.diff(y2, x, 3).subs(x, 0) - u1y - ph1 / 2)
    r2 = sp.expand(sp.diff(y2, x, 2).subs(x, 0) + u1y / 2 + ph1 / 3)
    a_sym = [-bracket.coeff(ad, 2), -r3.coeff(ad, 2), r2.coeff(ad, 2)]
    b_sym = [-bracket.coeff(add), -r3.coeff(add), r2.coeff(add)]
    # leading order, explicit in alpha
    M0 = sp.Matrix(
        [
            [-(eta + g), 0, eta * rho * s],
            [0, -(eta + 1), eta * rho * c - sp.Rational(1, 2)],
            [eta * rho * s, eta * rho * c - sp.Rational(1, 2), -(er + eta * rho**2 + sp.Rational(1, 3))],
        ]
    )
    assert sp.simplify(Mat - M0) == sp.zeros(3, 3)  # the printed M is the first-order matrix too
    U = list(M0.LUsolve(sp.Matrix([0, sp.Rational(1, 2), sp.Rational(1, 3)])))
    sub = {Ux: U[0], Uy: U[1], Vp: U[2], dUx: sp.diff(U[0], al), dUy: sp.diff(U[1], al), dVp: sp.diff(U[2], al)}
    a_val = sp.Rational(1, 2)
    num = lambda e: float(sp.N(e.subs(sub).subs(al, a_val), 20))
    np.testing.assert_allclose([num(e) for e in a_sym], thp.a(0.5), rtol=1e-12)
    np.testing.assert_allclose([num(e) for e in b_sym], thp.b(0.5), rtol=1e-12, atol=1e-300)
    sol = M0.LUsolve(rhs)
    A_sym = [sp.expand(e).coeff(ad, 2) for e in sol]
    B_sym = [sp.expand(e).coeff(add) for e in sol]
    np.testing.assert_allclose([num(e) for e in A_sym], thp.A(0.5), rtol=1e-12)
    np.testing.assert_allclose([num(e) for e in B_sym], thp.B(0.5), rtol=1e-12)
    W_sym = A_sym[2].subs(sub) - sp.diff(B_sym[2].subs(sub), al)
    assert float(sp.N(W_sym.subs(al, a_val), 20)) == pytest.approx(float(thp.W(0.5)), rel=1e-12)


# ------------------------------------------------------------------- fields W and V
@pytest.mark.parametrize("rho", [0.05, 0.2, 0.5, 1.0])
def test_W_odd_and_negative_for_positive_alpha(rho):
    th = InternalTheory(Params.paper(rho, 0.5))
    a = np.linspace(1e-3, math.pi / 2 - 1e-6, 2001)
    W = th.W(a)
    assert np.all(W < 0.0)
    np.testing.assert_allclose(th.W(-a), -W, rtol=1e-13, atol=0)
    assert th.W(0.0) == 0.0


@pytest.mark.parametrize("rho", [0.05, 0.2, 0.5, 1.0])
def test_V_e1_negative_and_e2_odd(rho):
    th = InternalTheory(Params.paper(rho, 0.5))
    a = np.linspace(-math.pi / 2 + 1e-6, math.pi / 2 - 1e-6, 4001)
    V = th.V(a)
    assert V.shape == (2,) + a.shape
    assert np.all(V[0] < 0.0)  # paper: V.e1 < 0 for every |alpha| < pi/2
    np.testing.assert_allclose(th.V(-a)[1], -V[1], rtol=1e-12, atol=1e-20)  # V.e2 odd
    np.testing.assert_allclose(th.V(-a)[0], V[0], rtol=1e-12, atol=0)  # V.e1 even


def test_values_at_alpha_half(th):
    # reference values of this derivation, rho = 0.2 paper parameters (eps-independent)
    assert th.W(0.5) == pytest.approx(-3.816863066e-05, rel=1e-8)
    np.testing.assert_allclose(th.V(0.5), [-1.825367660e-04, -1.098616013e-05], rtol=1e-8)


def test_vectorised_equals_scalar(th):
    """The vectorised, chunked evaluation of W and V is the scalar one, element by element (any shape).

    (Its speed is a benchmark figure -- benchmarks/theory_fields.py -- not a timed test.)
    """
    from swimoc.theory.internal.common import _CHUNK

    a = np.linspace(-1.5, 1.5, 2 * _CHUNK + 7)  # spans several chunks and a ragged last one
    W, V = th.W(a), th.V(a)
    assert W.shape == a.shape and V.shape == (2,) + a.shape
    idx = np.unique(np.r_[0, 1, _CHUNK - 1, _CHUNK, _CHUNK + 1, 2 * _CHUNK, a.size // 2, a.size - 1,
                          np.linspace(0, a.size - 1, 25).astype(int)])
    Ws = np.array([float(th.W(float(x))) for x in a[idx]])
    Vs = np.array([np.asarray(th.V(float(x)), dtype=float).reshape(2) for x in a[idx]]).T
    np.testing.assert_allclose(W[idx], Ws, rtol=1e-12, atol=1e-15 * np.max(np.abs(W)))
    np.testing.assert_allclose(V[:, idx], Vs, rtol=1e-12, atol=1e-15 * np.max(np.abs(V)))
    # shapes are kept: a (3, 4) array gives W (3, 4) and V (2, 3, 4) with the same values
    a2 = a[idx[:12]].reshape(3, 4)
    np.testing.assert_allclose(th.W(a2), Ws[:12].reshape(3, 4), rtol=1e-12, atol=1e-15 * np.max(np.abs(W)))
    np.testing.assert_allclose(th.V(a2), Vs[:, :12].reshape(2, 3, 4), rtol=1e-12, atol=1e-15 * np.max(np.abs(V)))


# -------------------------------------------------------------------- cycle integrals
ASYMMETRIC = [
    sinus(-0.3, 0.8),
    sinus(0.4, 0.9, phase=0.7),  # alpha(0) != 0
    modulated(0.0, 1.0, 0.5),
    modulated(0.25, -0.9, 0.6),  # alpha(0) != 0
    sinus(0.6, 0.3),  # never crosses alpha = 0
]


@pytest.mark.parametrize("k", range(len(ASYMMETRIC)))
def test_line_equals_area(th, k):
    g = ASYMMETRIC[k]
    dl, da = th.dphi_first_order(g, "line"), th.dphi_first_order(g, "area")
    assert da == pytest.approx(dl, rel=1e-6)
    ql, qa = th.dQ_first_order(g, "line"), th.dQ_first_order(g, "area")
    assert np.linalg.norm(qa - ql) <= 1e-6 * np.linalg.norm(ql)
    # eps scaling and the leading-order helper
    assert dl == pytest.approx(th.p.eps * th.dphi_first_order(g) / th.p.eps)
    t = np.linspace(0, 1, 5)
    np.testing.assert_allclose(th.phidot_leading(g, t), th.varphi0(g(t)) * g(t, derivative=1))


def test_sinusoid_about_nonzero_angle_turns(th):
    for astar in (-0.6, -0.2):
        assert th.dphi_first_order(sinus(astar, 0.5)) > 0.0  # counter-clockwise
        assert th.dphi_first_order(sinus(-astar, 0.5)) < 0.0  # clockwise
        assert th.dphi_first_order(sinus(astar, 0.5)) == pytest.approx(-th.dphi_first_order(sinus(-astar, 0.5)), rel=1e-10)


def test_symmetric_gait_goes_straight_head_first(th):
    for amp in (0.5, 1.0, 1.5):
        g = sinus(0.0, amp)
        dl, da = th.dphi_first_order(g, "line"), th.dphi_first_order(g, "area")
        q = th.dQ_first_order(g, "line")
        qa = th.dQ_first_order(g, "area")
        scale = abs(q[0]) / th.p.eps
        assert abs(dl) < 1e-12 * scale and abs(da) < 1e-12 * scale
        assert q[0] < 0.0 and abs(q[1]) < 1e-10 * abs(q[0])
        assert qa[0] == pytest.approx(q[0], rel=1e-9) and abs(qa[1]) < 1e-10 * abs(q[0])


def test_velocity_modulated_gait_turns(th):
    g = modulated(0.0, 1.0, 0.5)  # fast while alpha < 0
    t = np.linspace(0, 1, 2001)
    al, ad = g(t), np.abs(g(t, derivative=1))
    assert ad[al < 0].mean() > ad[al > 0].mean()
    mirror = modulated(0.0, -1.0, 0.5)  # alpha -> -alpha: fast while alpha > 0
    dphi, dphi_m = th.dphi_first_order(g), th.dphi_first_order(mirror)
    assert dphi > 0.0 and dphi_m < 0.0
    assert dphi_m == pytest.approx(-dphi, rel=1e-10)
    q, qm = th.dQ_first_order(g), th.dQ_first_order(mirror)
    assert q[0] < 0.0 and qm[0] < 0.0
    np.testing.assert_allclose(qm, [q[0], -q[1]], rtol=1e-9)


def test_cycle_start_dependence(th):
    """A cycle started at tau: R(-phi0(tau)) [dQ_0 + eps dphi1 J (Q0(tau) - Q0(0))] (first order)."""
    g = modulated(0.1, 0.8, 0.5)
    eps = th.p.eps
    dq0, dphi = th.dQ_first_order(g), th.dphi_first_order(g)
    a0 = float(g(0.0))
    for tau in (0.13, 0.61):
        atau = float(g(tau))
        phi0 = float(th.Phi0(atau) - th.Phi0(a0))
        # J (Q0(tau) - Q0(0)) = R(-Phi0(alpha0)) (Pi(alpha_tau) - Pi(alpha0)) since P = J q0
        jdq = rot(-float(th.Phi0(a0))) @ (th.Pi(atau) - th.Pi(a0))
        expected = rot(-phi0) @ (dq0 + dphi * jdq)
        got = th.dQ_first_order(shifted(g, tau))
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-14 * eps)
        assert th.dphi_first_order(shifted(g, tau)) == pytest.approx(dphi, rel=1e-10)


def test_period_argument(th):
    g = sinus(-0.3, 0.8)
    g2 = lambda t, derivative=0: g(np.asarray(t) / 2.0, derivative=derivative) / 2.0**derivative
    # slower gait over twice the time: same curve shape scaled in psi by 1/2
    assert th.dphi_first_order(g2, period=2.0) == pytest.approx(0.5 * th.dphi_first_order(g), rel=1e-10)
    assert th.dphi_first_order(g2, "area", period=2.0) == pytest.approx(0.5 * th.dphi_first_order(g), rel=1e-6)


# ------------------------------------------------------------------------- rejection
def test_rejects_large_alpha_and_bad_input(th):
    with pytest.raises(ValueError, match="alpha"):
        th.dphi_first_order(sinus(0.0, math.pi / 2 + 1e-6))
    # the closed bound |alpha| <= pi/2 (the paper's Fig. 5, touching tail) is accepted; symmetric Omega, no rotation
    assert abs(th.dphi_first_order(sinus(0.0, math.pi / 2))) < 1e-12
    with pytest.raises(ValueError, match="alpha"):
        th.dQ_first_order(sinus(0.3, 1.3), method="area")
    with pytest.raises(ValueError, match="alpha"):
        th.phidot_leading(sinus(0.0, 1.6), np.linspace(0, 1, 9))
    for f in (th.W, th.V, th.M, th.Phi0, th.A, th.B):
        with pytest.raises(ValueError, match="alpha"):
            f(np.array([0.1, -1.6]))
    with pytest.raises(ValueError, match="alpha"):
        th.W(float("nan"))
    with pytest.raises(ValueError, match="method"):
        th.dphi_first_order(sinus(0.0, 0.5), method="stokes")
    with pytest.raises(ValueError, match="periodic"):
        th.dphi_first_order(lambda t, derivative=0: 0.1 * np.asarray(t) ** (1 - derivative) if derivative < 2 else 0 * t)
    with pytest.raises(ValueError, match="period"):
        th.dQ_first_order(sinus(0.0, 0.5), period=-1.0)
    with pytest.raises(ValueError, match="x"):
        th.p1(1.5, 0.2)
    with pytest.raises(ValueError, match="Params"):
        InternalTheory({"eps": 0.1})


# ----------------------------------------------------- direct simulation, small eps
def _simulate_reduced_model(p: Params, gait, periods: int = 3, N: int = 10):
    """(int1)-(int4) by Chebyshev collocation in x and Radau in time; returns phi, Q at integer times."""
    k = np.arange(N + 1)
    s = np.cos(np.pi * k / N)
    c = np.hstack([2.0, np.ones(N - 1), 2.0]) * (-1.0) ** k
    dS = s[:, None] - s[None, :]
    D = np.outer(c, 1.0 / c) / (dS + np.eye(N + 1))
    D -= np.diag(D.sum(axis=1))
    x = 0.5 * (1.0 - s)
    D1 = -2.0 * D
    D2, D3 = D1 @ D1, D1 @ D1 @ D1
    D4 = D2 @ D2
    # Clenshaw-Curtis weights on [0, 1] (exact for polynomials of degree <= N)
    V = np.polynomial.legendre.legvander(2 * x - 1, N).T  # moments via Legendre: int P_0 = 2, others 0
    w = np.linalg.solve(V, np.hstack([2.0, np.zeros(N)])) / 2.0
    bidx, iidx = [0, 1, N - 1, N], list(range(2, N - 1))
    Bm = np.vstack([np.eye(N + 1)[0], D1[0], D2[N], D3[N]])
    Pm = np.zeros((N + 1, len(iidx)))
    Pm[iidx, :] = np.eye(len(iidx))
    Pm[bidx, :] = -np.linalg.solve(Bm[:, bidx], Bm[:, iidx])
    ni = len(iidx)
    xi = x[iidx]
    eps, rho, gam, eta, etar = p.eps, p.rho, p.gamma, p.eta, p.eta_rot

    def rhs(t, z):
        yi, phi = z[:ni], z[ni]
        al, ad = gait(t), gait(t, derivative=1)
        y, yx, yxx = Pm @ yi, D1 @ Pm @ yi, D2 @ Pm @ yi
        Iy, Iyx, Ixyx = w @ y, w @ yx, w @ (x * yx)
        y3, y2 = (D3 @ y)[0], (D2 @ y)[0]
        sa, ca = np.sin(al), np.cos(al)
        Mt = np.array(
            [
                [-(eta + gam), -(gam - 1) * Iyx, eta * rho * sa + gam * Iy - (gam - 1) * Ixyx],
                [0.0 * Iy, -eta + 0.0 * Iy, eta * rho * ca],
                [eta * rho * sa, eta * rho * ca, -(etar + eta * rho**2) + 0.0 * Iy],
            ]
        )
        r = np.array([-gam * ad * Iy + (gam - 1) * ad * Ixyx, y3 / eps, -y2 / eps])
        ux, uy, phid = np.linalg.solve(Mt, r)
        thd = phid + ad
        yt = -(D4 @ Pm @ yi)[iidx] / eps - (uy + xi * thd + (gam - 1) * ux * yx[iidx]) + gam * ux * (yx[iidx] + (xi - 1) * yxx[iidx])
        tq = phi + al
        qd = ux * np.array([np.cos(tq), np.sin(tq)]) + uy * np.array([-np.sin(tq), np.cos(tq)]) - rho * phid * np.array([-np.sin(phi), np.cos(phi)])
        return np.concatenate([yt, [phid], qd])

    def jac(t, z):  # complex-step Jacobian (the model is analytic in the state)
        J = np.empty((z.size, z.size))
        for j in range(z.size):
            zz = z.astype(complex)
            zz[j] += 1e-30j
            J[:, j] = rhs(t, zz).imag / 1e-30
        return J

    sol = solve_ivp(rhs, (0, periods), np.zeros(ni + 3), method="Radau", rtol=1e-8, atol=1e-12, jac=jac, t_eval=np.arange(periods + 1.0))
    assert sol.success
    return sol.y[ni], sol.y[ni + 1 : ni + 3]


@pytest.mark.slow
def test_against_direct_simulation_small_eps():
    """At eps = 0.04 the first-order Delta phi and Delta_0 Q match the reduced model (int1)-(int4)."""
    p = Params.paper(0.2, 0.04)
    th = InternalTheory(p)
    g = sinus(-0.3, 0.8)
    phi, Q = _simulate_reduced_model(p, g)
    dphi_sim = phi[-1] - phi[-2]
    dQ_sim = rot(-phi[-2]) @ (Q[:, -1] - Q[:, -2])  # last cycle, in the frame phi = 0 at its start
    assert dphi_sim == pytest.approx(th.dphi_first_order(g), rel=2e-3)
    dq = th.dQ_first_order(g)
    assert np.linalg.norm(dQ_sim - dq) < 1e-2 * np.linalg.norm(dq)
