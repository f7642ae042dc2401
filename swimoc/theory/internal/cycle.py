"""Cycle integrals of the internal swimmer's first-order theory: net rotation and displacement per cycle.

``Delta phi = eps int_Omega W`` (eq. Dphi) and ``Delta_0 Q = eps int_Omega V``
(eq. Dq1alpha), by a spectrally accurate line integral in time or by the
Stokes area formula; the leading-order joint angle of a prescribed torque.
"""

from __future__ import annotations

import math
import warnings
from typing import Any, Callable

import numpy as np
import numpy.polynomial.chebyshev as npcheb

from swimoc.theory.internal.common import (ALPHA_MAX, Gait, _check_method, _cheb_cumulative_vals, _cheb_definite,
                                           _cheb_nodes01, _vals_to_coef, check_alpha)
from swimoc.theory.internal.fields import FirstOrderFields

__all__ = ["InternalTheory"]


class InternalTheory(FirstOrderFields):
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
    first use; everything else is closed form.  See :mod:`swimoc.theory.internal`
    for the derivation and the sign convention of ``a``, ``b``.  The class is
    built in three layers: :class:`~swimoc.theory.internal.leading.LeadingOrder`
    (``M``, ``U0``, ``p1``), :class:`~swimoc.theory.internal.fields.FirstOrderFields`
    (``A``, ``B``, ``W``, ``V``) and the cycle integrals here.
    """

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
