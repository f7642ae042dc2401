"""The internally actuated swimmer (paper, Section 4): tail hinged to the cargo.

The joint angle alpha between cargo axis e_phi and tail axis e_theta,
theta = phi + alpha, is driven by an internal torque.  Model (tail frame)::

(int1)  eps(u^y + x thetadot + y_t + (gamma-1) u^x y_x) = -y_xxxx + eps (gamma u^x (x-1) y_x)_x
(int2)  -(eta+gamma) u^x + eta rho phidot sin(alpha) + gamma thetadot int y
        - (gamma-1) int (u^y + x thetadot) y_x = 0
(int3)  -eta u^y + eta rho phidot cos(alpha) - y_xxx(0)/eps = 0
(int4)  -(eta_rot + eta rho^2) phidot + eta rho (u^x sin(alpha) + u^y cos(alpha)) + y_xx(0)/eps = 0
(qdot)  Qdot = u^x e_theta + u^y e_theta_perp - rho phidot e_phi_perp
        tau_int = -y_xx(0) e3 = eps tau~ e3

(int4) follows from (mbal_int) with R(0) - Q = rho e_phi and
e_phi x e_theta = sin(alpha), e_phi x e_theta_perp = cos(alpha).

Method of lines as for the external swimmer (Legendre-Galerkin modes).  The
tension term tested with psi_k integrates by parts without boundary terms
((x-1) vanishes at the tip, psi_k at the cargo), giving

    c' = -(lam/eps) c - m u^y - n thetadot - u^x ((gamma-1) D + gamma E) c

and the weak form with v = 1 and v = x gives the cargo's shear and moment

    y_xxx(0)/eps = u^y + thetadot/2 + m.c' + (gamma-1) u^x y(1)
    y_xx(0)/eps  = -(u^y/2 + thetadot/3 + n.c' + (gamma-1) u^x (y(1) - m.c)) + gamma u^x m.c

The model is bilinear (u^x multiplies the tail state), so its periodic orbit is
found by the collocation/Newton solver.  The physically meaningful range is
|alpha| <= pi/2 (closed: at |alpha| = pi/2 the tail touches the cargo, the
paper's own limit case of Fig. 5); gaits leaving it are rejected.  Optimal
control keeps the strict bound |alpha| < pi/2 (swimoc.ocp).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from swimoc.physics.base import DRIVES, SwimmerModel, unit_vectors
from swimoc.physics.dae import SwimmerDAE
from swimoc.registry import swimmer

__all__ = ["InternalSwimmer", "DRIVES", "DEFAULT_MODES", "ALPHA_LIMIT"]

#: Default number of tail modes of the internal swimmer (the registry's ``default_modes``).
DEFAULT_MODES = swimmer("internal").default_modes

#: |alpha| must not exceed this (beyond, the tail would fold back into the cargo); the bound itself, where the
#: tail touches the cargo, is allowed for prescribed angles (the paper's Fig. 5 gait (pi/2) sin 2 pi t).
ALPHA_LIMIT = np.pi / 2
#: Round-off slack on the closed bound (a gait evaluating to pi/2 (1 + 1e-16) is on it).
_ALPHA_SLACK = 1e-12


def _beyond_limit(amax: float) -> bool:
    """True if ``amax`` exceeds the closed bound ``|alpha| <= pi/2`` (beyond round-off)."""
    return not amax <= ALPHA_LIMIT + _ALPHA_SLACK


class InternalSwimmer(SwimmerModel):
    """Internally actuated swimmer: parameters + drive + tail discretisation.

    Parameters
    ----------
    params : Params
    drive : {'angle', 'torque'}
        Prescribed joint angle alpha(t), or prescribed joint torque
        tau~(t) (tau_int = eps tau~; alpha is then a state).
    modes : int, optional
        Number of tail modes (default :data:`DEFAULT_MODES`; ``nodes`` is its deprecated alias).

    States: tail modes ``c``, [``alpha`` for the torque drive], ``phi``
    (drifts by dphi per cycle), ``Q``.  Algebraic: ``ux, uy, phidot``
    [, ``alphadot``].
    """

    kind = "internal"
    angle = "alpha"
    #: default collocation intervals per period for the periodic orbit (see
    #: tests/test_internal.py::test_default_resolution_within_2e3 and results/convergence)
    default_intervals = swimmer("internal").default_intervals
    #: bound on |alpha| (the tail would fold onto the cargo)
    angle_limit = ALPHA_LIMIT

    def _build(self) -> SwimmerDAE:
        p, b, N = self.params, self.basis, self.basis.n_modes
        lam, m, n, end = (ca.DM(a) for a in (b.lam, b.m, b.n, b.end))
        T = (p.gamma - 1.0) * ca.DM(b.D) + p.gamma * ca.DM(b.E)
        c = ca.SX.sym("c", N)
        phi = ca.SX.sym("phi")
        Q = ca.SX.sym("Q", 2)
        ux, uy, phidot = ca.SX.sym("ux"), ca.SX.sym("uy"), ca.SX.sym("phidot")
        if self.drive == "angle":
            alpha, alphadot = ca.SX.sym("alpha"), ca.SX.sym("alphadot")
            u = ca.vertcat(alpha, alphadot)
        else:
            alpha, alphadot, tau = ca.SX.sym("alpha"), ca.SX.sym("alphadot"), ca.SX.sym("tau")
            u = tau
        thetadot = phidot + alphadot
        cdot = -(lam / p.eps) * c - m * uy - n * thetadot - ux * ca.mtimes(T, c)
        mc, tip = ca.dot(m, c), ca.dot(end, c)
        shear = uy + thetadot / 2.0 + ca.dot(m, cdot) + (p.gamma - 1.0) * ux * tip  # y_xxx(0)/eps
        moment = -(uy / 2.0 + thetadot / 3.0 + ca.dot(n, cdot) + (p.gamma - 1.0) * ux * (tip - mc)) \
            + p.gamma * ux * mc  # y_xx(0)/eps
        sa, ca_ = ca.sin(alpha), ca.cos(alpha)
        g2 = -(p.eta + p.gamma) * ux + p.eta * p.rho * phidot * sa + p.gamma * thetadot * mc \
            - (p.gamma - 1.0) * (uy * tip + thetadot * (tip - mc))
        g3 = -p.eta * uy + p.eta * p.rho * phidot * ca_ - shear
        g4 = -(p.eta_rot + p.eta * p.rho**2) * phidot + p.eta * p.rho * (ux * sa + uy * ca_) + moment
        torque = -moment  # tau~ = tau_int / eps
        e_th, e_th_perp = unit_vectors(phi + alpha)
        _, e_phi_perp = unit_vectors(phi)
        qdot = ux * e_th + uy * e_th_perp - p.rho * phidot * e_phi_perp
        outputs = {"Qdot": qdot, "torque": torque, "phi": phi, "phidot": phidot, "alpha": alpha,
                   "alphadot": alphadot, "ux": ux, "uy": uy, "tip": tip}
        c_names = tuple(f"c{k}" for k in range(N))
        if self.drive == "angle":
            x = ca.vertcat(c, phi, Q)
            z = ca.vertcat(ux, uy, phidot)
            ode = ca.vertcat(cdot, phidot, qdot)
            alg = ca.vertcat(g2, g3, g4)
            x_names = c_names + ("phi", "Qx", "Qy")
            z_names, u_names = ("ux", "uy", "phidot"), ("alpha", "alphadot")
            periodic = (True,) * N + (False, False, False)
        else:
            x = ca.vertcat(c, alpha, phi, Q)
            z = ca.vertcat(ux, uy, phidot, alphadot)
            ode = ca.vertcat(cdot, alphadot, phidot, qdot)
            alg = ca.vertcat(g2, g3, g4, tau - torque)
            x_names = c_names + ("alpha", "phi", "Qx", "Qy")
            z_names, u_names = ("ux", "uy", "phidot", "alphadot"), ("tau",)
            periodic = (True,) * N + (True, False, False, False)
        return SwimmerDAE(name=f"internal-{self.drive}", x=x, z=z, u=u, ode=ode, alg=alg, x_names=x_names,
                          z_names=z_names, u_names=u_names, outputs=outputs, periodic=periodic, core=None)

    def check_gait(self, gait) -> None:
        """Angle drive: reject gaits with max |alpha| > pi/2 (ValueError naming alpha)."""
        if self.drive == "angle":
            amax = float(np.max(np.abs(gait(np.linspace(0.0, 1.0, 2049)))))
            if _beyond_limit(amax):
                raise ValueError(f"alpha must stay in |alpha| <= pi/2 for the internal swimmer; "
                                 f"the gait reaches |alpha| = {amax:.4g}")

    def check_orbit(self, orbit) -> None:
        """Torque drive: the realised alpha(t) must stay in |alpha| <= pi/2."""
        amax = float(np.max(np.abs(orbit.sample("alpha"))))
        if _beyond_limit(amax):
            raise ValueError(f"alpha must stay in |alpha| <= pi/2 for the internal swimmer; the torque "
                             f"drives it to |alpha| = {amax:.4g}: lower the torque")

    def inputs(self, gait, t: np.ndarray) -> np.ndarray:
        """Drive inputs at times ``t`` (checks |alpha| <= pi/2 for the angle drive)."""
        u = super().inputs(gait, t)
        if self.drive == "angle" and _beyond_limit(float(np.max(np.abs(u[0])))):
            raise ValueError(f"alpha must stay in |alpha| <= pi/2 for the internal swimmer; "
                             f"the gait reaches |alpha| = {np.max(np.abs(u[0])):.4g}")
        return u

