"""The geometrically nonlinear swimmer as a :class:`~swimoc.physics.dae.SwimmerDAE`.

Physics (non-dimensional as the paper: lengths by L, forces by B/L^2, moments
by B/L, time by 1/omega; eps the Machin number): an inextensible Kirchhoff
filament with bending moment = curvature, resistive-force drag
``eps (V + (gamma-1)(V.t)t)`` per length, a spherical cargo of radius rho with
drags ``eps eta`` (translation) and ``eps eta_rot`` (rotation), all inertia
neglected.  Nothing is linearised.

Discretisation: the tangent angle ``theta = beta + sum_k c_k psi_k(s)``
(:mod:`swimoc.physics.nonlinear.basis`) and the virtual-power (Ritz-Galerkin)
form of the overdamped balances.  With the half-dissipation per eps

    D = Dt(c, c', u^x, u^y, beta')                                (tail, :mod:`.kinematics`)
      + eta |Qdot|^2 / 2 + eta_rot phidot^2 / 2                   (cargo)

and the elastic energy ``eps^-1 |c|^2 / 2`` per eps, the equations are, for
every generalised velocity v with conjugate drive force F_v,

    dD/dv + d(|c|^2 / (2 eps))/dq_v = F_v / eps.

The generalised velocities are the joint velocity (u^x, u^y) in the
tail-base frame, the cargo rate phidot, the joint rate alphadot (internal
swimmer; beta = phi + alpha) and the modal rates c'.  The equations are
affine in them (D is quadratic), so they are the algebraic part of the DAE
with ``x' = (c', [alpha'], [phi'], Qdot)``:

* the u^x, u^y equations are the total force balance of tail + cargo;
* the phidot equation is the total moment balance (external: = the external
  torque eps tau~; internal: = 0);
* the alphadot equation (internal) is the moment balance of the tail about
  the joint, = the joint torque eps tau~;
* the c' equations are the shape (bending) balance.

The cargo centre is ``Q = r(0) - rho e_phi``; in the tail-base frame
``Qdot = (u^x - rho phidot sin alpha, u^y - rho phidot cos alpha)``.

Tension and the boundary shear/moment are reactions of the weak form and
never differentiated from the series; the free-end conditions are natural.
"""

from __future__ import annotations

import casadi as ca

from swimoc.params import Params
from swimoc.physics.base import SwimmerModel, check_drive, resolve_modes, unit_vectors
from swimoc.physics.dae import SwimmerDAE
from swimoc.physics.nonlinear.basis import AngleBasis, angle_basis
from swimoc.physics.nonlinear.kinematics import tail_dissipation, tail_geometry

__all__ = ["NonlinearSwimmer", "DEFAULT_MODES"]

#: Default number of tangent-angle modes (convergence: tests/test_nonlinear_physics.py, results/nonlinear/convergence.md).
DEFAULT_MODES = 8


class _Block:
    """Variables of one kind (states or algebraics) collected in DAE order."""

    def __init__(self) -> None:
        self.syms, self.names, self.eqs, self.periodic = [], [], [], []

    def add(self, sym, name: str, eq, periodic: bool = True) -> None:
        self.syms.append(sym)
        self.names.append(name)
        self.eqs.append(eq)
        self.periodic.append(periodic)

    def symbols(self) -> ca.SX:
        return ca.vertcat(*self.syms)

    def equations(self) -> ca.SX:
        return ca.vertcat(*self.eqs)


class NonlinearSwimmer(SwimmerModel):
    """Base of the nonlinear external and internal swimmers.

    Parameters
    ----------
    params : Params
        Non-dimensional numbers (eps, rho, gamma, eta, eta_rot).
    drive : {'angle', 'torque'}
        Prescribed angle (phi or alpha) or prescribed torque tau~ (torque / eps).
    modes : int, optional
        Number N of tangent-angle modes (default :data:`DEFAULT_MODES`).
    nodes : int, optional
        Deprecated name of ``modes``.
    n_quad : int, optional
        Arc-length quadrature points (default N + 8).
    """

    kind = "swimmer"
    model_name = "nonlinear"
    default_intervals = 32
    angle = "phi"

    def __init__(self, params: Params, drive: str = "angle", modes: int | None = None, *,
                 nodes: int | None = None, n_quad: int | None = None) -> None:
        if not isinstance(params, Params):
            raise TypeError(f"params must be a swimoc.Params, got {type(params).__name__}")
        modes = resolve_modes(modes, nodes)
        self.params = params
        self.drive = check_drive(drive)
        self.basis: AngleBasis = angle_basis(DEFAULT_MODES if modes is None else modes, n_quad)
        self.modes = self.basis.n_modes
        self.dae: SwimmerDAE = self._build()

    # ---------------------------------------------------------------- assembly
    def _assemble(self, internal: bool) -> SwimmerDAE:
        p, b, N = self.params, self.basis, self.basis.n_modes
        c, cdot = ca.SX.sym("c", N), ca.SX.sym("cdot", N)
        Q = ca.SX.sym("Q", 2)
        ux, uy = ca.SX.sym("ux"), ca.SX.sym("uy")
        phi, phidot = ca.SX.sym("phi"), ca.SX.sym("phidot")
        alpha, alphadot = (ca.SX.sym("alpha"), ca.SX.sym("alphadot")) if internal else (ca.SX(0), ca.SX(0))
        tau = ca.SX.sym("tau")
        geom = tail_geometry(b, c)
        D = tail_dissipation(b, p.gamma, c, cdot, ux, uy, phidot + alphadot, geom)
        sa, cs = ca.sin(alpha), ca.cos(alpha)
        qb = ca.vertcat(ux - p.rho * phidot * sa, uy - p.rho * phidot * cs)  # Qdot in the tail-base frame
        D = D + 0.5 * p.eta * ca.dot(qb, qb) + 0.5 * p.eta_rot * phidot**2
        g_u = ca.gradient(D, ca.vertcat(ux, uy))
        g_c = ca.gradient(D, cdot) + c / p.eps
        g_phi = ca.gradient(D, phidot)
        g_alpha = ca.gradient(D, alphadot) if internal else None
        torque = g_alpha if internal else g_phi
        rate = alphadot if internal else phidot
        e_b, e_b_perp = unit_vectors(phi + alpha)
        qdot = qb[0] * e_b + qb[1] * e_b_perp
        dphi_ds0 = ca.dot(ca.DM(b.modes(0.0, 1)), c)  # curvature at the joint = bending moment m(0)
        outputs = {"Qdot": qdot, "torque": torque, "phi": phi, "phidot": phidot, "ux": ux, "uy": uy,
                   "tip": geom["tip"][1], "tip_x": geom["tip"][0],
                   "power": torque * rate, "dissipation": 2.0 * D, "energy": 0.5 * ca.dot(c, c) / p.eps,
                   "moment0": dphi_ds0}
        if internal:
            outputs.update(alpha=alpha, alphadot=alphadot)
        xs, zs = _Block(), _Block()  # (symbol, name, equation[, periodic]) in DAE order
        for k in range(N):
            xs.add(c[k], f"c{k}", cdot[k], True)
        zs.add(ux, "ux", g_u[0])
        zs.add(uy, "uy", g_u[1])
        if self.drive == "angle":
            u = ca.vertcat(alpha, alphadot) if internal else ca.vertcat(phi, phidot)
            u_names = ("alpha", "alphadot") if internal else ("phi", "phidot")
        else:
            u, u_names = tau, ("tau",)
        if internal:
            if self.drive == "torque":
                xs.add(alpha, "alpha", alphadot, True)
            xs.add(phi, "phi", phidot, False)
            zs.add(phidot, "phidot", g_phi)
            if self.drive == "torque":
                zs.add(alphadot, "alphadot", g_alpha - tau)
        elif self.drive == "torque":
            xs.add(phi, "phi", phidot, True)  # periodic up to a constant: the orbit fixes its mean
            zs.add(phidot, "phidot", g_phi - tau)
        xs.add(Q[0], "Qx", qdot[0], False)
        xs.add(Q[1], "Qy", qdot[1], False)
        for k in range(N):
            zs.add(cdot[k], f"cdot{k}", g_c[k])
        return SwimmerDAE(
            name=f"{self.kind}-{self.drive}-nonlinear",
            x=xs.symbols(), z=zs.symbols(), u=u, ode=xs.equations(), alg=zs.equations(),
            x_names=tuple(xs.names), z_names=tuple(zs.names), u_names=u_names,
            outputs=outputs, periodic=tuple(xs.periodic), core=None,
        )

    def describe(self) -> dict:
        """JSON-ready description of the model and its discretisation."""
        return {"swimmer": self.kind, "model": self.model_name, "drive": self.drive, "modes": self.modes,
                "nodes": self.modes, "n_quad": self.basis.n_quad,
                "discretisation": "tangent-angle Ritz-Galerkin (integrated Legendre modes), Gauss quadrature in s",
                "params": self.params.to_dict()}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.params!r}, drive={self.drive!r}, modes={self.modes})"
