"""Tests of swimoc.theory.external: first-order theory of the externally actuated swimmer.

The constants are checked against the paper's *integral definitions* and linear
systems, re-derived here with sympy in exact rational arithmetic (independent of
the closed forms and of the Polynomial code in the module).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.special import j1

from swimoc.params import Params
from swimoc.theory import external as ext

TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------- local test gaits
class SinGait:
    """phi = offset + A sin(2 pi t + phase), exact derivatives."""

    def __init__(self, A, offset=0.0, phase=0.0):
        self.A, self.offset, self.phase = A, offset, phase

    def __call__(self, t, derivative=0):
        th = TWO_PI * np.asarray(t, dtype=float) + self.phase
        w, A = TWO_PI, self.A
        return [self.offset + A * np.sin(th), A * w * np.cos(th), -A * w**2 * np.sin(th), -A * w**3 * np.cos(th)][derivative]


class ModGait:
    """Velocity-modulated phi = sign * A sin(theta), theta = 2 pi t + m cos(2 pi t).

    For m > 0, theta' = 2 pi (1 - m sin 2 pi t) is small while sin(2 pi t) > 0, i.e. while
    phi > 0 (for sign = +1): phidot small when phi > 0, large when phi < 0 (paper, Figure 3).
    """

    def __init__(self, A, m, sign=1.0, offset=0.0):
        self.A, self.m, self.sign, self.offset = A, m, sign, offset

    def __call__(self, t, derivative=0):
        t = np.asarray(t, dtype=float)
        w, m, A = TWO_PI, self.m, self.sign * self.A
        th = w * t + m * np.cos(w * t)
        d1 = w * (1.0 - m * np.sin(w * t))
        d2 = -(w**2) * m * np.cos(w * t)
        d3 = w**3 * m * np.sin(w * t)
        s, c = np.sin(th), np.cos(th)
        return [
            self.offset + A * s,
            A * c * d1,
            A * (-s * d1**2 + c * d2),
            A * (-c * d1**3 - 3 * s * d1 * d2 + c * d3),
        ][derivative]


class TorqueOf:
    """tau~ = T0 * d/dt(angle gait), written out independently of ext.torque_first_order."""

    def __init__(self, t0, gait):
        self.t0, self.gait = t0, gait

    def __call__(self, t, derivative=0):
        return self.t0 * self.gait(t, derivative=derivative + 1)


def test_local_gaits_have_exact_derivatives():
    t = np.linspace(0.0, 1.0, 41)
    h = 1e-5
    for g in (SinGait(1.3, offset=0.2, phase=0.5), ModGait(1.7, 0.6, sign=-1.0, offset=0.1)):
        for k in range(3):
            fd = (g(t + h, derivative=k) - g(t - h, derivative=k)) / (2 * h)
            np.testing.assert_allclose(fd, g(t, derivative=k + 1), rtol=1e-6, atol=1e-6 * np.abs(g(t, derivative=k + 1)).max())


PAPER = Params.paper(0.15, 0.4)
PARAM_SETS = [
    PAPER,
    Params.paper(0.4, 0.2),
    Params(eps=0.1, rho=0.3, gamma=0.5, eta=2.0, eta_rot=0.1),
    Params(eps=1.0, rho=0.05, gamma=0.8, eta=0.4, eta_rot=0.002),
    Params(eps=0.3, rho=0.2, gamma=1.7, eta=0.9, eta_rot=0.03),
]


# --------------------------------------------------------------------------- symbolic derivation
X, X1, X2, X3, X4 = sp.symbols("x x1 x2 x3 x4", real=True)
ETA, RHO, GAM, ETAR = sp.symbols("eta rho gamma eta_rot", positive=True)


def iterated(f):
    """int_0^x int_0^x1 int_x2^1 int_x3^1 f(x4) dx4 dx3 dx2 dx1 (the operator of eqs. y1, p1), literally."""
    g = sp.integrate(f.subs(X, X4), (X4, X3, 1))
    g = sp.integrate(g, (X3, X2, 1))
    g = sp.integrate(g, (X2, 0, X1))
    return sp.expand(sp.integrate(g, (X1, 0, X)))


@pytest.fixture(scope="module")
def symbolic():
    u, w, tau, a = sp.symbols("u w tau a")
    # order 1: y1 = -iterated(u + w x), u = u0y, w = phidot0 (eq. y1)
    y1 = -iterated(u + w * X)
    d3y1 = sp.diff(y1, X, 3).subs(X, 0)
    d2y1 = sp.diff(y1, X, 2).subs(X, 0)
    # prescribed angle, eq. ext2k (k=1): -eta u0y + eta rho phidot = y1'''(0)
    u0 = sp.solve(sp.Eq(-ETA * u + ETA * RHO * w, d3y1), u)[0]
    U0y = sp.simplify(u0 / w)
    p1 = sp.expand(-y1.subs(u, U0y * w) / w)  # y1 = -p1 phidot
    # order 2 (prescribed angle): y2 = -iterated(u1 - p1 a), a = phiddot; -eta u1 = y2'''(0)
    u1 = sp.symbols("u1")
    y2 = -iterated(u1 - p1 * a)
    U1y = sp.simplify(sp.solve(sp.Eq(-ETA * u1, sp.diff(y2, X, 3).subs(X, 0)), u1)[0] / a)
    # u^x from eq. (ext2) *before* the integration by parts, with phidot = 1, y -> eps y1:
    # (eta + gamma) u1x = gamma int phidot y1 - (gamma - 1) int (u0y + x phidot) y1'
    y1a = -p1
    U1x = sp.simplify(
        (GAM * sp.integrate(y1a, (X, 0, 1)) - (GAM - 1) * sp.integrate((U0y + X) * sp.diff(y1a, X), (X, 0, 1))) / (ETA + GAM)
    )
    # prescribed torque, order 0: ext2k and ext4k (k=0) for (u0y, phidot0) at given tau
    sol0 = sp.solve(
        [
            sp.Eq(-ETA * u + ETA * RHO * w, d3y1),
            sp.Eq(-ETAR * w + ETA * RHO * (u - RHO * w) + d2y1 + tau, 0),
        ],
        [u, w],
        dict=True,
    )[0]
    T0 = sp.simplify(tau / sol0[w])
    # prescribed torque, order 1: y2 = -iterated(u1 + w1 x - p1 a), a = phiddot0; ext2k, ext4k (k=1, tau_1 = 0)
    w1 = sp.symbols("w1")
    y2t = -iterated(u1 + w1 * X - p1 * a)
    sol1 = sp.solve(
        [
            sp.Eq(-ETA * u1 + ETA * RHO * w1, sp.diff(y2t, X, 3).subs(X, 0)),
            sp.Eq(-ETAR * w1 + ETA * RHO * (u1 - RHO * w1) + sp.diff(y2t, X, 2).subs(X, 0), 0),
        ],
        [u1, w1],
        dict=True,
    )[0]
    return {
        "U0y": U0y,
        "p1": p1,
        "U1y": U1y,
        "U1x": U1x,
        "T0": T0,
        "U0y_torque": sp.simplify(sol0[u] / sol0[w]),
        "varphi1": sp.simplify(sol1[w1] / a),
        "U1y_tilde": sp.simplify(sol1[u1] / a),
    }


def subs(expr, p):
    vals = {ETA: sp.Rational(repr(p.eta)), RHO: sp.Rational(repr(p.rho)), GAM: sp.Rational(repr(p.gamma))}
    vals[ETAR] = sp.Rational(repr(p.eta_rot))
    return float(expr.subs(vals))


# --------------------------------------------------------------------------- parameters / constants
def test_paper_gamma_is_0578_not_one_half():
    # NOTES item 2: gamma = 0.5 (log 1000 + 0.5) / (log 1000 - 0.5)
    g = PAPER.gamma
    assert g == pytest.approx(0.5 * (math.log(1000) + 0.5) / (math.log(1000) - 0.5), rel=1e-14)
    assert 0.578 < g < 0.579


def test_U0y_from_linear_system_not_appendix_print(symbolic):
    # eq. (uy0) follows from ext2k; the Appendix's (eta rho + 1/2)/(eta + 1) does not (NOTES item 3)
    assert sp.simplify(symbolic["U0y"] - (ETA * RHO - sp.Rational(1, 2)) / (ETA + 1)) == 0
    assert sp.simplify(symbolic["U0y_torque"] - symbolic["U0y"]) == 0  # the Appendix's own system agrees
    for p in PARAM_SETS:
        assert ext.U0y(p) == pytest.approx(subs(symbolic["U0y"], p), rel=1e-14)
        # the printed form misses the system by exactly 1/(eta + 1): it fails -eta u + eta rho = u + 1/2
        printed = (p.eta * p.rho + 0.5) / (p.eta + 1)
        assert printed - ext.U0y(p) == pytest.approx(1 / (p.eta + 1), rel=1e-13)
        assert abs(-p.eta * printed + p.eta * p.rho - (printed + 0.5)) == pytest.approx(1.0, rel=1e-13)
        assert abs(-p.eta * ext.U0y(p) + p.eta * p.rho - (ext.U0y(p) + 0.5)) < 1e-15


@pytest.mark.parametrize("p", PARAM_SETS)
def test_p1_is_the_iterated_integral(symbolic, p):
    q = ext.p1(p)
    exact = sp.Poly(symbolic["p1"], X)
    coeffs = [subs(exact.coeff_monomial(X**k), p) for k in range(6)]
    np.testing.assert_allclose(np.pad(q.coef, (0, 6 - q.coef.size)), coeffs, rtol=1e-13, atol=1e-15)
    # p1'''' = U0y + x with p1(0) = p1'(0) = p1''(1) = p1'''(1) = 0 (eqs. eq_y1, BCk)
    np.testing.assert_allclose(q.deriv(4).coef, [ext.U0y(p), 1.0], rtol=1e-14)
    for k, x0 in ((0, 0.0), (1, 0.0), (2, 1.0), (3, 1.0)):
        assert abs(q.deriv(k)(x0)) < 1e-15


@pytest.mark.parametrize("p", PARAM_SETS)
def test_U1y_U1x_match_integral_definitions(symbolic, p):
    assert ext.U1y(p) == pytest.approx(subs(symbolic["U1y"], p), rel=1e-13)
    # U1x from eq. (ext2) itself (no integration by parts): confirms eq. (ux) (NOTES item 5)
    assert ext.U1x(p) == pytest.approx(subs(symbolic["U1x"], p), rel=1e-13)


def test_C_closed_form_is_U1x_plus_U1y(symbolic):
    closed = -(1 - GAM) * (5 + 12 * ETA * (2 + 5 * RHO) + 4 * ETA**2 * (7 + 42 * RHO + 45 * RHO**2)) / (
        1440 * (1 + ETA) ** 2 * (GAM + ETA)
    )
    assert sp.simplify(symbolic["U1x"] + symbolic["U1y"] - closed) == 0  # identity in (eta, rho, gamma)
    for p in PARAM_SETS:
        assert ext.C(p) == pytest.approx(ext.U1x(p) + ext.U1y(p), rel=1e-12)
        assert np.sign(ext.C(p)) == np.sign(p.gamma - 1.0)  # anisotropy is essential; C < 0 for gamma < 1


@pytest.mark.parametrize("p", PARAM_SETS)
def test_T0_matches_appendix_linear_system(symbolic, p):
    assert ext.T0(p) == pytest.approx(subs(symbolic["T0"], p), rel=1e-13)
    u = ext.U0y(p)
    assert ext.T0(p) == pytest.approx(p.eta_rot + p.eta * p.rho**2 + 1 / 3 + u / 2 - p.eta * p.rho * u, rel=1e-13)


@pytest.mark.parametrize("p", PARAM_SETS)
def test_appendix_first_order_torque_constants(symbolic, p):
    assert ext.varphi1(p) == pytest.approx(subs(symbolic["varphi1"], p), rel=1e-12)
    assert ext.U1y_tilde(p) == pytest.approx(subs(symbolic["U1y_tilde"], p), rel=1e-12)
    # the Appendix's combination: U1x - U0y varphi1 + U1y_tilde = C
    assert ext.U1x(p) - ext.U0y(p) * ext.varphi1(p) + ext.U1y_tilde(p) == pytest.approx(ext.C(p), rel=1e-12)


def test_first_order_constants_record():
    c = ext.first_order_constants(PAPER)
    assert c.C == ext.C(PAPER) and c.T0 == ext.T0(PAPER)
    assert set(c.to_dict()) == {"U0y", "U1x", "U1y", "C", "T0", "varphi1", "U1y_tilde"}
    with pytest.raises(AttributeError):
        c.C = 1.0  # frozen


# --------------------------------------------------------------------------- displacements
@pytest.mark.parametrize("gait", [SinGait(1.0), SinGait(2.5, offset=0.4), ModGait(1.2, 0.5), ModGait(2.0, 0.7, sign=-1.0, offset=-0.2)])
def test_line_integral_equals_area_integral(gait):
    line = ext.dQ_first_order(PAPER, gait, method="line")
    area = ext.dQ_first_order(PAPER, gait, method="area")
    reduced = ext.dQ_first_order(PAPER, gait, method="reduced")
    scale = np.abs(line).max()
    np.testing.assert_allclose(area, line, rtol=1e-6, atol=1e-9 * scale)
    np.testing.assert_allclose(reduced, line, rtol=1e-10, atol=1e-13 * scale)


@pytest.mark.parametrize("p", [PAPER, PARAM_SETS[2]])
def test_sinusoid_bessel_law(p):
    amps = np.array([0.3, 1.0, 2.0, 3.0, 4.5, 6.0])
    law = ext.dQx_sinusoid(p, amps)
    assert law.shape == amps.shape
    np.testing.assert_allclose(law, p.eps * ext.C(p) * TWO_PI**2 * amps * j1(amps), rtol=1e-15)
    for a, expected in zip(amps, law):
        dq = ext.dQ_first_order(p, SinGait(a))
        assert dq[0] == pytest.approx(expected, rel=1e-10)
        assert abs(dq[1]) < 1e-12 * abs(dq[0])  # symmetric Omega: no lateral motion
    assert isinstance(ext.dQx_sinusoid(p, 1.0), float)


def test_direction_switch_amplitudes():
    z = ext.direction_switch_amplitudes(3)
    np.testing.assert_allclose(z, [3.8317059702075125, 7.015586669815619, 10.173468135062722], rtol=1e-13)
    assert np.all(np.abs(j1(z)) < 1e-14)
    assert z[0] > np.pi / 2  # a switch needs |phi| > pi/2 somewhere
    # the head-first (-e1) motion reverses across each zero
    for k, zk in enumerate(z):
        before = ext.dQ_first_order(PAPER, SinGait(zk - 0.2))[0]
        after = ext.dQ_first_order(PAPER, SinGait(zk + 0.2))[0]
        assert np.sign(before) == -np.sign(after) == (-1.0 if k % 2 == 0 else 1.0)
    with pytest.raises(ValueError, match="k must be"):
        ext.direction_switch_amplitudes(0)


def test_velocity_modulated_gait_moves_laterally_and_mirror_reverses():
    gait, mirror = ModGait(1.0, 0.5), ModGait(1.0, 0.5, sign=-1.0)
    # the gait is the paper's Figure 3: phidot small when phi > 0, large when phi < 0
    t = np.arange(4096) / 4096
    phi, dphi = gait(t), gait(t, derivative=1)
    assert np.mean(np.abs(dphi[phi > 0])) < 0.7 * np.mean(np.abs(dphi[phi < 0]))
    dq, dqm = ext.dQ_first_order(PAPER, gait), ext.dQ_first_order(PAPER, mirror)
    assert ext.C(PAPER) < 0
    # Omega is larger where phi < 0, where V.e2 = C sin(phi) > 0 (C < 0): positive vertical displacement
    assert dq[1] > 0.05 * abs(dq[0])
    assert dqm[1] == pytest.approx(-dq[1], rel=1e-12)
    assert dqm[0] == pytest.approx(dq[0], rel=1e-12)
    assert dq[0] < 0


@pytest.mark.parametrize("gait", [SinGait(1.5), SinGait(0.5, offset=0.9), ModGait(1.4, 0.8), ModGait(0.6, 0.6, sign=-1.0, offset=0.8)])
def test_head_first_for_small_angles(gait):
    t = np.linspace(0, 1, 2001)
    assert np.max(np.abs(gait(t))) < np.pi / 2
    assert ext.dQ_first_order(PAPER, gait)[0] < 0
    assert ext.dQ_first_order(PAPER, gait, method="area")[0] < 0


def test_displacement_scales_with_eps_and_rotates_with_offset():
    gait = ModGait(1.1, 0.4)
    d1 = ext.dQ_first_order(PAPER, gait)
    np.testing.assert_allclose(ext.dQ_first_order(PAPER.with_eps(0.1), gait), d1 * 0.25, rtol=1e-13)
    off = 0.7
    R = np.array([[np.cos(off), -np.sin(off)], [np.sin(off), np.cos(off)]])
    np.testing.assert_allclose(ext.dQ_first_order(PAPER, ModGait(1.1, 0.4, offset=off)), R @ d1, rtol=1e-12)


def test_velocity_field():
    phi = np.linspace(-3, 3, 7)
    V = ext.velocity_field(PAPER, phi)
    assert V.shape == (2, 7)
    np.testing.assert_allclose(V, ext.C(PAPER) * np.stack([np.cos(phi), np.sin(phi)]), rtol=1e-15)
    assert np.all(V[0][np.abs(phi) < np.pi / 2] < 0)


# --------------------------------------------------------------------------- torque drive
@pytest.mark.parametrize("phase", [0.0, 0.9])
def test_torque_drive_reproduces_angle_drive(phase):
    A = 1.3
    angle = SinGait(A, phase=phase)
    tau = TorqueOf(ext.T0(PAPER), angle)  # tau~ = T0 d/dt(A sin(2 pi t + phase)); tau(0) != 0 for phase != 0
    t = np.linspace(-0.5, 2.3, 57)
    phi0 = ext.phi0_from_torque(PAPER, tau, t)
    assert phi0.shape == (3, 57)
    np.testing.assert_allclose(phi0[0], angle(t), atol=1e-13)
    np.testing.assert_allclose(phi0[1], angle(t, 1), atol=1e-12)
    np.testing.assert_allclose(phi0[2], angle(t, 2), atol=1e-10)
    ref = ext.dQ_first_order(PAPER, angle)
    for method in ("line", "area", "reduced"):
        got = ext.dQ_first_order(PAPER, tau, drive="torque", method=method)
        np.testing.assert_allclose(got, ref, rtol=1e-6 if method == "area" else 1e-11, atol=1e-12)
    # phi_mean shifts phi0 and rotates the displacement
    shifted = ext.dQ_first_order(PAPER, tau, drive="torque", phi_mean=0.4)
    np.testing.assert_allclose(shifted, ext.dQ_first_order(PAPER, SinGait(A, offset=0.4, phase=phase)), rtol=1e-11)


def test_torque_drive_velocity_modulated_and_leading_order_torque():
    angle = ModGait(1.0, 0.5, offset=0.3)
    tau = ext.torque_first_order(PAPER, angle)
    t = np.linspace(0, 1, 33)
    np.testing.assert_allclose(tau(t), ext.T0(PAPER) * angle(t, derivative=1), rtol=1e-15)
    np.testing.assert_allclose(tau(t, derivative=1), ext.T0(PAPER) * angle(t, derivative=2), rtol=1e-15)
    got = ext.dQ_first_order(PAPER, tau, drive="torque", phi_mean=float(np.mean(angle(np.arange(4096) / 4096))))
    np.testing.assert_allclose(got, ext.dQ_first_order(PAPER, angle), rtol=1e-10)


def test_nonzero_mean_torque_rejected():
    bad = lambda t, derivative=0: (1.0 + np.cos(TWO_PI * np.asarray(t))) if derivative == 0 else -TWO_PI * np.sin(TWO_PI * np.asarray(t))  # noqa: E731
    with pytest.raises(ValueError, match="tau"):
        ext.phi0_from_torque(PAPER, bad, np.linspace(0, 1, 5))
    with pytest.raises(ValueError, match="tau.*zero cycle mean"):
        ext.dQ_first_order(PAPER, bad, drive="torque")


def test_torque_bound_thrust():
    t0, c = ext.T0(PAPER), ext.C(PAPER)
    assert ext.torque_bound_thrust(PAPER, 2.0) == pytest.approx(PAPER.eps * abs(c) * (2.0 / t0) ** 2, rel=1e-15)
    t = np.arange(4096) / 4096
    for gait in (SinGait(0.4), SinGait(2.0), ModGait(1.0, 0.7), ModGait(3.0, 0.3, sign=-1.0)):
        tau_max = float(np.max(np.abs(ext.torque_first_order(PAPER, gait)(t))))
        assert np.linalg.norm(ext.dQ_first_order(PAPER, gait)) <= ext.torque_bound_thrust(PAPER, tau_max)
    with pytest.raises(ValueError, match="tau_max"):
        ext.torque_bound_thrust(PAPER, 0.0)


def test_input_validation():
    g = SinGait(1.0)
    with pytest.raises(ValueError, match="drive"):
        ext.dQ_first_order(PAPER, g, drive="force")
    with pytest.raises(ValueError, match="method"):
        ext.dQ_first_order(PAPER, g, method="grid")
    with pytest.raises(ValueError, match="phi_mean"):
        ext.dQ_first_order(PAPER, g, phi_mean=0.2)
    with pytest.raises(ValueError, match="n must be"):
        ext.dQ_first_order(PAPER, g, n=4)
    drift = lambda t, derivative=0: np.asarray(t, dtype=float) if derivative == 0 else np.ones_like(np.asarray(t, dtype=float))  # noqa: E731
    with pytest.raises(ValueError, match="gait must be 1-periodic"):
        ext.dQ_first_order(PAPER, drift)
    with pytest.raises(ValueError, match="p must be"):
        ext.dQ_first_order({"eps": 0.4}, g)
