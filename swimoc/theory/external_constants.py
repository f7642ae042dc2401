"""Closed-form first-order constants of the externally actuated swimmer (paper, Section 3 and Appendix).

``U0y`` (eq. ``uy0``), the tail shape ``p1`` (eq. ``p1``), ``U1y`` (eq.
``uy1``), ``U1x`` (eq. ``ux``), ``C = U1x + U1y`` (eq. ``C``), the torque
coefficient ``T0`` and the Appendix's ``varphi1``, ``U1y_tilde``.  Re-exported
by :mod:`swimoc.theory.external`, which uses them for the displacement of any gait.
"""

from __future__ import annotations

from dataclasses import dataclass

from numpy.polynomial import Polynomial

from swimoc.params import Params

__all__ = ["U0y", "p1", "U1y", "U1x", "C", "T0", "varphi1", "U1y_tilde", "ExternalConstants",
           "first_order_constants"]


# --------------------------------------------------------------------------- constants
def U0y(p: Params) -> float:
    """Leading-order transverse velocity coefficient, ``u0y = U0y phidot`` (eq. ``uy0``).

    ``U0y = (eta rho - 1/2) / (eta + 1)``.  The Appendix prints
    ``(eta rho + 1/2)/(eta + 1)``; its own linear system gives the minus sign
    (NOTES item 3).
    """
    return (p.eta * p.rho - 0.5) / (p.eta + 1.0)


def p1(p: Params) -> Polynomial:
    """Leading-order tail shape ``p1(x)``, ``y1 = -p1(x) phidot`` (eq. ``p1``), exactly.

    ``p1 = int_0^x int_0^x1 int_x2^1 int_x3^1 (U0y + x4) dx4 dx3 dx2 dx1``, i.e.
    the quintic solving ``p1'''' = U0y + x`` (so ``-y1'''' = (U0y + x) phidot``,
    eq. ``eq_y1``) with the clamped/free conditions
    ``p1(0) = p1'(0) = p1''(1) = p1'''(1) = 0`` (eq. ``BCk``).

    Returns
    -------
    numpy.polynomial.Polynomial
        In the plain variable ``x`` (default domain and window).
    """
    f = Polynomial([U0y(p), 1.0])  # p1''''
    d3 = f.integ(lbnd=1.0)  # p1'''(1) = 0
    d2 = d3.integ(lbnd=1.0)  # p1''(1) = 0
    d1 = d2.integ(lbnd=0.0)  # p1'(0) = 0
    return d1.integ(lbnd=0.0)  # p1(0) = 0


def _int01(q: Polynomial) -> float:
    return float(q.integ(lbnd=0.0)(1.0))


def U1y(p: Params) -> float:
    """First-order transverse velocity coefficient, ``u1y = U1y phiddot`` (eq. ``uy1``).

    ``U1y = int_0^1 p1 / (eta + 1)``.
    """
    return _int01(p1(p)) / (p.eta + 1.0)


def U1x(p: Params) -> float:
    """First-order longitudinal velocity coefficient, ``u1x = U1x phidot^2`` (eq. ``ux``).

    ``U1x = -( gamma/(eta + gamma) int_0^1 p1 + (1 - gamma)/(2 (eta + gamma)) p1''(0)^2 )``.
    (The last line of the eqnarray before eq. ``ux`` drops the factor
    ``1/(eta + gamma)`` of the second term; eq. ``ux`` is right, NOTES item 5.)
    """
    q = p1(p)
    g, e = p.gamma, p.eta
    return -(g / (e + g) * _int01(q) + (1.0 - g) / (2.0 * (e + g)) * float(q.deriv(2)(0.0)) ** 2)


def C(p: Params) -> float:
    """Motility-map constant ``C = U1x + U1y`` by its printed closed form (eq. ``C``).

    ``C = -(1 - gamma) (5 + 12 eta (2 + 5 rho) + 4 eta^2 (7 + 42 rho + 45 rho^2))
    / (1440 (1 + eta)^2 (gamma + eta))``; negative for ``gamma < 1`` (head-first
    swimming).  The tests check it against ``U1x(p) + U1y(p)``.
    """
    e, r, g = p.eta, p.rho, p.gamma
    num = 5.0 + 12.0 * e * (2.0 + 5.0 * r) + 4.0 * e**2 * (7.0 + 42.0 * r + 45.0 * r**2)
    return -(1.0 - g) * num / (1440.0 * (1.0 + e) ** 2 * (g + e))


def T0(p: Params) -> float:
    """Leading-order rotational resistance, ``tau~ = T0 phidot0`` (eq. ``phi_0``).

    ``T0 = eta_rot + (4 eta (1 + 3 rho + 3 rho^2) + 1) / (12 (eta + 1))``, which
    equals ``eta_rot + eta rho^2 + 1/3 + U0y/2 - eta rho U0y`` from the order-0
    moment balance (eq. ``ext4k``) with ``y1''(0) = -(U0y/2 + 1/3) phidot0``.
    """
    e, r = p.eta, p.rho
    return p.eta_rot + (4.0 * e * (1.0 + 3.0 * r + 3.0 * r**2) + 1.0) / (12.0 * (e + 1.0))


def varphi1(p: Params) -> float:
    """First-order angle coefficient for a prescribed torque, ``phidot1 = varphi1 phiddot0`` (Appendix).

    ``varphi1 = T0^-1 ( int_0^1 int_x^1 p1 + U0y int_0^1 p1 )``, where
    ``int_0^1 int_x^1 p1 = int_0^1 x p1(x) dx``.
    """
    q = p1(p)
    return (_int01(q * Polynomial([0.0, 1.0])) + U0y(p) * _int01(q)) / T0(p)


def U1y_tilde(p: Params) -> float:
    """First-order transverse velocity coefficient for a prescribed torque (Appendix).

    ``u1y = U1y_tilde phiddot0`` with ``U1y_tilde = U0y varphi1 + U1y``.
    """
    return U0y(p) * varphi1(p) + U1y(p)


@dataclass(frozen=True)
class ExternalConstants:
    """All first-order constants of the externally actuated swimmer for one :class:`Params`."""

    U0y: float
    U1x: float
    U1y: float
    C: float
    T0: float
    varphi1: float
    U1y_tilde: float

    def to_dict(self) -> dict[str, float]:
        """Plain dict, for JSON metadata."""
        return {k: getattr(self, k) for k in ("U0y", "U1x", "U1y", "C", "T0", "varphi1", "U1y_tilde")}


def first_order_constants(p: Params) -> ExternalConstants:
    """The constants ``U0y, U1x, U1y, C, T0, varphi1, U1y_tilde`` as one record."""
    return ExternalConstants(U0y(p), U1x(p), U1y(p), C(p), T0(p), varphi1(p), U1y_tilde(p))
