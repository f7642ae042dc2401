"""First-order (small Machin number) theory of the externally actuated swimmer.

Paper, Section 3 (prescribed angle: eqs. ``ext1``-``ext3``, ``uy0``, ``p1``,
``uy1``, ``ux``, ``C``, ``Dq``, ``Horiz``) and the Appendix (prescribed torque:
eqs. ``ext4k``, ``phi_0``, ``partialOtorque``).  The tail bends like
``y = -eps p1(x) phidot + O(eps^2)``; the cargo velocity is

    Qdot = Qdot_0 + eps Qdot_1,
    Qdot_0 = (U0y - rho) phidot e_phi^perp,
    Qdot_1 = U1x phidot^2 e_phi + U1y phiddot e_phi^perp          (eq. dq0dq1)

and over one period ``Delta Q = eps int_Omega C e_phi dpsi dphi + O(eps^2)``
with ``C = U1x + U1y`` and ``dOmega = {(phidot, phi)}`` (eq. ``Dq``).  All
displacements are in the lab frame ``(e1, e2)``, ``e_phi = (cos phi, sin phi)``,
``e_phi^perp = (-sin phi, cos phi)``.

Slips of the paper handled here (see ``shared/paper/NOTES.md``): the Appendix's
``U0y = (eta rho + 1/2)/(eta + 1)`` is a typo for eq. ``uy0``
``(eta rho - 1/2)/(eta + 1)`` (item 3); the eqnarray before eq. ``ux`` drops a
factor ``1/(eta + gamma)``, eq. ``ux`` itself is right (item 5).

A *gait* is any callable ``g(t, derivative=k)`` returning the value (``k=0``) or
the exact ``k``-th time derivative (``k = 1, 2, 3``) of a 1-periodic function as
a numpy array of the shape of ``t``.  For ``drive='angle'`` the gait is
``phi(t)``; for ``drive='torque'`` it is the normalised external torque
``tau~(t)`` (``tau_ext = eps tau~ e3``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from swimoc.params import Params, check_positive
from swimoc.theory.external_constants import (C, T0, U0y, U1x, U1y, U1y_tilde, ExternalConstants,
                                              first_order_constants, p1, varphi1)
from swimoc.theory.stokes import area_integral

__all__ = [
    "U0y",
    "p1",
    "U1y",
    "U1x",
    "C",
    "T0",
    "varphi1",
    "U1y_tilde",
    "ExternalConstants",
    "first_order_constants",
    "velocity_field",
    "phi0_from_torque",
    "dQ_first_order",
    "dQx_sinusoid",
    "direction_switch_amplitudes",
    "LeadingOrderTorque",
    "torque_first_order",
    "torque_bound_thrust",
]

Gait = Callable[..., Any]

_DRIVES = ("angle", "torque")
_METHODS = ("line", "area", "reduced")
#: Gauss-Legendre nodes per panel for torque quadratures.
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)


# --------------------------------------------------------------------------- helpers
def _check_params(p: Params) -> Params:
    if not isinstance(p, Params):
        raise ValueError(f"p must be a swimoc.params.Params, got {type(p).__name__}")
    return p


def _check_int(name: str, value: int, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _eval(gait: Gait, t: NDArray[np.float64], k: int, name: str) -> NDArray[np.float64]:
    """``gait(t, derivative=k)`` as a finite float array of the shape of ``t`` (the gait sees 1-D ``t``)."""
    if not callable(gait):
        raise ValueError(f"{name} must be callable as {name}(t, derivative=k), got {type(gait).__name__}")
    flat = np.ascontiguousarray(t, dtype=float).ravel()
    vals = np.asarray(gait(flat, derivative=k), dtype=float)
    try:
        vals = np.broadcast_to(vals, flat.shape).reshape(t.shape).astype(float)
    except ValueError:
        raise ValueError(f"{name}(t, derivative={k}) must return an array of shape {flat.shape}, got {vals.shape}") from None
    if not np.all(np.isfinite(vals)):
        raise ValueError(f"{name}(t, derivative={k}) returned non-finite values")
    return vals


def _check_periodic(gait: Gait, name: str, what: str, kmax: int) -> None:
    """Raise unless ``gait`` and its first ``kmax`` derivatives agree at t = 0 and t = 1."""
    ends = np.array([0.0, 1.0])
    for k in range(kmax + 1):
        v = _eval(gait, ends, k, name)
        probe = np.abs(_eval(gait, np.linspace(0.0, 1.0, 17), k, name))
        scale = 1.0 + float(np.max(probe))
        if abs(v[1] - v[0]) > 1e-9 * scale:
            raise ValueError(
                f"{name} must be 1-periodic ({what}): derivative {k} is {v[0]:.6g} at t=0 but {v[1]:.6g} at t=1"
            )


def _lab_frame(phi: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([c, s]), np.stack([-s, c])


def _e_phi(y: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.stack([np.cos(y), np.sin(y)])


# --------------------------------------------------------------------------- motility map
def velocity_field(p: Params, phi: ArrayLike) -> NDArray[np.float64]:
    """Motility map of the externally actuated swimmer, ``V(psi, phi) = C e_phi`` (eq. ``Dq``).

    Parameters
    ----------
    p : Params
    phi : array_like
        Angles (the field does not depend on ``psi = phidot``).

    Returns
    -------
    ndarray, shape ``(2,) + np.shape(phi)``
        ``C (cos phi, sin phi)`` in the lab frame.
    """
    _check_params(p)
    return C(p) * _e_phi(np.asarray(phi, dtype=float))


# --------------------------------------------------------------------------- torque drive
def phi0_from_torque(
    p: Params,
    torque_gait: Gait,
    t: ArrayLike,
    phi_mean: float = 0.0,
    *,
    n: int = 2048,
    mean_rtol: float = 1e-9,
) -> NDArray[np.float64]:
    """Leading-order angle ``phi0`` for a prescribed torque (eq. ``phi_0``) and its derivatives.

    ``phi0(t) = phi_in + T0^-1 int_0^t tau~``, with ``phi_in`` chosen so that
    the cycle mean of ``phi0`` is ``phi_mean``.

    Parameters
    ----------
    p : Params
    torque_gait : callable
        ``tau~(t, derivative=k)``, 1-periodic with zero cycle mean.
    t : array_like
        Times (any real values; ``phi0`` is 1-periodic).
    phi_mean : float
        Cycle mean of ``phi0``.
    n : int
        Panels on ``[0, 1]`` of the 8-point Gauss-Legendre rule used for the
        cumulative integral of ``tau~`` (exact for polynomial pieces of degree 15;
        spectrally accurate per panel for smooth torques; the error is confined
        to the panels holding a kink or jump of ``tau~``).
    mean_rtol : float
        Tolerance on ``|mean tau~| / mean |tau~|``; a residual mean within it is
        removed.

    Returns
    -------
    ndarray, shape ``(3,) + np.shape(t)``
        ``phi0, phi0dot = tau~/T0, phi0ddot = tau~'/T0``.

    Raises
    ------
    ValueError
        If ``tau~`` has a nonzero cycle mean: then ``phi0`` drifts by
        ``mean/T0`` per period and the orbit is not periodic.
    """
    _check_params(p)
    n = _check_int("n", n, 1)
    mean_rtol = check_positive("mean_rtol", mean_rtol)
    phi_mean = float(phi_mean)
    if not math.isfinite(phi_mean):
        raise ValueError(f"phi_mean must be finite, got {phi_mean!r}")
    tq = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(tq)):
        raise ValueError("t must be finite")
    t0 = T0(p)
    # panel integrals of tau on [j/n, (j+1)/n]
    nodes = (np.arange(n)[:, None] + 0.5 * (_GL_NODES[None, :] + 1.0)) / n
    wts = np.broadcast_to(0.5 * _GL_WEIGHTS / n, nodes.shape)
    tau_nodes = _eval(torque_gait, nodes, 0, "tau")
    panel = np.sum(wts * tau_nodes, axis=1)
    mean = float(np.sum(panel))
    scale = float(np.sum(wts * np.abs(tau_nodes)))
    if abs(mean) > mean_rtol * scale:
        raise ValueError(
            f"tau (the torque gait) must have zero cycle mean, got mean {mean:.6g} (mean |tau| = {scale:.6g}): "
            "phi0 would drift by mean/T0 per period and the orbit is not periodic"
        )
    # cumulative integral Phi(t) = int_0^t (tau - mean) at panel edges, then inside the panel
    edges = np.concatenate([[0.0], np.cumsum(panel)]) - mean * np.arange(n + 1) / n
    # cycle mean of Phi: int_0^1 (1 - s) (tau(s) - mean) ds
    phi_bar = float(np.sum(wts * (1.0 - nodes) * (tau_nodes - mean)))
    tm = np.mod(tq.ravel(), 1.0)
    j = np.minimum(np.floor(tm * n).astype(int), n - 1)
    left = j / n
    sub = left[:, None] + (tm - left)[:, None] * 0.5 * (_GL_NODES[None, :] + 1.0)
    part = (tm - left) * np.sum(0.5 * _GL_WEIGHTS[None, :] * _eval(torque_gait, sub, 0, "tau"), axis=1)
    Phi = edges[j] + part - mean * (tm - left)
    phi_in = phi_mean - phi_bar / t0
    phi0 = (phi_in + Phi / t0).reshape(tq.shape)
    dphi0 = (_eval(torque_gait, tq, 0, "tau") - mean) / t0
    ddphi0 = _eval(torque_gait, tq, 1, "tau") / t0
    return np.stack([phi0, dphi0, ddphi0])


# --------------------------------------------------------------------------- displacement
def dQ_first_order(
    p: Params,
    gait: Gait,
    *,
    drive: str = "angle",
    n: int = 2048,
    phi_mean: float = 0.0,
    method: str = "line",
    mean_rtol: float = 1e-9,
) -> NDArray[np.float64]:
    """First-order net displacement per period ``eps Delta Q1`` in the lab frame (eqs. ``dq0dq1``, ``Dq``).

    Parameters
    ----------
    p : Params
    gait : callable
        ``g(t, derivative=k)``: the angle ``phi(t)`` (``drive='angle'``) or the
        normalised torque ``tau~(t)`` (``drive='torque'``), 1-periodic.
    drive : {'angle', 'torque'}
        Prescribed angle (Section 3) or prescribed torque (Section 3.3 and the
        Appendix).  For a torque the formula is evaluated on the leading-order
        angle ``phi0 = phi_in + T0^-1 int_0^t tau~`` (:func:`phi0_from_torque`),
        not on the realised angle (NOTES, first-order check of torque-driven
        gaits); ``tau~`` must have zero cycle mean.
    n : int
        Uniform time samples ``t_j = j/n`` of one period.
    phi_mean : float
        Cycle mean of ``phi0`` (``drive='torque'`` only; for ``drive='angle'``
        put the offset into the gait).
    method : {'line', 'area', 'reduced'}
        ``'line'``: ``int_0^1 (U1x phidot^2 e_phi + U1y phiddot e_phi^perp) dt``
        (eq. ``dq0dq1``) by the uniform trapezoid rule (spectrally accurate for
        smooth periodic gaits).  ``'area'``: ``C int_Omega e_phi dpsi dphi``
        (eq. ``Dq``) by :func:`swimoc.theory.stokes.area_integral` on the curve
        ``(phidot, phi)`` sampled at ``t_j``.  ``'reduced'``:
        ``C int_0^1 phidot^2 e_phi dt`` (after integrating the ``phiddot`` term
        by parts; needs no second derivative).
    mean_rtol : float
        Zero-mean tolerance for the torque (see :func:`phi0_from_torque`).

    Returns
    -------
    ndarray, shape (2,)
        ``eps Delta Q1``; the true displacement is this plus ``O(eps^2)``.
        ``Delta Q0 = 0`` for every periodic gait (eq. ``Dq0``).

    Raises
    ------
    ValueError
        On an unknown ``drive`` or ``method``, a non-periodic gait, a torque with
        nonzero cycle mean, or ``phi_mean != 0`` with ``drive='angle'``.
    """
    _check_params(p)
    if drive not in _DRIVES:
        raise ValueError(f"drive must be one of {_DRIVES}, got {drive!r}")
    if method not in _METHODS:
        raise ValueError(f"method must be one of {_METHODS}, got {method!r}")
    n = _check_int("n", n, 8)
    t = np.arange(n) / n
    if drive == "angle":
        if float(phi_mean) != 0.0:
            raise ValueError("phi_mean applies to drive='torque' only; for drive='angle' put the offset into the gait")
        _check_periodic(gait, "gait", "the prescribed angle phi", 1)
        phi = _eval(gait, t, 0, "gait")
        dphi = _eval(gait, t, 1, "gait")
        ddphi = _eval(gait, t, 2, "gait") if method == "line" else None
    else:
        _check_periodic(gait, "tau", "the prescribed torque", 0)
        phi, dphi, ddphi = phi0_from_torque(p, gait, t, phi_mean, n=n, mean_rtol=mean_rtol)
    if method == "area":
        dq1 = C(p) * area_integral(_e_phi, dphi, phi)
    elif method == "reduced":
        e, _ = _lab_frame(phi)
        dq1 = C(p) * np.mean(dphi**2 * e, axis=1)
    else:
        e, ep = _lab_frame(phi)
        dq1 = np.mean(U1x(p) * dphi**2 * e + U1y(p) * ddphi * ep, axis=1)
    return p.eps * np.asarray(dq1, dtype=float)


def dQx_sinusoid(p: Params, A: ArrayLike) -> float | NDArray[np.float64]:
    """Horizontal displacement for ``phi = A sin(2 pi t)``: ``eps C (2 pi)^2 A J1(A)`` (eq. ``Horiz``).

    Parameters
    ----------
    p : Params
    A : array_like
        Amplitudes (vectorised).

    Returns
    -------
    float or ndarray
        ``Delta Q . e1`` to first order; ``Delta Q . e2 = 0`` by symmetry.  Uses
        ``int_0^1 cos^2(2 pi t) cos(A sin 2 pi t) dt = J1(A)/A``.
    """
    _check_params(p)
    from scipy.special import j1  # on use: keeps the CLI's start-up light

    a = np.asarray(A, dtype=float)
    out = p.eps * C(p) * (2.0 * np.pi) ** 2 * a * j1(a)
    return float(out) if out.ndim == 0 else out


def direction_switch_amplitudes(k: int) -> NDArray[np.float64]:
    """The first ``k`` amplitudes where the sinusoid's horizontal displacement changes sign.

    These are the positive zeros of ``J1`` (eq. ``Horiz``): 3.8317, 7.0156, ...
    Below the first one the swimmer moves head-first (``-e1``).
    """
    from scipy.special import jn_zeros  # on use

    k = _check_int("k", k, 1)
    return jn_zeros(1, k)


# --------------------------------------------------------------------------- torques
@dataclass(frozen=True, eq=False)
class LeadingOrderTorque:
    """Leading-order external torque ``tau~ = T0 phidot`` needed to prescribe an angle gait.

    A gait itself: ``torque(t, derivative=k) = T0 * angle_gait(t, derivative=k + 1)``
    (``k <= 2`` when the angle gait provides derivatives up to 3).  Feeding it to
    :func:`dQ_first_order` with ``drive='torque'`` and ``phi_mean`` = the mean of
    the angle reproduces the prescribed-angle result at first order.
    """

    T0: float
    angle_gait: Gait

    def __call__(self, t: ArrayLike, derivative: int = 0) -> NDArray[np.float64]:
        """``T0`` times derivative ``derivative + 1`` of the angle gait."""
        k = _check_int("derivative", derivative, 0)
        tt = np.asarray(t, dtype=float)
        return self.T0 * _eval(self.angle_gait, tt, k + 1, "angle_gait")


def torque_first_order(p: Params, gait: Gait) -> LeadingOrderTorque:
    """Leading-order external torque ``tau~ = T0 phidot`` for a prescribed angle (eqs. ``ext4k``, ``phi_0``).

    Parameters
    ----------
    p : Params
    gait : callable
        The angle gait ``phi(t, derivative=k)``.

    Returns
    -------
    LeadingOrderTorque
        Callable ``(t, derivative=0)``; e.g. ``max |tau~|`` on a grid checks a
        torque bound.  The physical torque is ``eps tau~ e3 + O(eps^2)``.
    """
    _check_params(p)
    if not callable(gait):
        raise ValueError(f"gait must be callable as gait(t, derivative=k), got {type(gait).__name__}")
    return LeadingOrderTorque(T0(p), gait)


def torque_bound_thrust(p: Params, tau_max: float) -> float:
    """Leading-order upper bound on ``|Delta Q|`` under a torque bound ``|tau~| <= tau_max``.

    ``|Delta Q| <= eps |C| (tau_max / T0)^2 + O(eps^2)``.  Indeed
    ``phidot0 = tau~ / T0`` (eq. ``phi_0``), so ``phidot0^2 <= (tau_max/T0)^2`` and
    ``int_0^1 phidot0^2 dt <= (tau_max/T0)^2``; and
    ``|Delta Q1| = |C| |int_0^1 phidot0^2 e_phi0 dt| <= |C| int_0^1 phidot0^2 dt``
    because ``|e_phi0| = 1`` and ``phidot0^2 >= 0`` (``|int e w| <= int |e| w``).
    Equality needs ``|tau~| = tau_max`` almost everywhere (bang-bang) with
    ``phi0`` nearly constant, so the bound is approached only by small
    amplitudes at high torque switching rate.

    Parameters
    ----------
    p : Params
    tau_max : float
        Bound on the normalised torque ``|tau~|`` (> 0).
    """
    _check_params(p)
    tau_max = check_positive("tau_max", tau_max)
    return p.eps * abs(C(p)) * (tau_max / T0(p)) ** 2
