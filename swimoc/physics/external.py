"""The externally actuated swimmer (paper, Section 3): tail clamped to the cargo.

Model, in the frame of the tail's reference axis ``e_phi`` (theta = phi)::

(ext1)   eps (u^y + phidot x + y_t) = -y_xxxx,  y(0)=y_x(0)=0, y_xx(1)=y_xxx(1)=0
(ext2)   -(eta+gamma) u^x + gamma phidot int y - (gamma-1) int (u^y + x phidot) y_x = 0
         [longitudinal balance; NOTES item 4: as typeset this is eq. (ext2)]
(ext3)   -eps eta u^y + eps eta rho phidot - y_xxx(0) = 0        [transverse]
(mbal)   -eps eta_rot phidot + eps eta rho (u^y - rho phidot) + y_xx(0) + eps tau~ = 0
(qdot)   Qdot = u^x e_phi + (u^y - rho phidot) e_phi_perp

Method of lines: Legendre-Galerkin in x (:mod:`swimoc.physics.tail`),
``y = sum_k c_k(t) psi_k(x)``.  The tail equation tested with ``psi_k`` gives
``c' = -(lam/eps) c - m u^y - n phidot``.  The cargo's shear and moment are the
reactions of the weak form with the rigid test functions v = 1 and v = x
(exact identities ``y_xxx(0) = -int y_xxxx`` and ``y_xx(0) = int x y_xxxx``):

    y_xxx(0)/eps = u^y + phidot/2 + m.c'        y_xx(0)/eps = -(u^y/2 + phidot/3 + n.c')

so (ext3) and (mbal) become, after dividing by eps,

    (eta + 1) u^y + (1/2 - eta rho) phidot + m.c' = 0
    tau~ = (eta_rot + eta rho^2 + 1/3) phidot + (1/2 - eta rho) u^y + n.c'

and in (ext2) ``int y = m.c``, ``int (u^y + x phidot) y_x = u^y y(1) + phidot (y(1) - m.c)``.

Two drives::

``angle``   phi(t) prescribed: inputs u = (phi, phidot); the torque is an output.
``torque``  tau~(t) prescribed (tau_ext = eps tau~): input u = (tau~,), phi a state,
            phidot algebraic.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from swimoc.physics.base import DEFAULT_MODES, DRIVES, SwimmerModel, unit_vectors
from swimoc.physics.dae import LinearCore, SwimmerDAE

__all__ = ["ExternalSwimmer", "DRIVES", "DEFAULT_MODES"]


class ExternalSwimmer(SwimmerModel):
    """Externally actuated swimmer: parameters + drive + tail discretisation.

    Parameters
    ----------
    params : Params
        Non-dimensional numbers (eps, rho, gamma, eta, eta_rot).
    drive : {'angle', 'torque'}
        Prescribed angle phi(t) or prescribed torque tau~(t).
    modes : int, optional
        Number of tail modes N of the Legendre-Galerkin discretisation (default
        :data:`DEFAULT_MODES`; ``nodes`` is its deprecated alias).

    The symbolic DAE is :attr:`dae`; :meth:`inputs` turns a gait into the
    drive inputs at given times.  The tail/cargo subsystem is linear
    (:attr:`SwimmerDAE.core`), which the spectral orbit solver exploits.
    """

    kind = "external"
    angle = "phi"

    # ------------------------------------------------------------------ model
    def _build(self) -> SwimmerDAE:
        p, b, N = self.params, self.basis, self.basis.n_modes
        lam, m, n, end = (ca.DM(a) for a in (b.lam, b.m, b.n, b.end))
        c = ca.SX.sym("c", N)
        Q = ca.SX.sym("Q", 2)
        ux, uy = ca.SX.sym("ux"), ca.SX.sym("uy")
        if self.drive == "angle":
            phi, phidot = ca.SX.sym("phi"), ca.SX.sym("phidot")
            u = ca.vertcat(phi, phidot)
            x = ca.vertcat(c, Q)
            z = ca.vertcat(ux, uy)
        else:
            phi, phidot, tau = ca.SX.sym("phi"), ca.SX.sym("phidot"), ca.SX.sym("tau")
            u = tau
            x = ca.vertcat(c, phi, Q)
            z = ca.vertcat(ux, uy, phidot)
        cdot = -(lam / p.eps) * c - m * uy - n * phidot
        mc, tip = ca.dot(m, c), ca.dot(end, c)
        g_transverse = (p.eta + 1.0) * uy + (0.5 - p.eta * p.rho) * phidot + ca.dot(m, cdot)
        g_long = (p.eta + p.gamma) * ux - (p.gamma * phidot * mc - (p.gamma - 1.0) * (uy * tip + phidot * (tip - mc)))
        torque = (p.eta_rot + p.eta * p.rho**2 + 1.0 / 3.0) * phidot + (0.5 - p.eta * p.rho) * uy + ca.dot(n, cdot)
        e_phi, e_perp = unit_vectors(phi)
        qdot = ux * e_phi + (uy - p.rho * phidot) * e_perp
        outputs = {
            "Qdot": qdot,
            "torque": torque,  # tau~ = tau_ext / eps
            "phi": phi,
            "phidot": phidot,
            "ux": ux,
            "uy": uy,
            "tip": tip,
        }
        c_names = tuple(f"c{k}" for k in range(N))
        if self.drive == "angle":
            ode = ca.vertcat(cdot, qdot)
            alg = ca.vertcat(g_long, g_transverse)
            x_names = c_names + ("Qx", "Qy")
            z_names, u_names = ("ux", "uy"), ("phi", "phidot")
            periodic = (True,) * N + (False, False)
            core = None if getattr(self, "_symbolic_params", False) else \
                LinearCore(tuple(range(N)), (1,), *self._core(cdot, [g_transverse], c, [uy], u))
        else:
            ode = ca.vertcat(cdot, phidot, qdot)
            alg = ca.vertcat(g_long, g_transverse, tau - torque)
            x_names = c_names + ("phi", "Qx", "Qy")
            z_names, u_names = ("ux", "uy", "phidot"), ("tau",)
            periodic = (True,) * N + (True, False, False)
            core = None if getattr(self, "_symbolic_params", False) else \
                LinearCore(tuple(range(N)), (1, 2), *self._core(cdot, [g_transverse, tau - torque], c, [uy, phidot], u))
        return SwimmerDAE(
            name=f"external-{self.drive}",
            x=x, z=z, u=u, ode=ode, alg=alg,
            x_names=x_names, z_names=z_names, u_names=u_names,
            outputs=outputs, periodic=periodic, core=core,
        )

    # ------------------------------------------------- numpy evaluation (spectral solver)
    def _numpy_coefficients(self) -> dict:
        cache = self.__dict__.setdefault("_np_cache", {})
        if "coef" not in cache:
            p, b = self.params, self.basis
            _, _, Cz, Dz = self.dae.core.reduced()
            lam_eps, m, n, end = b.lam / p.eps, np.asarray(b.m), np.asarray(b.n), np.asarray(b.end)
            # every output depends on the tail modes through these functionals:
            # zc = Cz c + Dz u, m.c, c(1), and (lam/eps) n.c (the torque's n.c')
            F = np.vstack([Cz, m, end, lam_eps * n])
            cache["coef"] = {"Cz": Cz, "Dz": Dz, "F": F, "nzc": Cz.shape[0], "nm": float(n @ m),
                             "nn": float(n @ n), "T0": p.eta_rot + p.eta * p.rho**2 + 1.0 / 3.0,
                             "k_uy": 0.5 - p.eta * p.rho}
            k = cache["coef"]
            cols = [j for j in range(Dz.shape[1]) if np.any(Dz[:, j] != 0.0)]
            k.update(gamma=float(p.gamma), gamma1=p.gamma - 1.0, eta_gamma=p.eta + p.gamma, rho=float(p.rho),
                     T0_nn=k["T0"] - k["nn"], kuy_nm=k["k_uy"] - k["nm"],
                     dz_col=cols[0] if len(cols) == 1 else None)
        return cache["coef"]

    def numpy_functionals(self) -> np.ndarray:
        """``F`` (nf, N): the linear functionals of the tail modes that :meth:`numpy_post` needs."""
        return self._numpy_coefficients()["F"]

    def numpy_post(self, fc: np.ndarray, u: np.ndarray, phi: np.ndarray | None = None, *, stacked: bool = False):
        """Algebraic unknowns and outputs from ``fc = F c`` (:meth:`numpy_functionals`) and the inputs.

        ``fc`` has shape ``(..., nf, M)``, ``u`` ``(..., nu, M)`` (optional leading
        batch axes); ``phi`` (..., M) is needed for the torque drive (the angle
        drive reads it from ``u``).  Returns ``(z, outputs)``: ``z`` (..., nz, M)
        in the order of :attr:`SwimmerDAE.z_names`, outputs named as
        :attr:`SwimmerDAE.outputs` (``Qdot`` (..., 2, M)).  ``Qdot`` and ``torque``
        are views of one (..., 3, M) array, returned third with ``stacked=True``
        (one FFT takes both).  The same equations as the symbolic DAE
        (``tests/test_accuracy.py`` checks they agree to round-off).
        """
        k = self._numpy_coefficients()
        nzc = k["nzc"]
        if k["dz_col"] is not None:  # Dz u = Dz[:, j] u_j: the same numbers as the matrix product
            j = k["dz_col"]
            zc = fc[..., :nzc, :] + k["Dz"][:, j:j + 1] * u[..., j:j + 1, :]
        else:
            zc = fc[..., :nzc, :] + k["Dz"] @ u  # (uy,) or (uy, phidot)
        mc, tip, nlc = fc[..., nzc, :], fc[..., nzc + 1, :], fc[..., nzc + 2, :]
        uy = zc[..., 0, :]
        if self.drive == "angle":
            phi, phidot = u[..., 0, :], u[..., 1, :]
        else:
            phidot = zc[..., 1, :]
        g, g1 = k["gamma"], k["gamma1"]
        ux = (g * phidot * mc - g1 * (uy * tip + phidot * (tip - mc))) / k["eta_gamma"]
        z = np.empty(zc.shape[:-2] + (nzc + 1, zc.shape[-1]))  # (ux, zc): preallocated, no concatenate
        z[..., 0, :] = ux
        z[..., 1:, :] = zc
        buf = np.empty(ux.shape[:-1] + (3, ux.shape[-1]))  # [Qdot; torque]
        # tau~ = T0 phidot + (1/2 - eta rho) uy + n.c',  c' = -(lam/eps) c - m uy - n phidot
        torque = buf[..., 2, :]
        np.multiply(k["T0_nn"], phidot, out=torque)
        torque += k["kuy_nm"] * uy
        torque -= nlc
        cs, sn = np.cos(phi), np.sin(phi)
        v = uy - k["rho"] * phidot
        qdot = buf[..., :2, :]
        qx, qy = buf[..., 0, :], buf[..., 1, :]
        np.multiply(ux, cs, out=qx)
        qx -= v * sn
        np.multiply(ux, sn, out=qy)
        qy += v * cs
        out = {"Qdot": qdot, "torque": torque, "phi": phi, "phidot": phidot, "ux": ux, "uy": uy, "tip": tip}
        return (z, out, buf) if stacked else (z, out)

    def numpy_angle_rate(self, fc: np.ndarray, u: np.ndarray) -> np.ndarray:
        """phidot from ``fc`` and ``u`` (linear: works on samples or on their Fourier coefficients)."""
        if self.drive == "angle":
            return u[..., 1, :]
        k = self._numpy_coefficients()
        return fc[..., 1, :] + k["Dz"][1] @ u

    def numpy_algebraic(self, c: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The algebraic unknowns ``z`` (..., nz, M) from tail modes ``c`` (..., N, M) and inputs (numpy)."""
        phi = None if self.drive == "angle" else np.zeros(u.shape[:-2] + u.shape[-1:])
        return self.numpy_post(self.numpy_functionals() @ c, u, phi)[0]

    def numpy_outputs(self, c: np.ndarray, z: np.ndarray, u: np.ndarray, phi: np.ndarray) -> dict:
        """The named outputs of :attr:`dae` in numpy (``z`` is recomputed from ``c`` and ``u``)."""
        return self.numpy_post(self.numpy_functionals() @ c, u, phi)[1]

    @staticmethod
    def _core(cdot, g_list, c, zc_list, u):
        """Constant Jacobians of the linear tail/cargo subsystem (asserted linear)."""
        zc = ca.vertcat(*zc_list)
        g = ca.vertcat(*g_list)
        allv = ca.vertcat(c, zc, u)
        for e in (cdot, g):
            if not ca.is_linear(e, allv):
                raise RuntimeError("internal error: external swimmer core is not linear")
        f = ca.Function("core", [c, zc, u], [ca.jacobian(cdot, c), ca.jacobian(cdot, zc), ca.jacobian(cdot, u),
                                             ca.jacobian(g, c), ca.jacobian(g, zc), ca.jacobian(g, u)])
        zero = [np.zeros(c.numel()), np.zeros(zc.numel()), np.zeros(u.numel())]
        return [np.array(M, dtype=float) for M in f(*zero)]
