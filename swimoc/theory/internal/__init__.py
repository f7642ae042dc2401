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

from swimoc.theory.internal.common import ALPHA_MAX, check_alpha
from swimoc.theory.internal.cycle import InternalTheory
from swimoc.theory.internal.fields import FirstOrderFields
from swimoc.theory.internal.leading import LeadingOrder

__all__ = ["InternalTheory", "check_alpha", "ALPHA_MAX", "LeadingOrder", "FirstOrderFields"]
