"""First-order fields of the internal swimmer: ``a, b``, ``A, B`` (eqs. ABux-ABphi), ``W`` and ``V``.

``W(alpha) = A^phi - dB^phi/dalpha`` (eq. Dphi1) and the translation field
``V(alpha)`` (eq. Dq1alpha) with the primitives ``Phi0`` and ``Pi`` they need
(Chebyshev interpolants to machine precision).  Sign conventions and the
derivation are in :mod:`swimoc.theory.internal`.
"""

from __future__ import annotations

import warnings
from typing import Any, Callable

import numpy as np
import numpy.polynomial.chebyshev as npcheb

from swimoc.theory.internal.common import ALPHA_MAX, _chunked, _vals_to_coef, check_alpha
from swimoc.theory.internal.leading import LeadingOrder

__all__ = ["FirstOrderFields"]


class FirstOrderFields(LeadingOrder):
    """First-order fields ``a, b, A, B, dB, W, Phi0, P, Pi, V`` of ``alpha`` (base of :class:`InternalTheory`)."""

    def _core(self, alpha: np.ndarray, need_first_order: bool = True) -> dict:
        """All closed-form quantities at ``alpha`` (no validation): leading order, then a, b, A, B, dB, W."""
        out = self._core_leading(alpha)
        if not need_first_order:
            return out
        s, c, mi = out["s"], out["c"], out["mi"]
        Ux, Uy, vp = out["U"]
        d1, d2, d3 = self._dM_times(s, c, Ux, Uy, vp)
        dUx, dUy, dvp = self._solve(mi, -d1, -d2, -d3)
        th = vp + 1.0
        g = self.p.gamma
        b2 = Uy * self._m0c + th * self._m0x
        b3 = Uy * self._m1c + th * self._m1x
        db2 = dUy * self._m0c + dvp * self._m0x
        db3 = dUy * self._m1c + dvp * self._m1x
        a1 = g * th * b2 + (1.0 - g) * (Uy * Uy * self._qcc + Uy * th * self._qcx + th * th * self._qxx)
        a2 = db2 - Ux * (Uy * self._k0c + th * self._k0x)
        a3 = db3 - Ux * (Uy * self._k1c + th * self._k1x)
        A = self._solve(mi, a1, -a2, -a3)
        B = self._solve(mi, 0.0, -b2, -b3)
        e1, e2, e3 = self._dM_times(s, c, *B)
        dB = self._solve(mi, -e1, -db2 - e2, -db3 - e3)
        out.update(dU=(dUx, dUy, dvp), a=(a1, a2, a3), b=(b2, b3), db=(db2, db3), A=A, B=B, dB=dB, W=A[2] - dB[2])
        return out

    # ------------------------------------------------------------------ first order
    def a(self, alpha: Any) -> np.ndarray:
        """``[a1, a2, a3](alpha)`` as defined in Section 4.1 (shape ``(3,) + alpha.shape``).

        Definition (the paper's): ``a2, a3`` through ``y2_xxx(0)``, ``y2_xx(0)``, ``a1``
        through the expansion of (int2).  The first-order right-hand side is
        ``[a1, -a2, -a3]`` (NOTES.md), see :meth:`rhs`.
        """
        a = check_alpha(alpha)
        return self._stack(self._core(a)["a"], a.shape)

    def b(self, alpha: Any) -> np.ndarray:
        """``[b1, b2, b3](alpha)`` as defined in Section 4.1; ``b1 = 0`` identically.

        ``b2 = int_0^1 p1 dx``, ``b3 = int_0^1 x p1 dx``.  The first-order
        right-hand side is ``[b1, -b2, -b3]`` (NOTES.md), see :meth:`rhs`.
        """
        a = check_alpha(alpha)
        core = self._core(a)
        return self._stack((0.0, core["b"][0], core["b"][1]), a.shape)

    def rhs(self, alpha: Any) -> tuple[np.ndarray, np.ndarray]:
        """Right-hand side ``(ra, rb)`` of ``M [u1x, u1y, phidot1] = ra alphadot^2 + rb alphaddot``.

        ``ra = [a1, -a2, -a3]``, ``rb = [b1, -b2, -b3]`` in terms of :meth:`a`, :meth:`b`.
        """
        a = check_alpha(alpha)
        core = self._core(a)
        a1, a2, a3 = core["a"]
        b2, b3 = core["b"]
        return self._stack((a1, -a2, -a3), a.shape), self._stack((0.0, -b2, -b3), a.shape)

    def A(self, alpha: Any) -> np.ndarray:
        """``[A^x, A^y, A^phi](alpha)`` of eqs. (ABux)-(ABphi), shape ``(3,) + alpha.shape``."""
        a = check_alpha(alpha)
        return self._stack(self._core(a)["A"], a.shape)

    def B(self, alpha: Any) -> np.ndarray:
        """``[B^x, B^y, B^phi](alpha)`` of eqs. (ABux)-(ABphi), shape ``(3,) + alpha.shape``."""
        a = check_alpha(alpha)
        return self._stack(self._core(a)["B"], a.shape)

    def dB(self, alpha: Any) -> np.ndarray:
        """Exact ``dB/dalpha`` (``= M^-1 (drb/dalpha - M' B)``), shape ``(3,) + alpha.shape``."""
        a = check_alpha(alpha)
        return self._stack(self._core(a)["dB"], a.shape)

    def W(self, alpha: Any) -> np.ndarray:
        """Rotation field ``W(alpha) = A^phi - dB^phi/dalpha`` (eq. Dphi1).

        ``Delta phi = eps int_Omega W dpsi dalpha + O(eps^2)`` (eq. Dphi).  ``W``
        depends on ``alpha`` only; it is odd in ``alpha``.
        """
        a = check_alpha(alpha)
        return _chunked(lambda x: self._core(x)["W"][None], a, 1)[0]

    # --------------------------------------------------------- Chebyshev primitives
    def _p_tilde(self, core: dict):
        """``P`` in the frame rotated by ``-Phi0(alpha)``: ``U0x e_a^perp - U0y e_a + rho varphi0 e1``."""
        s, c = core["s"], core["c"]
        Ux, Uy, vp = core["U"]
        return (-Ux * s - Uy * c + self.p.rho * vp, Ux * c - Uy * s)

    def _primitives(self) -> np.ndarray:
        """Chebyshev coefficients (rows Phi0, Pi_x, Pi_y) on [-pi/2, pi/2], zero at alpha = 0."""
        if self._cheb is not None:
            return self._cheb
        scl = ALPHA_MAX

        def build(func: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
            """Chebyshev coefficients of the primitive (zero at alpha = 0) of ``func``."""
            for n in (32, 64, 128, 256, 512):
                xk = np.cos(np.pi * (np.arange(n) + 0.5) / n)
                c = np.atleast_2d(_vals_to_coef(func(scl * xk)))
                big = float(np.max(np.abs(c)))
                noise = float(np.max(np.abs(c[:, -(n // 4) :])))
                if noise <= 1e-13 * big:  # round-off plateau of the (analytic) integrand reached
                    break
            else:  # pragma: no cover - the integrands are analytic on [-pi/2, pi/2]
                warnings.warn("Chebyshev interpolant of Phi0/Pi not converged", RuntimeWarning, stacklevel=4)
            c[np.abs(c) <= max(5e-16 * big, 2.0 * noise)] = 0.0  # drop the plateau
            ci = npcheb.chebint(c, m=1, lbnd=0.0, scl=scl, axis=-1)
            keep = np.nonzero(np.any(ci != 0.0, axis=0))[0]
            return ci[:, : keep[-1] + 1]

        phi_c = build(lambda a: np.asarray(self._core(a, need_first_order=False)["U"][2]))

        def pfun(a: np.ndarray) -> np.ndarray:
            core = self._core(a, need_first_order=False)
            px, py = self._p_tilde(core)
            ph = npcheb.chebval(a / scl, phi_c[0])
            cp, sp = np.cos(ph), np.sin(ph)
            return np.stack([cp * px - sp * py, sp * px + cp * py])

        pi_c = build(pfun)
        n = max(phi_c.shape[-1], pi_c.shape[-1])
        out = np.zeros((3, n))
        out[0, : phi_c.shape[-1]] = phi_c[0]
        out[1:, : pi_c.shape[-1]] = pi_c
        self._cheb = out
        return out

    def _prim_eval(self, a: np.ndarray, rows: slice) -> np.ndarray:
        c = self._primitives()[rows]
        return npcheb.chebval(a / ALPHA_MAX, c.T)

    def Phi0(self, alpha: Any) -> np.ndarray:
        """Primitive ``Phi0`` of ``varphi0`` with ``Phi0(0) = 0`` (eq. phitheta); odd in ``alpha``.

        With ``alpha(0) = 0`` and ``phi(0) = 0``, ``phi0(t) = Phi0(alpha(t))``; in
        general ``phi0(t) = Phi0(alpha(t)) - Phi0(alpha(0))``.
        """
        a = check_alpha(alpha)
        return _chunked(lambda x: self._prim_eval(x, slice(0, 1)), a, 1)[0]

    def P(self, alpha: Any) -> np.ndarray:
        """``P(alpha) = U0x e_theta0^perp - U0y e_theta0 + rho varphi0 e_phi0`` (``phi0 = Phi0(alpha)``), shape ``(2,) + alpha.shape``.

        Terms II + IV of ``Qdot1`` (Section 4.2) equal ``phi1 P(alpha) alphadot``.
        """
        a = check_alpha(alpha)
        return _chunked(self._P_raw, a, 2)

    def _P_raw(self, a: np.ndarray) -> np.ndarray:
        px, py = self._p_tilde(self._core(a, need_first_order=False))
        ph = self._prim_eval(a, slice(0, 1))[0]
        cp, sp = np.cos(ph), np.sin(ph)
        return np.stack([cp * px - sp * py, sp * px + cp * py])

    def Pi(self, alpha: Any) -> np.ndarray:
        """Primitive ``Pi`` of :meth:`P` with ``Pi(0) = 0``, shape ``(2,) + alpha.shape``."""
        a = check_alpha(alpha)
        return _chunked(lambda x: self._prim_eval(x, slice(1, 3)), a, 2)

    def V(self, alpha: Any) -> np.ndarray:
        """Translation field ``V(alpha)`` of eq. (Dq1alpha), shape ``(2,) + alpha.shape``.

        ``Delta_0 Q = eps int_Omega V dpsi dalpha + O(eps^2)`` for cycles starting
        at ``alpha(0) = 0``, in the frame where ``phi(0) = 0`` (for other starts see
        :meth:`dQ_first_order`).  ``V = V_I + V_II + V_III + V_IV = R(Phi0) v - W Pi``
        depends on ``alpha`` only; ``V.e1`` is even and ``V.e2`` odd in ``alpha``.
        """
        a = check_alpha(alpha)
        self._primitives()
        return _chunked(self._V_raw, a, 2)

    def _V_raw(self, a: np.ndarray) -> np.ndarray:
        core = self._core(a)
        s, c = core["s"], core["c"]
        Ux, Uy, vp = core["U"]
        Ax, Ay, _ = core["A"]
        Bx, By, Bp = core["B"]
        dBx, dBy, _ = core["dB"]
        W = core["W"]
        th = vp + 1.0
        ca = Ax - dBx + th * By - Uy * Bp
        cpp = Ay - dBy - th * Bx + Ux * Bp
        vx = ca * c - cpp * s
        vy = ca * s + cpp * c - self.p.rho * W
        prim = self._prim_eval(a, slice(0, 3))
        cph, sph = np.cos(prim[0]), np.sin(prim[0])
        return np.stack([cph * vx - sph * vy - W * prim[1], sph * vx + cph * vy - W * prim[2]])
