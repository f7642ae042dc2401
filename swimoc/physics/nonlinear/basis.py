"""Tangent-angle basis of the inextensible tail, with its arc-length quadrature.

The tail centreline is parametrised by arc length ``s`` in [0, 1] through its
tangent angle measured from the tail's base direction e_beta,

    theta(s, t) = beta(t) + vartheta(s, t),   vartheta = sum_k c_k(t) psi_k(s),

so inextensibility ``|r_s| = 1`` holds exactly and the tension never appears
(it is the Lagrange multiplier of a constraint the parametrisation satisfies
identically).  The basis functions are integrated Legendre polynomials

    psi_k(s) = sqrt(2k + 1) int_0^s P_k(2r - 1) dr,     k = 0 .. N-1,

i.e. all polynomials of degree <= N that vanish at the joint (vartheta(0) = 0:
the clamp / hinge fixes the base direction).  They are orthonormal in the
bending energy: ``int_0^1 psi_k' psi_l' ds = delta_kl``, so the elastic energy
is ``|c|^2 / 2``.  The free-end conditions (zero moment theta_s(1) = 0 and
zero force) are natural: they come out of the weak (virtual-power) form.

In the small-deflection limit ``vartheta ~ y_x`` and this space is exactly the
derivative of the linear model's Legendre-Galerkin space (polynomials of
degree <= N+1 with y(0) = y_x(0) = 0, :mod:`swimoc.physics.tail`), so the
linearised nonlinear model is the linear Galerkin model on the same space.

Integrals along the tail use ``n_quad`` Gauss-Legendre points, and the
cumulative integrals ``int_0^s`` (positions, velocities) an integration matrix
``S`` that integrates the degree ``n_quad - 1`` interpolant through those
points exactly: both spectrally accurate for the smooth (analytic) integrands
of the model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as npleg

__all__ = ["AngleBasis", "angle_basis", "default_quadrature"]


def default_quadrature(n_modes: int) -> int:
    """Default number of arc-length quadrature points for ``n_modes`` modes: ``n_modes + 6``.

    The integrands (products of the velocity with cos/sin of the angle) are
    not polynomials; at eps = 10 and unit amplitude, ``N + 2`` points already
    change dQ by < 1e-7 relative against ``N + 8`` (results/nonlinear/convergence),
    and ``N + 6`` leaves a margin for large deflections.
    """
    return int(n_modes) + 6


@dataclass(frozen=True)
class AngleBasis:
    """Tangent-angle modes and the arc-length quadrature (see module docs); the attributes are read-only arrays.

    Attributes
    ----------
    n_modes : int
        N, number of modes.
    s, w : (M,) arrays
        Gauss-Legendre nodes and weights on [0, 1].
    psi : (N, M) array
        ``psi_k(s_q)``.
    S : (M, M) array
        Cumulative integration matrix: ``(S f)_q ~ int_0^{s_q} f(s) ds`` for
        samples ``f_p = f(s_p)``.
    """

    n_modes: int
    n_quad: int
    s: np.ndarray = field(repr=False)
    w: np.ndarray = field(repr=False)
    psi: np.ndarray = field(repr=False)
    S: np.ndarray = field(repr=False)
    _coef: np.ndarray = field(repr=False)  # (N, N+1) Legendre coefficients (in xi = 2s - 1) of psi_k

    def modes(self, s: np.ndarray, derivative: int = 0) -> np.ndarray:
        """``psi_k^(derivative)(s)``, shape ``(n_modes,) + s.shape``."""
        xi = 2.0 * np.asarray(s, dtype=float) - 1.0
        coef = self._coef
        if derivative:
            coef = npleg.legder(coef.T, m=derivative).T * 2.0**derivative
        return npleg.legval(xi, coef.T)

    def angle(self, c: np.ndarray, s: np.ndarray, derivative: int = 0) -> np.ndarray:
        """``vartheta(s) = sum_k c_k psi_k(s)`` (or a derivative; derivative 1 is the curvature).

        ``c`` has shape ``(n_modes,)`` or ``(n_modes, nt)``; the result has shape
        ``s.shape`` or ``s.shape + (nt,)``.
        """
        vals = self.modes(s, derivative)
        return np.tensordot(np.moveaxis(vals, 0, -1), np.asarray(c, dtype=float), axes=(-1, 0))

    def centreline(self, c: np.ndarray, s: np.ndarray, n_fine: int = 64) -> tuple[np.ndarray, np.ndarray]:
        """Centreline ``(x(s), y(s))`` in the tail-base frame (joint at the origin, e_beta along x).

        Integrates ``(cos vartheta, sin vartheta)`` by Gauss quadrature of
        ``n_fine`` points on each ``[0, s_j]``.  ``c`` as in :meth:`angle`.
        """
        s = np.asarray(s, dtype=float)
        xg, wg = npleg.leggauss(n_fine)
        flat = s.ravel()
        nodes = 0.5 * (xg[None, :] + 1.0) * flat[:, None]  # (ns, n_fine)
        weights = 0.5 * wg[None, :] * flat[:, None]
        th = self.angle(c, nodes)  # (ns, n_fine[, nt])
        if th.ndim == 2:
            x = np.sum(weights * np.cos(th), axis=1)
            y = np.sum(weights * np.sin(th), axis=1)
            return x.reshape(s.shape), y.reshape(s.shape)
        x = np.einsum("ij,ijt->it", weights, np.cos(th))
        y = np.einsum("ij,ijt->it", weights, np.sin(th))
        return x.reshape(s.shape + x.shape[-1:]), y.reshape(s.shape + y.shape[-1:])

    def shape(self, c: np.ndarray, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Lateral deflection ``y(s)`` of the centreline at arc length ``s = x`` (tail-base frame).

        The counterpart of :meth:`swimoc.physics.tail.TailBasis.shape` used by
        :meth:`OrbitResult.tail_shape` and the snapshot plots; for small
        deflections arc length and abscissa agree to second order.
        ``derivative`` must be 0.
        """
        if derivative:
            raise ValueError("AngleBasis.shape: only derivative=0 (use angle() for derivatives)")
        return self.centreline(c, x)[1]


@lru_cache(maxsize=64)
def angle_basis(n_modes: int, n_quad: int | None = None) -> AngleBasis:
    """The tangent-angle basis with ``n_modes`` modes and ``n_quad`` quadrature points (cached).

    ``n_modes`` must be an integer in [1, 40]; ``n_quad`` (default
    :func:`default_quadrature`) an integer in [n_modes + 1, 80].
    """
    if isinstance(n_modes, bool) or int(n_modes) != n_modes or not 1 <= int(n_modes) <= 40:
        raise ValueError(f"modes (number of tail modes) must be an integer in [1, 40], got {n_modes!r}")
    N = int(n_modes)
    M = default_quadrature(N) if n_quad is None else n_quad
    if isinstance(M, bool) or int(M) != M or not N + 1 <= int(M) <= 80:
        raise ValueError(f"n_quad must be an integer in [{N + 1}, 80], got {n_quad!r}")
    M = int(M)
    coef = np.zeros((N, N + 1))
    for k in range(N):
        e = np.zeros(k + 1)
        e[k] = 1.0
        # d/ds = 2 d/dxi: int_0^s P_k(2r-1) dr = (1/2) int_{-1}^{xi} P_k
        coef[k, : k + 2] = np.sqrt(2.0 * k + 1.0) * 0.5 * npleg.legint(e, lbnd=-1.0)
    xg, wg = npleg.leggauss(M)
    s, w = 0.5 * (xg + 1.0), 0.5 * wg
    psi = npleg.legval(xg, coef.T)
    # integration matrix: Lagrange interpolant through the Gauss nodes in the Legendre basis
    V = npleg.legvander(xg, M - 1)  # V[q, m] = P_m(xi_q)
    Vinv = (V * wg[:, None]).T * ((2.0 * np.arange(M) + 1.0) / 2.0)[:, None]  # exact discrete inverse
    Vint = np.zeros((M, M))
    for m in range(M):
        e = np.zeros(m + 1)
        e[m] = 1.0
        Vint[:, m] = 0.5 * npleg.legval(xg, npleg.legint(e, lbnd=-1.0))
    S = Vint @ Vinv
    arrays = dict(s=s, w=w, psi=psi, S=S, _coef=coef)
    for a in arrays.values():
        a.setflags(write=False)
    return AngleBasis(n_modes=N, n_quad=M, **arrays)
