"""Collocation in time: the scheme, one-interval equations, and interpolation.

Used by the time-stepper (:mod:`swimoc.solvers.timestep`), the periodic
collocation orbit solver (:mod:`swimoc.solvers.orbit_collocation`) and the
optimal-control transcription (:mod:`swimoc.ocp`).  On an interval
``[t_k, t_k + h]`` the state is the polynomial through ``x_k`` (at tau = 0) and
the stage values ``X_j`` at the collocation points ``tau_j`` (j = 1..d);
the DAE is imposed at the stages.  Radau IIA (``scheme='radau'``, the default)
is stiffly accurate and L-stable, which the tail needs: its method-of-lines
eigenvalues reach ``lam_N / eps``.  Legendre (Gauss) points are offered for
comparison; they are A-stable but not L-stable.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

__all__ = ["CollocationScheme", "collocation_residuals", "dae_callables", "lagrange_basis"]

SCHEMES = ("radau", "legendre")


@dataclass(frozen=True)
class CollocationScheme:
    """Lagrange collocation of degree ``d`` on the points of ``scheme``.

    Attributes
    ----------
    tau : (d+1,) array
        0 followed by the d collocation points in (0, 1].
    C : (d+1, d+1) array
        ``C[r, j]`` = derivative at ``tau_j`` of the r-th Lagrange basis polynomial.
    D : (d+1,) array
        Basis polynomials evaluated at tau = 1 (continuity).
    B : (d+1,) array
        Quadrature weights: ``int_0^1 l_r(tau) dtau``.
    """

    degree: int = 3
    scheme: str = "radau"
    tau: np.ndarray = field(init=False, repr=False)
    C: np.ndarray = field(init=False, repr=False)
    D: np.ndarray = field(init=False, repr=False)
    B: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if isinstance(self.degree, bool) or int(self.degree) != self.degree or not 1 <= self.degree <= 9:
            raise ValueError(f"degree must be an integer in [1, 9], got {self.degree!r}")
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {self.scheme!r}")
        d = int(self.degree)
        key = (d, self.scheme)
        if key not in _TABLES:  # computed once per (degree, scheme): the arrays are read-only
            _TABLES[key] = _tables(d, self.scheme)
        for name, val in zip(("tau", "C", "D", "B"), _TABLES[key]):
            object.__setattr__(self, name, val)
        object.__setattr__(self, "degree", d)

    @property
    def order(self) -> int:
        """Classical order at the interval ends (2d-1 Radau, 2d Legendre)."""
        return 2 * self.degree - 1 if self.scheme == "radau" else 2 * self.degree

    def lagrange(self, tau: np.ndarray) -> np.ndarray:
        """Values of the d+1 Lagrange basis polynomials at ``tau`` (shape (d+1, len(tau)))."""
        return lagrange_basis(self.tau, tau)


def lagrange_basis(nodes: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Values at ``tau`` of the Lagrange basis polynomials through ``nodes`` (shape (len(nodes), len(tau)))."""
    nodes = np.asarray(nodes, dtype=float)
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    L = np.ones((nodes.size, tau.size))
    for r in range(nodes.size):
        for s in range(nodes.size):
            if s != r:
                L[r] *= (tau - nodes[s]) / (nodes[r] - nodes[s])
    return L


_TABLES: dict = {}


def _tables(d: int, scheme: str) -> tuple:
    """``(tau, C, D, B)`` of the degree-``d`` scheme (read-only arrays)."""
    tau = np.array([0.0] + list(ca.collocation_points(d, scheme)))
    C = np.zeros((d + 1, d + 1))
    D = np.zeros(d + 1)
    B = np.zeros(d + 1)
    for r in range(d + 1):
        coeffs = np.poly1d([1.0])
        for s in range(d + 1):
            if s != r:
                coeffs *= np.poly1d([1.0, -tau[s]]) / (tau[r] - tau[s])
        D[r] = coeffs(1.0)
        dp = np.polyder(coeffs)
        C[r] = dp(tau)
        B[r] = np.polyint(coeffs)(1.0)
    for val in (tau, C, D, B):
        val.setflags(write=False)
    return tau, C, D, B


def collocation_residuals(ode, alg, scheme: CollocationScheme, h, x0, X, Z, U):
    """Collocation equations of one interval (symbolic or numeric).

    Parameters
    ----------
    ode, alg : casadi.Function
        ``ode(x, z, u)`` and ``alg(x, z, u)``.
    scheme : CollocationScheme
    h : step length
    x0 : state at the start of the interval
    X, Z, U : lists of length d: stage states, algebraics and inputs

    Returns
    -------
    (residuals, x_end)
        ``residuals`` a list of expressions that vanish on the solution,
        ``x_end`` the state at the end of the interval (continuity).
    """
    d = scheme.degree
    pts = [x0] + list(X)
    res = []
    for j in range(1, d + 1):
        xp = scheme.C[0, j] * pts[0]
        for r in range(1, d + 1):
            xp = xp + scheme.C[r, j] * pts[r]
        res.append(h * ode(X[j - 1], Z[j - 1], U[j - 1]) - xp)
        if alg is not None:
            res.append(alg(X[j - 1], Z[j - 1], U[j - 1]))
    x_end = scheme.D[0] * pts[0]
    for r in range(1, d + 1):
        x_end = x_end + scheme.D[r] * pts[r]
    return res, x_end


def dae_callables(dae, psym=None):
    """``ode(x, z, u)`` and ``alg(x, z, u)`` callables; with ``psym`` they close over the parameter symbols."""
    if psym is None:
        f = dae.functions()
        return f["ode"], f["alg"]
    args = [dae.x, dae.z, dae.u, psym]
    fo = ca.Function("ode_p", args, [dae.ode])
    fa = ca.Function("alg_p", args, [dae.alg])
    return (lambda x, z, u: fo(x, z, u, psym)), (lambda x, z, u: fa(x, z, u, psym))
