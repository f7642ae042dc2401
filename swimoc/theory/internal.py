r"""First-order (small Machin number) theory of the internally actuated swimmer.

Paper: Cicconofri & DeSimone, Section 4 (eqs. int1-int4, M, uxuyalpha, p1alpha,
ABux-ABphi, Dphi1, Dq1alpha).  The paper stops at "can be calculated
explicitly"; this module carries the computation out.

Model and expansion
-------------------
The joint angle ``alpha(t)`` is prescribed, ``theta = phi + alpha``,
``|alpha| < pi/2``.  With ``y = eps y1 + eps^2 y2``, ``u = u0 + eps u1`` and
``phi = phi0 + eps phi1`` the force/moment balances (int2)-(int4), divided by
``eps`` (the printed (int4) carries ``eps`` on its first three terms and
``y_xx(0)`` unscaled, as the moment balance (mbal_int) gives), read order by
order

* leading order: ``M(alpha) [u0x, u0y, phidot0] = [0, 1/2, 1/3] alphadot``
  with the symmetric matrix ``M`` of eq. (M) (printed correctly; ``-M`` is the
  resistance matrix of the rigid swimmer, so ``M`` is negative definite).  Hence
  ``u0x = U0x alphadot``, ``u0y = U0y alphadot``, ``phidot0 = varphi0 alphadot``
  with ``U0x`` odd and ``U0y, varphi0`` even in ``alpha``;
* the leading tail shape ``y1 = -p1(x, alpha) alphadot`` with
  ``p1 = U0y Pc(x) + vartheta0 Px(x)``, ``vartheta0 = varphi0 + 1``, where
  ``Pc = (6x^2 - 4x^3 + x^4)/24`` and ``Px = x^2/6 - x^3/12 + x^5/120`` are the
  clamped-free responses ``P'''' = 1`` and ``P'''' = x`` (eq. p1alpha);
* first order: ``M(alpha) [u1x, u1y, phidot1] = ra(alpha) alphadot^2 +
  rb(alpha) alphaddot``.

Sign convention for ``a1..a3, b1..b3`` (:meth:`InternalTheory.a`, :meth:`InternalTheory.b`)
------------------------------------------------------------------------------------
``a2, a3, b2, b3`` are defined exactly as printed in Section 4.1, through
``y2_xxx(0) = u1y + phidot1/2 - a2 alphadot^2 - b2 alphaddot`` and
``y2_xx(0) = -u1y/2 - phidot1/3 + a3 alphadot^2 + b3 alphaddot``, and ``a1, b1``
through the printed expansion of (int2).  They evaluate to::

    a1 = gamma vartheta0 int p1 + (1 - gamma) p1_xx(0)^2 / 2
    a2 = int_0^1   (p1_alpha - U0x p1_x - gamma U0x (x-1) p1_xx) dx,   b2 = int_0^1 p1 dx
    a3 = int_0^1 x (p1_alpha - U0x p1_x - gamma U0x (x-1) p1_xx) dx,   b3 = int_0^1 x p1 dx
    b1 = 0 identically

and the right-hand side of the first-order system is (``shared/paper/NOTES.md``)
``ra = [a1, -a2, -a3]``, ``rb = [b1, -b2, -b3]`` -- *not* ``[a1, a2, a3]``,
``[b1, b2, b3]`` as printed.  :meth:`InternalTheory.rhs` returns ``ra, rb``.
Then ``A = M^-1 ra`` and ``B = M^-1 rb`` (eqs. ABux-ABphi), ``W = A^phi -
dB^phi/dalpha`` (eq. Dphi1).  The derivative ``dB/dalpha`` is taken exactly:
``dB/dalpha = M^-1 (drb/dalpha - M' B)`` and ``dU0/dalpha = -M^-1 M' U0``.
All x-integrals are exact rationals (computed with :class:`fractions.Fraction`).

Translation field (eq. Dq1alpha)
--------------------------------
With ``e_a = (cos a, sin a)``, ``e_a^perp = (-sin a, cos a)``, ``R(a)`` the
rotation by ``a`` and ``phi0 = Phi0(alpha)`` (``Phi0(0) = 0``), the first-order
cargo velocity is ``Qdot1 = I + II - III + IV`` (paper, Section 4.2).  Terms I
and III have the form ``A(alpha) alphadot^2 + B(alpha) alphaddot`` and give
``A - dB/dalpha``; terms II + IV equal ``phi1 P(alpha) alphadot`` with
``P = U0x e_theta0^perp - U0y e_theta0 + rho varphi0 e_phi0`` (= the leading-order
cargo velocity per unit ``alphadot`` turned by +90 degrees) and are integrated by
parts with ``Pi' = P``, ``Pi(0) = 0``.  The result depends on ``alpha`` only (not
on ``psi = alphadot``)::

    V(alpha) = R(Phi0) v(alpha) - W(alpha) Pi(alpha),
    v = c_a e_alpha + c_p e_alpha^perp - rho W e2,
    c_a = A^x - dB^x/dalpha + vartheta0 B^y - U0y B^phi,
    c_p = A^y - dB^y/dalpha - vartheta0 B^x + U0x B^phi

(the ``e1`` parts of ``V_III`` and ``V_IV``, ``-/+ rho varphi0 B^phi e1``, cancel).

Cycles that do not start at ``alpha = 0``: the paper assumes ``alpha(0) = 0``.
For a cycle starting at ``alpha0``, in the frame where ``phi(0) = 0``::

    Delta_0 Q1 = R(-Phi0(alpha0)) [ int_Omega V + Pi(alpha0) int_Omega W ],

the boundary term ``[phi1 Pi(alpha)]_0^1 = Pi(alpha0) Delta phi1`` of the
integration by parts being kept.  :meth:`InternalTheory.dQ_first_order` uses
this for ``method='area'``; the ``'line'`` method integrates ``Qdot1`` in time
and needs no such care.

Orientation: the curve ``t -> (alphadot, alpha)`` (``psi`` horizontal) is
always traversed counter-clockwise (its signed area is ``int alphadot^2 > 0``,
eq. pos); area integrals are counter-clockwise positive.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from typing import Any, Callable

import numpy as np
import numpy.polynomial.chebyshev as npcheb

from swimoc.params import Params

__all__ = ["InternalTheory", "check_alpha", "ALPHA_MAX"]

#: The theory is restricted to ``|alpha| <= ALPHA_MAX = pi/2`` (paper, Section 4; the bound itself, where the
#: tail touches the cargo, is the paper's Fig. 5 case and W, V are analytic up to it).
ALPHA_MAX = 0.5 * math.pi

Gait = Callable[..., Any]


# --------------------------------------------------------------------------- validation
def check_alpha(alpha: Any, name: str = "alpha") -> np.ndarray:
    """Return ``alpha`` as a float array, checking it is finite with ``|alpha| <= pi/2``.

    Parameters
    ----------
    alpha : array_like
        Joint angle(s).
    name : str
        Name used in the error message.

    Raises
    ------
    ValueError
        If an entry is not finite or ``|alpha| > pi/2`` (the internal swimmer's
        physical range, paper Section 4; round-off of 1e-12 on the bound is accepted).
    """
    a = np.asarray(alpha, dtype=float)
    if a.size == 0:
        return a
    amax = float(np.max(np.abs(a)))
    if not math.isfinite(amax):
        raise ValueError(f"{name} must be finite")
    if not amax <= ALPHA_MAX + 1e-12:
        raise ValueError(f"{name} must satisfy |{name}| <= pi/2 (internal swimmer, paper Sec. 4); got max |{name}| = {amax:.6g}")
    return a


def _check_method(method: str) -> str:
    if method not in ("line", "area"):
        raise ValueError(f"method must be 'line' or 'area', got {method!r}")
    return method


# ---------------------------------------------------------------- exact polynomials in x
# A polynomial is a tuple of Fractions, index = power of x.
def _p_int0(p: tuple) -> tuple:
    """Antiderivative vanishing at x = 0."""
    return (Fraction(0),) + tuple(c / (k + 1) for k, c in enumerate(p))


def _p_int_to1(p: tuple) -> tuple:
    """``x -> int_x^1 p``."""
    q = _p_int0(p)
    return (sum(q, Fraction(0)),) + tuple(-c for c in q[1:])


def _p_der(p: tuple) -> tuple:
    d = tuple(k * c for k, c in enumerate(p))[1:]
    return d if d else (Fraction(0),)


def _p_mul(p: tuple, q: tuple) -> tuple:
    r = [Fraction(0)] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        for j, b in enumerate(q):
            r[i + j] += a * b
    return tuple(r)


def _p_mean(p: tuple) -> Fraction:
    """``int_0^1 p dx``."""
    return sum((c / (k + 1) for k, c in enumerate(p)), Fraction(0))


def _cantilever(f: tuple) -> tuple:
    r"""``F = int_0^x int_0^x1 int_x2^1 int_x3^1 f`` (eqs. y1, p1): ``F'''' = f``,
    ``F(0) = F'(0) = 0``, ``F''(1) = F'''(1) = 0``."""
    return _p_int0(_p_int0(_p_int_to1(_p_int_to1(f))))


_X = (Fraction(0), Fraction(1))
_XM1 = (Fraction(-1), Fraction(1))


@dataclass(frozen=True)
class _XConstants:
    """Exact x-integrals of the clamped-free basis ``Pc`` (load 1) and ``Px`` (load x)."""

    Pc: tuple
    Px: tuple
    m0c: Fraction  # int Pc
    m0x: Fraction  # int Px
    m1c: Fraction  # int x Pc
    m1x: Fraction  # int x Px
    k0c: tuple  # (int Pc', int (x-1) Pc'')  -> k0c[0] + gamma k0c[1]
    k0x: tuple
    k1c: tuple  # (int x Pc', int x (x-1) Pc'')
    k1x: tuple
    qcc: Fraction  # int Pc'              (a1: coefficient of U0y^2)
    qcx: Fraction  # int (Px' + x Pc')    (a1: coefficient of U0y vartheta0)
    qxx: Fraction  # int x Px'            (a1: coefficient of vartheta0^2)


@lru_cache(maxsize=1)
def _x_constants() -> _XConstants:
    one = (Fraction(1),)
    Pc, Px = _cantilever(one), _cantilever(_X)

    def k0(P: tuple) -> tuple:
        return (_p_mean(_p_der(P)), _p_mean(_p_mul(_XM1, _p_der(_p_der(P)))))

    def k1(P: tuple) -> tuple:
        return (_p_mean(_p_mul(_X, _p_der(P))), _p_mean(_p_mul(_p_mul(_X, _XM1), _p_der(_p_der(P)))))

    return _XConstants(
        Pc=Pc,
        Px=Px,
        m0c=_p_mean(Pc),
        m0x=_p_mean(Px),
        m1c=_p_mean(_p_mul(_X, Pc)),
        m1x=_p_mean(_p_mul(_X, Px)),
        k0c=k0(Pc),
        k0x=k0(Px),
        k1c=k1(Pc),
        k1x=k1(Px),
        qcc=_p_mean(_p_der(Pc)),
        qcx=_p_mean(_p_der(Px)) + _p_mean(_p_mul(_X, _p_der(Pc))),
        qxx=_p_mean(_p_mul(_X, _p_der(Px))),
    )


def _poly_eval(coeffs: tuple, x: np.ndarray, derivative: int) -> np.ndarray:
    p = coeffs
    for _ in range(derivative):
        p = _p_der(p)
    return np.polynomial.polynomial.polyval(x, np.array([float(c) for c in p]))


# ------------------------------------------------------------- Chebyshev in time helpers
def _cheb_nodes01(n: int, period: float) -> np.ndarray:
    """First-kind Chebyshev nodes mapped to [0, period] (decreasing order)."""
    x = np.cos(np.pi * (np.arange(n) + 0.5) / n)
    return 0.5 * period * (x + 1.0)


def _vals_to_coef(f: np.ndarray) -> np.ndarray:
    import scipy.fft  # on use: keeps the CLI's start-up light

    n = f.shape[-1]
    c = scipy.fft.dct(f, type=2, axis=-1) / n
    c[..., 0] *= 0.5
    return c


def _coef_to_vals(c: np.ndarray) -> np.ndarray:
    x = np.array(c, dtype=float, copy=True)
    import scipy.fft  # on use

    x[..., 1:] *= 0.5
    return scipy.fft.dct(x, type=3, axis=-1)


def _cheb_definite(c: np.ndarray, period: float) -> np.ndarray:
    """``int_0^period`` of the Chebyshev series with coefficients ``c`` (last axis)."""
    j = np.arange(0, c.shape[-1], 2)
    return 0.5 * period * np.sum(c[..., ::2] * (2.0 / (1.0 - j.astype(float) ** 2)), axis=-1)


def _cheb_cumulative_vals(f: np.ndarray, period: float) -> np.ndarray:
    """Values at the nodes of ``t -> int_0^t f`` (spectrally accurate)."""
    c = _vals_to_coef(f)
    ci = npcheb.chebint(c, m=1, lbnd=-1, scl=0.5 * period, axis=-1)
    return _coef_to_vals(ci[..., :-1])  # T_n vanishes at the n first-kind nodes


# ---------------------------------------------------------------------------- the theory
class InternalTheory:
    """Leading- and first-order asymptotics of the internally actuated swimmer.

    Parameters
    ----------
    p : Params
        Non-dimensional parameters (``eps`` enters only the ``*_first_order``
        results, which carry the factor ``eps``).

    Notes
    -----
    All functions of ``alpha`` are vectorised (any array shape; the component
    axis, where there is one, comes first) and reject ``|alpha| >= pi/2`` with a
    ``ValueError``.  ``Phi0``, ``Pi`` and ``V`` use Chebyshev interpolants (to
    machine precision) of the primitives of closed-form integrands, built on
    first use; everything else is closed form.  See the module docstring for the
    derivation and the sign convention of ``a``, ``b``.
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

    def _dM_times(self, s, c, v1, v2, v3):
        """``(dM/dalpha) v``; ``dM/dalpha`` has ``eta rho cos`` at (1,3), ``-eta rho sin`` at (2,3)."""
        er = self._er
        ec, es = er * c, er * s
        return (ec * v3, -es * v3, ec * v1 - es * v2)

    def _core(self, alpha: np.ndarray, need_first_order: bool = True) -> dict:
        """All closed-form quantities at ``alpha`` (no validation)."""
        s, c = np.sin(alpha), np.cos(alpha)
        mi = self._minv_parts(s, c)
        Ux, Uy, vp = self._solve(mi, 0.0, 0.5, 1.0 / 3.0)
        out = {"s": s, "c": c, "mi": mi, "U": (Ux, Uy, vp)}
        if not need_first_order:
            return out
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
        return self._stack(self._core(a, need_first_order=False)["U"], a.shape)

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
        U = self._core(a, need_first_order=False)["U"]
        k = _x_constants()
        return U[1] * _poly_eval(k.Pc, xx, int(derivative)) + (U[2] + 1.0) * _poly_eval(k.Px, xx, int(derivative))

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

    # ------------------------------------------------------------------ gaits
    @staticmethod
    def _gait_eval(gait: Gait, t: np.ndarray, kmax: int) -> list[np.ndarray]:
        if not callable(gait):
            raise ValueError("gait must be callable as gait(t, derivative=k)")
        out = []
        for k in range(kmax + 1):
            v = np.asarray(gait(t, derivative=k), dtype=float)
            v = np.broadcast_to(v, t.shape) if v.shape != t.shape else v
            if not np.all(np.isfinite(v)):
                raise ValueError(f"gait(t, derivative={k}) returned non-finite values")
            out.append(v)
        check_alpha(out[0], name="alpha")
        return out

    def _check_gait(self, gait: Gait, period: float, rtol: float = 1e-12) -> float:
        """Validate period, tolerance, periodicity and ``|alpha| < pi/2``; return ``alpha(0)``."""
        if not (isinstance(rtol, (int, float, np.floating)) and 0.0 < rtol < 1.0):
            raise ValueError(f"rtol must be a number in (0, 1), got {rtol!r}")
        if not (isinstance(period, (int, float, np.floating)) and math.isfinite(period) and period > 0):
            raise ValueError(f"period must be a finite number > 0, got {period!r}")
        t = np.linspace(0.0, period, 4097)
        al, ad, add = self._gait_eval(gait, t, 2)
        for k, v, name in ((0, al, "alpha"), (1, ad, "alphadot"), (2, add, "alphaddot")):
            scale = max(1.0, float(np.max(np.abs(v))))
            if abs(v[-1] - v[0]) > 1e-8 * scale:
                raise ValueError(
                    f"gait must be periodic with the given period: {name}(period) - {name}(0) = {v[-1] - v[0]:.3g}"
                )
        return float(al[0])

    def phidot_leading(self, gait: Gait, t: Any) -> np.ndarray:
        """Leading-order rotation rate ``phidot0 = varphi0(alpha) alphadot`` at times ``t``.

        Parameters
        ----------
        gait : callable
            ``gait(t, derivative=k)`` returns the k-th derivative of ``alpha``.
        t : array_like
            Times.
        """
        tt = np.asarray(t, dtype=float)
        al, ad = self._gait_eval(gait, tt, 1)
        return self.varphi0(al) * ad

    def phidot_first(self, gait: Gait, t: Any) -> np.ndarray:
        """First-order rotation rate ``phidot1 = A^phi alphadot^2 + B^phi alphaddot`` (eq. ABphi) at ``t``."""
        tt = np.asarray(t, dtype=float)
        al, ad, add = self._gait_eval(gait, tt, 2)
        core = self._core(al)
        return core["A"][2] * ad * ad + core["B"][2] * add

    def _line_adaptive(self, integrand: Callable[[np.ndarray], np.ndarray], period: float, rtol: float) -> np.ndarray:
        """``int_0^period`` of a vector integrand by Chebyshev quadrature, doubling n to convergence."""
        prev = None
        n = 128
        while True:
            t = _cheb_nodes01(n, period)
            val = integrand(t)
            if prev is not None:
                scale = max(float(np.max(np.abs(val[1]))), 1e-300)
                if float(np.max(np.abs(val[0] - prev))) <= rtol * scale:
                    return val[0]
            prev = val[0]
            if n >= 2**17:
                warnings.warn("first-order quadrature did not converge (gait too rough?)", RuntimeWarning, stacklevel=3)
                return val[0]
            n *= 2

    def dphi_first_order(
        self, gait: Gait, method: str = "line", period: float = 1.0, rtol: float = 1e-12, samples: int = 4096
    ) -> float:
        """First-order net rotation per cycle, ``eps int_Omega W dpsi dalpha`` (eq. Dphi).

        Parameters
        ----------
        gait : callable
            ``gait(t, derivative=k)``, periodic with ``period``; ``|alpha| < pi/2``.
        method : {'line', 'area'}
            ``'line'``: ``eps int_0^T phidot1 dt`` with ``phidot1`` of eq. (ABphi);
            ``'area'``: ``eps int_Omega W`` over the domain bounded by
            ``(alphadot(t), alpha(t))`` (``swimoc.theory.stokes.area_integral``).
        period : float
            Period ``T`` of the gait (the paper uses 1).
        rtol : float
            Relative tolerance of the line quadrature.
        samples : int
            Number of uniform time samples of the boundary curve for ``'area'``.

        Returns
        -------
        float
            ``eps Delta phi1``; positive is counter-clockwise.
        """
        _check_method(method)
        self._check_gait(gait, period, rtol)
        if method == "area":
            return self.p.eps * float(self._area(gait, period, lambda a: self.W(a)[None], samples)[0])

        def integrand(t: np.ndarray) -> np.ndarray:
            al, ad, add = self._gait_eval(gait, t, 2)
            core = self._core(al)
            f = core["A"][2] * ad * ad + core["B"][2] * add
            c = _vals_to_coef(f)
            return np.array([[_cheb_definite(c, period)], [_cheb_definite(_vals_to_coef(np.abs(f)), period)]])

        return self.p.eps * float(self._line_adaptive(integrand, period, rtol)[0])

    def qdot_first(self, gait: Gait, t: Any) -> np.ndarray:
        """First-order cargo velocity ``Qdot1(t)`` (Section 4.2, terms I-IV), shape ``(2,) + t.shape``.

        Frame: ``phi(0) = 0``, i.e. ``phi0 = Phi0(alpha) - Phi0(alpha(0))`` and
        ``phi1(t) = int_0^t phidot1``.  ``phi1`` is computed spectrally on
        ``[0, max(t)]`` (``t`` must be >= 0); intended for plotting and checks.

        Parameters
        ----------
        gait : callable
            ``gait(t, derivative=k)``; ``|alpha| < pi/2``.
        t : array_like
            Times ``>= 0``.
        """
        tt = np.asarray(t, dtype=float)
        if tt.size and (not np.all(np.isfinite(tt)) or tt.min() < 0.0):
            raise ValueError("t must be finite and >= 0")
        tmax = float(tt.max()) if tt.size else 0.0
        a0 = float(self._gait_eval(gait, np.zeros(1), 0)[0][0])
        if tmax > 0.0:
            n = 1024 * max(1, math.ceil(tmax))
            tn = _cheb_nodes01(n, tmax)
            f = self.phidot_first(gait, tn)
            ci = npcheb.chebint(_vals_to_coef(f), m=1, lbnd=-1, scl=0.5 * tmax)
            phi1 = npcheb.chebval(2.0 * tt / tmax - 1.0, ci)
        else:
            phi1 = np.zeros_like(tt)
        return self._qdot1_vals(gait, tt, phi1, a0)

    def _qdot1_vals(self, gait: Gait, t: np.ndarray, phi1: np.ndarray, a0: float) -> np.ndarray:
        al, ad, add = self._gait_eval(gait, t, 2)
        core = self._core(al)
        s, c = core["s"], core["c"]
        A, B = core["A"], core["B"]
        u1x = A[0] * ad * ad + B[0] * add
        u1y = A[1] * ad * ad + B[1] * add
        f1 = A[2] * ad * ad + B[2] * add
        px, py = self._p_tilde(core)
        # in the frame rotated by -Phi0(alpha): u1x e_a + u1y e_a^perp - rho phidot1 e2 + phi1 alphadot p~
        qx = u1x * c - u1y * s + phi1 * ad * px
        qy = u1x * s + u1y * c - self.p.rho * f1 + phi1 * ad * py
        ph = self._prim_eval(al, slice(0, 1))[0] - float(self.Phi0(a0))
        cp, sp = np.cos(ph), np.sin(ph)
        return np.stack([cp * qx - sp * qy, sp * qx + cp * qy])

    def dQ_first_order(
        self, gait: Gait, method: str = "line", period: float = 1.0, rtol: float = 1e-12, samples: int = 4096
    ) -> np.ndarray:
        """First-order net displacement per cycle, ``eps Delta_0 Q1`` (eqs. Dq1alpha, Dq_int), shape ``(2,)``.

        Frame: the one where ``phi = 0`` at the start ``t = 0`` of the cycle (the
        cargo-to-joint direction is ``e1`` then).  Valid for any ``alpha(0)``.

        Parameters
        ----------
        gait : callable
            ``gait(t, derivative=k)``, periodic with ``period``; ``|alpha| < pi/2``.
        method : {'line', 'area'}
            ``'line'``: ``eps int_0^T Qdot1 dt`` with ``Qdot1 = I + II - III + IV``
            (Section 4.2) and ``phi1(t) = int_0^t phidot1``;
            ``'area'``: ``eps R(-Phi0(alpha0)) [int_Omega V + Pi(alpha0) int_Omega W]``
            with ``alpha0 = alpha(0)`` (reduces to eq. Dq1alpha for ``alpha0 = 0``).
        period : float
            Period ``T`` of the gait.
        rtol : float
            Relative tolerance of the line quadrature.
        samples : int
            Number of uniform time samples of the boundary curve for ``'area'``.

        Returns
        -------
        numpy.ndarray
            ``eps Delta_0 Q1`` (2,).

        Notes
        -----
        Cycles one period apart differ by the rotation ``R(Delta phi)`` (eq.
        delta_n).  A cycle started at another time ``tau`` is *not* merely
        rotated when ``Delta phi != 0``: in its own frame (``phi(tau) = 0``)
        ``Delta Q_tau = R(-phi(tau)) [Delta Q_0 + (R(Delta phi) - I) (Q(tau) - Q(0))]``;
        at first order the extra term is ``eps Delta phi1 J (Q0(tau) - Q0(0))``,
        which is the ``Pi(alpha0) int W`` term of the ``'area'`` formula.
        """
        _check_method(method)
        a0 = self._check_gait(gait, period, rtol)
        eps = self.p.eps
        if method == "area":
            vals = self._area(gait, period, lambda a: np.concatenate([self.V(a), self.W(a)[None]]), samples)
            pi0 = self.Pi(a0)
            ph = -float(self.Phi0(a0))
            v = vals[:2] + pi0 * vals[2]
            cp, sp = math.cos(ph), math.sin(ph)
            return eps * np.array([cp * v[0] - sp * v[1], sp * v[0] + cp * v[1]])

        def integrand(t: np.ndarray) -> np.ndarray:
            f = self.phidot_first(gait, t)
            phi1 = _cheb_cumulative_vals(f, period)
            q = self._qdot1_vals(gait, t, phi1, a0)
            cq = _vals_to_coef(q)
            return np.array([_cheb_definite(cq, period), _cheb_definite(_vals_to_coef(np.abs(q)), period)])

        return eps * self._line_adaptive(integrand, period, rtol)

    def torque_coefficient(self, alpha: Any) -> np.ndarray:
        """Leading-order joint-torque coefficient ``T(alpha)``: ``tau~ = T(alpha) alphadot + O(eps)``.

        From ``tau_int = -y_xx(0) e3`` with ``y_xx(0)/eps = -(u0y/2 + thetadot0/3)``
        at leading order: ``T = U0y(alpha)/2 + (varphi0(alpha) + 1)/3``.
        """
        a = check_alpha(alpha)
        return self.U0y(a) / 2.0 + (self.varphi0(a) + 1.0) / 3.0

    def alpha0_from_torque(self, torque_gait: Gait, alpha_mean: float = 0.0, n: int = 1024):
        """The leading-order joint angle of a prescribed joint torque, as a Fourier gait.

        ``alphadot0 = tau~(t) / T(alpha0)`` (:meth:`torque_coefficient`), i.e.
        ``G(alpha0(t)) = G(alpha0(0)) + int_0^t tau~`` with ``G' = T``.  At
        leading order every start gives a periodic solution (the mean joint angle
        is free: a zero-mean joint torque does not pin it), so the start is fixed by
        ``alpha_mean``, the cycle mean of alpha0 (pass the mean of a realised
        orbit to compare with it).  NOTES: evaluate first-order formulas of
        torque-driven gaits on this angle, not on the realised one.

        Raises ValueError (naming tau) for a torque with non-zero mean and
        (naming alpha) when alpha0 leaves |alpha| < pi/2.
        """
        from scipy.optimize import brentq

        from swimoc.gaits import Fourier

        t = np.arange(n) / n
        tau = np.asarray(torque_gait(t), dtype=float)
        F = np.fft.rfft(tau)
        if abs(F[0].real / n) > 1e-9 * max(1.0, float(np.max(np.abs(tau)))):
            raise ValueError(f"tau (the joint torque) must have zero cycle mean, got {F[0].real / n:.3g}")
        k = np.arange(F.size)
        G = np.zeros_like(F)
        G[1:] = F[1:] / (2j * np.pi * k[1:])
        S = np.fft.irfft(G, n=n)
        S -= S[0]  # int_0^t tau~
        grid = np.linspace(-ALPHA_MAX, ALPHA_MAX, 4001)[1:-1]
        Tg = self.torque_coefficient(grid)
        if np.any(Tg <= 0):
            raise ValueError("the leading-order joint-torque coefficient is not positive: cannot invert")
        Gg = np.concatenate([[0.0], np.cumsum(0.5 * (Tg[1:] + Tg[:-1]) * np.diff(grid))])

        def angle(a0: float) -> np.ndarray:
            target = np.interp(a0, grid, Gg) + S
            if target.min() <= Gg[0] or target.max() >= Gg[-1]:
                raise ValueError("alpha: the leading-order joint angle of this torque leaves |alpha| < pi/2")
            return np.interp(target, Gg, grid)

        lo = grid[np.searchsorted(Gg, Gg[0] - S.min() + 1e-12)]
        hi = grid[np.searchsorted(Gg, Gg[-1] - S.max() - 1e-12) - 1]
        if not lo < hi:
            raise ValueError("alpha: the leading-order joint angle of this torque leaves |alpha| < pi/2")
        a0 = brentq(lambda a: float(np.mean(angle(a)) - alpha_mean), lo + 1e-9, hi - 1e-9, xtol=1e-13)
        # a smooth gait with exact derivatives: the trigonometric interpolant, truncated
        # where its coefficients reach round-off
        A = np.fft.rfft(angle(a0)) / n
        keep = np.nonzero(np.abs(A[1:-1]) > 1e-13 * np.max(np.abs(A)))[0]
        kmax = int(keep[-1]) + 1 if keep.size else 1
        return Fourier(a0=float(A[0].real), cos=tuple(2 * A[1:kmax + 1].real), sin=tuple(-2 * A[1:kmax + 1].imag))

    def _area(self, gait: Gait, period: float, field: Callable[[np.ndarray], np.ndarray], samples: int) -> np.ndarray:
        """``int_Omega field(alpha) dpsi dalpha`` by ``swimoc.theory.stokes.area_integral``."""
        if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 16:
            raise ValueError(f"samples must be an integer >= 16, got {samples!r}")
        try:
            from swimoc.theory.stokes import area_integral
        except ImportError as exc:  # pragma: no cover - depends on the sibling module
            raise NotImplementedError("method='area' needs swimoc.theory.stokes.area_integral") from exc
        t = np.linspace(0.0, period, int(samples), endpoint=False)
        al, ad = self._gait_eval(gait, t, 1)
        return np.asarray(area_integral(field, ad, al), dtype=float)


_CHUNK = 1 << 14


def _chunked(func: Callable[[np.ndarray], np.ndarray], a: np.ndarray, m: int) -> np.ndarray:
    """Evaluate ``func`` (1-D alpha -> (m, n)) on ``a`` in cache-sized chunks; shape ``(m,) + a.shape``."""
    flat = np.ascontiguousarray(a, dtype=float).reshape(-1)
    out = np.empty((m, flat.size))
    for i in range(0, flat.size, _CHUNK):
        out[:, i : i + _CHUNK] = func(flat[i : i + _CHUNK])
    return out.reshape((m,) + a.shape)
