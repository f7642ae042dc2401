"""Velocities and viscous dissipation of the inextensible tail (symbolic, CasADi SX).

In the tail-base frame (e_beta, e_beta_perp) the centreline is
``r(s) = r(0) + int_0^s (cos vartheta, sin vartheta) ds'`` and, since e_beta
rotates at rate beta', the lab velocity of the material point s, written in
that frame, is

    V(s) = (u^x, u^y) + int_0^s theta_t(s') nu(s') ds',     theta_t = beta' + sum_k c_k' psi_k,
    nu = (-sin vartheta, cos vartheta)

(u^x, u^y: velocity of the joint r(0) in the same frame).  Resistive-force
theory with drag coefficients xi_perp (normal) and xi_par = gamma xi_perp
(tangential), scaled as in the paper (forces by B/L^2, time by 1/omega, so the
drag force per length is eps (V + (gamma-1)(V.t)t)), dissipates

    eps * 2 Dt,   Dt = (1/2) int_0^1 (V.nu)^2 + gamma (V.t)^2 ds.

No small-deflection approximation is made anywhere.
"""

from __future__ import annotations

import casadi as ca

from swimoc.physics.nonlinear.basis import AngleBasis

__all__ = ["tail_dissipation", "tail_geometry"]


def tail_geometry(basis: AngleBasis, c: ca.SX) -> dict[str, ca.SX]:
    """Angles, tangents and the tip position at the quadrature nodes.

    Returns ``{'vartheta': (M,), 'cos': (M,), 'sin': (M,), 'tip': (2,)}``;
    ``tip`` is ``r(1) - r(0)`` in the tail-base frame.
    """
    th = ca.mtimes(ca.DM(basis.psi.T), c)
    cs, sn = ca.cos(th), ca.sin(th)
    w = ca.DM(basis.w)
    return {"vartheta": th, "cos": cs, "sin": sn, "tip": ca.vertcat(ca.dot(w, cs), ca.dot(w, sn))}


def tail_dissipation(basis: AngleBasis, gamma: float, c: ca.SX, cdot: ca.SX, ux: ca.SX, uy: ca.SX,
                     base_rate: ca.SX, geometry: dict | None = None) -> ca.SX:
    """Half the tail's dissipation rate over eps, ``Dt`` (see module docs), as an SX scalar.

    Parameters
    ----------
    basis : AngleBasis
    gamma : float
        Drag anisotropy xi_par / xi_perp.
    c, cdot : SX (N,)
        Modal amplitudes of vartheta and their rates.
    ux, uy : SX
        Joint velocity in the tail-base frame.
    base_rate : SX
        beta', the rotation rate of the tail's base direction.
    geometry : dict, optional
        :func:`tail_geometry` of ``c`` (reused if already built).
    """
    g = tail_geometry(basis, c) if geometry is None else geometry
    cs, sn = g["cos"], g["sin"]
    rate = base_rate + ca.mtimes(ca.DM(basis.psi.T), cdot)
    S = ca.DM(basis.S)
    vx = ux + ca.mtimes(S, -rate * sn)
    vy = uy + ca.mtimes(S, rate * cs)
    vt = vx * cs + vy * sn
    vn = -vx * sn + vy * cs
    return 0.5 * ca.dot(ca.DM(basis.w), vn * vn + gamma * vt * vt)

