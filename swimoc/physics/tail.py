"""Legendre-Galerkin discretisation of the clamped-free elastic tail.

The tail deflection ``y(x, t)`` on ``0 <= x <= 1`` satisfies the attachment
conditions ``y(0) = y_x(0) = 0`` (eq. attach) and the free-end conditions
``y_xx(1) = y_xxx(1) = 0`` (eq. BC).  We use the conforming spectral Galerkin
space (Shen's Legendre method for fourth-order problems)

    phi_j(x) = int_0^x int_0^s P_j(2r - 1) dr ds,     j = 0 .. N-1,

i.e. all polynomials of degree <= N+1 that vanish to first order at the cargo.
The free-end conditions are natural: they come out of the weak form.  The
stiffness matrix ``int phi_i'' phi_j''`` is diagonal (``delta_ij / (2j+1)``),
the mass matrix is computed exactly by Gauss quadrature, and we change basis
to the discrete clamped-free eigenmodes ``psi_k`` (``K v = lambda M v``): the
mass matrix is the identity and the stiffness is ``diag(lambda_k)`` with
``lambda_k -> beta_k**4`` (``beta_1 = 1.8751``).

Order of accuracy: for the swimmer's analytic solutions the Galerkin error
decays exponentially (spectrally) in N; ``tests/test_tail.py`` shows it on a
static load with a polynomial solution (exact once N+1 >= its degree) and on
time-periodic problems.  The boundary shear and moment at the cargo are
never taken by differentiating the series: they are the reactions given by the
weak form with the rigid test functions v = 1 and v = x (see
:mod:`swimoc.physics.external`), which converge at the same rate as the
solution itself (NOTES.md, "Boundary shear and moment").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as npleg

__all__ = ["TailBasis", "tail_basis"]

#: Mode values on recently used small grids (validity indicators, plots evaluate the same grid per orbit).
_MODE_VALUES: dict = {}


def _phi_legendre_coeffs(n_modes: int) -> list[np.ndarray]:
    """Legendre-series coefficients (in xi = 2x - 1) of phi_j, j < n_modes.

    d/dx = 2 d/dxi, so phi_j = (1/4) int int P_j dxi dxi with both
    integration constants fixed at xi = -1 (x = 0).
    """
    out = []
    for j in range(n_modes):
        c = np.zeros(j + 1)
        c[j] = 1.0
        out.append(npleg.legint(c, m=2, lbnd=-1.0) / 4.0)
    return out


@dataclass(frozen=True)
class TailBasis:
    """Orthonormal discrete clamped-free modes of the tail (see module docs).

    Attributes are read-only numpy arrays; ``k`` indexes modes.

    ``lam``     stiffness eigenvalues, ``int psi_k'' psi_l'' = lam_k delta_kl``
    ``m``       ``int_0^1 psi_k dx``
    ``n``       ``int_0^1 x psi_k dx``
    ``end``     ``psi_k(1)`` (tip deflection)
    ``D``       ``D[k, l] = int_0^1 psi_l' psi_k dx``
    ``E``       ``E[k, l] = int_0^1 (x - 1) psi_l' psi_k' dx``
    """

    n_modes: int
    lam: np.ndarray = field(repr=False)
    m: np.ndarray = field(repr=False)
    n: np.ndarray = field(repr=False)
    end: np.ndarray = field(repr=False)
    D: np.ndarray = field(repr=False)
    E: np.ndarray = field(repr=False)
    _coef: np.ndarray = field(repr=False)  # (n_modes, n_modes + 2) Legendre coefficients of psi_k in xi

    def shape(self, c: np.ndarray, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Deflection ``y(x) = sum_k c_k psi_k(x)`` (or its x-derivative).

        ``c`` has shape ``(n_modes,)`` or ``(n_modes, nt)``; the result has
        shape ``x.shape`` or ``x.shape + (nt,)``.
        """
        x = np.asarray(x, dtype=float)
        vals = self.modes(x, derivative)  # (n_modes,) + x.shape
        c = np.asarray(c, dtype=float)
        if vals.ndim == 2:  # the common case, one matrix product (no tensordot bookkeeping)
            return vals.T @ c
        return np.tensordot(np.moveaxis(vals, 0, -1), c, axes=(-1, 0))

    def modes(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Mode values ``psi_k^(derivative)(x)``, shape ``(n_modes,) + x.shape`` (cached for small grids)."""
        x = np.asarray(x, dtype=float)
        key = (self.n_modes, int(derivative), x.shape, x.tobytes()) if x.size <= 4096 else None
        hit = _MODE_VALUES.get(key) if key is not None else None
        if hit is not None:
            return hit
        xi = 2.0 * x - 1.0
        coef = self._coef
        if derivative:
            coef = npleg.legder(coef.T, m=derivative).T * 2.0**derivative
        vals = npleg.legval(xi, coef.T)
        if key is not None:
            if len(_MODE_VALUES) >= 64:
                _MODE_VALUES.pop(next(iter(_MODE_VALUES)))
            vals.setflags(write=False)
            _MODE_VALUES[key] = vals
        return vals


@lru_cache(maxsize=32)
def tail_basis(n_modes: int) -> TailBasis:
    """The Legendre-Galerkin tail basis with ``n_modes`` modes (cached).

    ``n_modes`` must be an integer in [2, 60].  The discretisation error is
    ~1e-11 by N = 8 for the swimmers' orbits, while round-off grows with the
    stiffness ``lam_N ~ N**8`` (dQ loses ~1e-10 relative at N = 24): there is
    no reason to go beyond ~16 modes.
    """
    if isinstance(n_modes, bool) or int(n_modes) != n_modes:
        raise ValueError(f"nodes (number of tail modes) must be an integer, got {n_modes!r}")
    n_modes = int(n_modes)
    if not 2 <= n_modes <= 60:
        raise ValueError(f"nodes (number of tail modes) must be in [2, 60], got {n_modes}")
    deg = n_modes + 1
    phis = _phi_legendre_coeffs(n_modes)
    P = np.zeros((n_modes, deg + 1))  # Legendre coefficients of phi_j (rows)
    for j, c in enumerate(phis):
        P[j, : c.size] = c
    # Gauss-Legendre on [0,1], exact for products of degree <= 2*deg + 2
    xg, wg = npleg.leggauss(deg + 3)
    xq = 0.5 * (xg + 1.0)
    wq = 0.5 * wg
    V = npleg.legval(xg, P.T)  # (n_modes, nq) phi_j(x_q)
    mass = (V * wq) @ V.T
    stiff = np.diag(1.0 / (2.0 * np.arange(n_modes) + 1.0))
    # generalised symmetric eigenproblem by Cholesky reduction (what LAPACK sygv does), in numpy:
    # keeps scipy.linalg out of the start-up of every model
    Linv = np.linalg.inv(np.linalg.cholesky(mass))
    lam, w = np.linalg.eigh(Linv @ stiff @ Linv.T)
    vec = Linv.T @ w  # vec.T @ mass @ vec = I
    # fix the sign of each mode: positive tip deflection
    tip = npleg.legval(1.0, P.T) @ vec
    vec = vec * np.where(tip < 0, -1.0, 1.0)
    coef = vec.T @ P  # psi_k Legendre coefficients
    psi = npleg.legval(xg, coef.T)  # (n_modes, nq)
    dpsi = npleg.legval(xg, npleg.legder(coef.T)) * 2.0
    m = psi @ wq
    n = psi @ (wq * xq)
    end = npleg.legval(1.0, coef.T)
    D = (psi * wq) @ dpsi.T  # D[k,l] = int psi_l' psi_k
    E = (dpsi * (wq * (xq - 1.0))) @ dpsi.T
    arrays = dict(lam=lam, m=m, n=n, end=end, D=D, E=E, _coef=coef)
    for a in arrays.values():
        a.setflags(write=False)
    return TailBasis(n_modes=n_modes, **arrays)
