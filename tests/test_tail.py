"""Legendre-Galerkin tail basis: eigenvalues, static loads, reactions, spectral order."""

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from swimoc.physics.tail import tail_basis

# roots of 1 + cos(b) cosh(b) = 0 (clamped-free beam)
BETA = np.array([1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349])


def test_eigenvalues_are_clamped_free_beam():
    b = tail_basis(14)
    assert np.allclose(b.lam[:4], BETA**4, rtol=1e-8)
    assert np.all(np.diff(b.lam) > 0)


def _static_solution(f: Polynomial) -> Polynomial:
    """Exact y with y'''' = f, y(0)=y'(0)=0, y''(1)=y'''(1)=0."""
    y3 = f.integ(lbnd=1.0)  # y''' (1) = 0
    y2 = y3.integ(lbnd=1.0)
    y1 = y2.integ(lbnd=0.0)
    return y1.integ(lbnd=0.0)


def _galerkin_static(b, load):
    x, w = np.polynomial.legendre.leggauss(60)
    x, w = 0.5 * (x + 1), 0.5 * w
    F = b.modes(x) @ (w * load(x))
    return F / b.lam  # K c = F in the orthonormal modal basis


def test_static_polynomial_load_is_exact():
    f = Polynomial([0.3, -1.0, 2.0])  # degree 2 load -> degree 6 solution
    y = _static_solution(f)
    b = tail_basis(6)  # polynomial space of degree N + 1 = 7 >= 6
    c = _galerkin_static(b, f)
    xs = np.linspace(0, 1, 41)
    assert np.max(np.abs(b.shape(c, xs) - y(xs))) < 1e-13


def test_boundary_reactions_converge_spectrally():
    """NOTES 'Boundary shear and moment': with ghost-node finite differences y_xxx(0) has an
    O(1) error at every grid size.  In the Legendre-Galerkin space the series derivatives at the
    cargo converge spectrally, and so do the weak-form reactions the models use
    (y_xxx(0) = -int y_xxxx and y_xx(0) = int x y_xxxx, applied to the load)."""
    xs, ws = np.polynomial.legendre.leggauss(60)
    xs, ws = 0.5 * (xs + 1), 0.5 * ws
    load = np.cos  # non-polynomial load: the Galerkin solution is not exact
    shear_exact = -np.sum(ws * load(xs))
    moment_exact = np.sum(ws * xs * load(xs))
    errs = []
    for N in (4, 8, 12):
        b = tail_basis(N)
        c = _galerkin_static(b, load)
        x0 = np.array([0.0])
        errs.append((abs(b.modes(x0, 3)[:, 0] @ c - shear_exact), abs(b.modes(x0, 2)[:, 0] @ c - moment_exact)))
    errs = np.array(errs)
    assert np.all(errs[-1] < 1e-8), errs
    assert np.all(errs[1] < 1e-3 * errs[0]), errs


def test_spectral_convergence_for_analytic_load():
    """Error decays faster than any power of N (exponential): each +2 modes gains > 10x."""
    load = np.exp
    # exact: y'''' = e^x with the BCs: y = e^x + cubic, fixed by the BCs
    # y''(1)=e+6a3+2a2=0, y'''(1)=e+6a3=0, y(0)=1+a0=0, y'(0)=1+a1=0
    a3 = -np.e / 6
    a2 = 0.0
    exact = lambda x: np.exp(x) - 1 - x + a2 * x**2 + a3 * x**3  # noqa: E731
    xs = np.linspace(0, 1, 201)
    errs = []
    for N in (3, 5, 7, 9):
        b = tail_basis(N)
        errs.append(np.max(np.abs(b.shape(_galerkin_static(b, load), xs) - exact(xs))))
    errs = np.array(errs)
    assert np.all(errs[1:] / errs[:-1] < 0.1), errs
    assert errs[-1] < 1e-10


def test_modal_quantities_consistent_with_shapes():
    b = tail_basis(8)
    x, w = np.polynomial.legendre.leggauss(40)
    x, w = 0.5 * (x + 1), 0.5 * w
    psi = b.modes(x)
    dpsi = b.modes(x, 1)
    assert np.allclose((psi * w) @ psi.T, np.eye(8), atol=1e-11)  # orthonormal
    assert np.allclose(psi @ w, b.m) and np.allclose(psi @ (w * x), b.n)
    assert np.allclose(b.modes(np.array([1.0]))[:, 0], b.end)
    assert np.allclose((psi * w) @ dpsi.T, b.D)
    assert np.allclose((dpsi * w * (x - 1)) @ dpsi.T, b.E)
    # attachment conditions hold exactly
    assert np.allclose(b.modes(np.array([0.0]))[:, 0], 0, atol=1e-12)
    assert np.allclose(b.modes(np.array([0.0]), 1)[:, 0], 0, atol=1e-12)


@pytest.mark.parametrize("bad", [1, 61, 2.5, True, "8"])
def test_bad_node_counts_rejected(bad):
    with pytest.raises((ValueError, TypeError), match="nodes"):
        tail_basis(bad)
