"""Leading order of the internal swimmer's small-eps theory: ``M(alpha)``, ``U0``, ``varphi0``, ``p1``.

``M(alpha) [u0x, u0y, phidot0] = [0, 1/2, 1/3] alphadot`` (eq. M), the leading
tail shape ``y1 = -p1(x, alpha) alphadot`` (eq. p1alpha) and the leading-order
joint-torque coefficient.  The derivation is in :mod:`swimoc.theory.internal`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from swimoc.params import Params
from swimoc.theory.internal.common import _poly_eval, _x_constants, check_alpha

__all__ = ["LeadingOrder"]


class LeadingOrder:
    """Leading-order asymptotics of the internally actuated swimmer (base of :class:`InternalTheory`).

    Parameters
    ----------
    p : Params
        Non-dimensional parameters.
    """

    def __init__(self, p: Params) -> None:
        if not isinstance(p, Params):
            raise ValueError(f"p must be a swimoc.params.Params, got {type(p).__name__}")
        self.p = p
        k = _x_constants()
        g = p.gamma
        self._m11 = -(p.eta + g)
        self._m22 = -(p.eta + 1.0)
        self._m33 = -(p.eta_rot + p.eta * p.rho**2 + 1.0 / 3.0)
        self._er = p.eta * p.rho
        self._m0c, self._m0x = float(k.m0c), float(k.m0x)
        self._m1c, self._m1x = float(k.m1c), float(k.m1x)
        self._k0c = float(k.k0c[0]) + g * float(k.k0c[1])
        self._k0x = float(k.k0x[0]) + g * float(k.k0x[1])
        self._k1c = float(k.k1c[0]) + g * float(k.k1c[1])
        self._k1x = float(k.k1x[0]) + g * float(k.k1x[1])
        self._qcc, self._qcx, self._qxx = float(k.qcc), float(k.qcx), float(k.qxx)
        self._cheb: np.ndarray | None = None  # rows: Phi0, Pi_x, Pi_y

    def __repr__(self) -> str:
        return f"InternalTheory({self.p!r})"

    # ------------------------------------------------------------------ linear algebra
    def _minv_parts(self, s: np.ndarray, c: np.ndarray):
        """Adjugate entries and determinant of the symmetric ``M`` (eq. M)."""
        m11, m22, m33, er = self._m11, self._m22, self._m33, self._er
        m13 = er * s
        m23 = er * c - 0.5
        C11 = m22 * m33 - m23 * m23
        C22 = m11 * m33 - m13 * m13
        C33 = m11 * m22
        C12 = m13 * m23
        C13 = -m22 * m13
        C23 = -m11 * m23
        det = m11 * C11 + m13 * C13
        idet = 1.0 / det
        return (C11 * idet, C12 * idet, C13 * idet, C22 * idet, C23 * idet, C33 * idet)

    @staticmethod
    def _solve(mi, r1, r2, r3):
        i11, i12, i13, i22, i23, i33 = mi
        return (i11 * r1 + i12 * r2 + i13 * r3, i12 * r1 + i22 * r2 + i23 * r3, i13 * r1 + i23 * r2 + i33 * r3)

    def _core_leading(self, alpha: np.ndarray) -> dict:
        """Leading-order closed forms at ``alpha`` (no validation): ``sin, cos``, ``M^-1`` and ``U0``."""
        s, c = np.sin(alpha), np.cos(alpha)
        mi = self._minv_parts(s, c)
        Ux, Uy, vp = self._solve(mi, 0.0, 0.5, 1.0 / 3.0)
        return {"s": s, "c": c, "mi": mi, "U": (Ux, Uy, vp)}

    def _dM_times(self, s, c, v1, v2, v3):
        """``(dM/dalpha) v``; ``dM/dalpha`` has ``eta rho cos`` at (1,3), ``-eta rho sin`` at (2,3)."""
        er = self._er
        ec, es = er * c, er * s
        return (ec * v3, -es * v3, ec * v1 - es * v2)

    @staticmethod
    def _stack(parts, shape) -> np.ndarray:
        return np.stack([np.broadcast_to(np.asarray(q, dtype=float), shape) for q in parts])

    # ------------------------------------------------------------------ leading order
    def M(self, alpha: Any) -> np.ndarray:
        """The matrix ``M(alpha)`` of eq. (M), shape ``(3, 3) + alpha.shape``.

        ``M [u0x, u0y, phidot0] = [0, 1/2, 1/3] alphadot`` (leading order) and
        ``M [u1x, u1y, phidot1] = ra alphadot^2 + rb alphaddot`` (first order).
        """
        a = check_alpha(alpha)
        s, c = np.sin(a), np.cos(a)
        er = self._er
        z = np.zeros_like(a)
        one = np.ones_like(a)
        m13, m23 = er * s, er * c - 0.5
        return np.array(
            [
                [self._m11 * one, z, m13],
                [z, self._m22 * one, m23],
                [m13, m23, self._m33 * one],
            ]
        )

    def U0(self, alpha: Any) -> np.ndarray:
        """``[U0x, U0y, varphi0](alpha)``, shape ``(3,) + alpha.shape`` (eq. uxuyalpha)."""
        a = check_alpha(alpha)
        return self._stack(self._core_leading(a)["U"], a.shape)

    def U0x(self, alpha: Any) -> np.ndarray:
        """``U0x(alpha)``: ``u0x = U0x alphadot`` (eq. uxuyalpha); odd in ``alpha``."""
        return self.U0(alpha)[0]

    def U0y(self, alpha: Any) -> np.ndarray:
        """``U0y(alpha)``: ``u0y = U0y alphadot`` (eq. uxuyalpha); even in ``alpha``."""
        return self.U0(alpha)[1]

    def varphi0(self, alpha: Any) -> np.ndarray:
        """``varphi0(alpha)``: ``phidot0 = varphi0 alphadot`` (eq. uxuyalpha); even in ``alpha``."""
        return self.U0(alpha)[2]

    def dU0(self, alpha: Any) -> np.ndarray:
        """Exact ``d/dalpha [U0x, U0y, varphi0]`` (``= -M^-1 M' U0``), shape ``(3,) + alpha.shape``."""
        a = check_alpha(alpha)
        return self._stack(self._core(a)["dU"], a.shape)

    def p1(self, x: Any, alpha: Any, derivative: int = 0) -> np.ndarray:
        """Leading-order tail shape ``p1(x, alpha)`` (eq. p1alpha) or its x-derivative.

        ``y = -eps p1(x, alpha) alphadot + O(eps^2)``;
        ``p1 = U0y Pc(x) + vartheta0 Px(x)`` solves ``p1'''' = U0y + vartheta0 x``,
        ``p1(0) = p1'(0) = 0``, ``p1''(1) = p1'''(1) = 0``.

        Parameters
        ----------
        x : array_like
            Position along the tail, ``0 <= x <= 1``.
        alpha : array_like
            Joint angle; broadcast against ``x``.
        derivative : int
            Order of the x-derivative (0..5; p1 is a quintic).
        """
        if not isinstance(derivative, (int, np.integer)) or derivative < 0:
            raise ValueError(f"derivative must be a non-negative integer, got {derivative!r}")
        xx = np.asarray(x, dtype=float)
        if xx.size and (not np.all(np.isfinite(xx)) or xx.min() < 0.0 or xx.max() > 1.0):
            raise ValueError("x must lie in [0, 1] (position along the tail)")
        a = check_alpha(alpha)
        U = self._core_leading(a)["U"]
        k = _x_constants()
        return U[1] * _poly_eval(k.Pc, xx, int(derivative)) + (U[2] + 1.0) * _poly_eval(k.Px, xx, int(derivative))

    def torque_coefficient(self, alpha: Any) -> np.ndarray:
        """Leading-order joint-torque coefficient ``T(alpha)``: ``tau~ = T(alpha) alphadot + O(eps)``.

        From ``tau_int = -y_xx(0) e3`` with ``y_xx(0)/eps = -(u0y/2 + thetadot0/3)``
        at leading order: ``T = U0y(alpha)/2 + (varphi0(alpha) + 1)/3``.
        """
        a = check_alpha(alpha)
        return self.U0y(a) / 2.0 + (self.varphi0(a) + 1.0) / 3.0
