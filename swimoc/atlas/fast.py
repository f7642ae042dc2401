"""Vectorised first-order evaluators for dense atlases (millions of points per second).

* External swimmer, ``phi = offset + A sin(2 pi t + phase)``: the closed form of
  eq. ``Horiz`` rotated by the offset,
  ``Delta Q = eps C (2 pi)^2 A J1(A) (cos offset, sin offset)`` (the phase does
  not matter).  It follows from ``Delta Q = eps C int_0^1 phidot^2 e_phi dt``
  and ``int_0^1 cos^2(2 pi t) exp(i A sin 2 pi t) dt = J1(A)/A``.
* Internal swimmer, ``alpha = offset + A sin(2 pi t + phase)``: the net rotation
  ``Delta phi = eps int_Omega W dpsi dalpha = eps int_0^1 alphadot^2 W(alpha) dt``
  (eq. ``Dphi``), here ``eps (2 pi A)^2 / pi int_{-1}^{1} sqrt(1 - s^2)
  W(offset + A s) ds``, by Gauss-Chebyshev quadrature (second kind) on a
  tabulated ``W`` (:class:`WTable`, built once per parameter set from
  :meth:`swimoc.theory.internal.InternalTheory.W`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import j1

from swimoc.registry import Registry

__all__ = ["external_sinusoid_fo", "WTable", "internal_sinusoid_dphi_fo", "ExternalSinusoidClosedForm",
           "SINUSOID_CLOSED_FORMS"]


def external_sinusoid_fo(C: float, eps: ArrayLike, amplitude: ArrayLike, offset: ArrayLike = 0.0) -> NDArray[np.float64]:
    """First-order displacement of the external swimmer for sinusoidal angle gaits (vectorised).

    Parameters
    ----------
    C : float
        Motility constant :func:`swimoc.theory.external.C` (depends on rho,
        gamma, eta, not on eps).
    eps, amplitude, offset : array_like
        Broadcast together.

    Returns
    -------
    ndarray, shape ``(2,) + broadcast shape``
        ``eps C (2 pi)^2 A J1(A) (cos offset, sin offset)``.
    """
    eps, a, o = np.broadcast_arrays(np.asarray(eps, float), np.asarray(amplitude, float), np.asarray(offset, float))
    mag = eps * (C * (2.0 * math.pi) ** 2) * a * j1(a)
    return np.stack([mag * np.cos(o), mag * np.sin(o)])


class WTable:
    """``W(alpha)`` of the internal swimmer tabulated on ``|alpha| < pi/2`` for fast interpolation.

    Parameters
    ----------
    theory : swimoc.theory.internal.InternalTheory
        Provides the exact ``W``.
    n : int
        Uniform table points on ``[-a_max, a_max]`` (linear interpolation;
        relative error ~ ``(pi/n)^2 max|W''| / 8``, about 1e-8 for 2**15).
    a_max : float
        Table half-width (just below pi/2; W is singular-free there).
    """

    def __init__(self, theory, n: int = 2**15, a_max: float = 0.5 * math.pi * (1 - 1e-9)) -> None:
        if int(n) != n or n < 16:
            raise ValueError(f"n must be an integer >= 16, got {n!r}")
        self.a_max = float(a_max)
        self.alpha = np.linspace(-self.a_max, self.a_max, int(n))
        self.values = np.asarray(theory.W(self.alpha), dtype=float)
        self._x0 = -self.a_max
        self._inv_h = (int(n) - 1) / (2.0 * self.a_max)

    def __call__(self, alpha: ArrayLike) -> NDArray[np.float64]:
        """Interpolated ``W(alpha)`` (NaN outside the table)."""
        a = np.asarray(alpha, dtype=float)
        u = (a - self._x0) * self._inv_h
        i = np.clip(np.floor(u).astype(np.intp), 0, self.values.size - 2)
        f = u - i
        out = self.values[i] * (1.0 - f) + self.values[i + 1] * f
        return np.where(np.abs(a) <= self.a_max, out, np.nan)


def _gauss_chebyshev_u(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    k = np.arange(1, n + 1)
    x = np.cos(k * math.pi / (n + 1))
    w = math.pi / (n + 1) * np.sin(k * math.pi / (n + 1)) ** 2
    return x, w


def internal_sinusoid_dphi_fo(table: WTable, eps: ArrayLike, amplitude: ArrayLike, offset: ArrayLike,
                              nodes: int = 12) -> NDArray[np.float64]:
    """First-order net rotation of the internal swimmer for ``alpha = offset + A sin(2 pi t + phase)`` (vectorised).

    Parameters
    ----------
    table : WTable
        ``W`` of the parameter set (eps enters only as the prefactor).
    eps, amplitude, offset : array_like
        Broadcast together; points with ``|offset| + |A| > pi/2`` give NaN.
    nodes : int
        Gauss-Chebyshev (second kind) nodes; W is analytic on ``|alpha| < pi/2``
        so 12 nodes are already at the ~1e-9 accuracy of the default table.

    Returns
    -------
    ndarray
        ``eps (2 pi A)^2 / pi sum_i w_i W(offset + A s_i)``.
    """
    eps, a, o = np.broadcast_arrays(np.asarray(eps, float), np.asarray(amplitude, float), np.asarray(offset, float))
    s, w = _gauss_chebyshev_u(int(nodes))
    acc = np.zeros(a.shape)
    for si, wi in zip(s, w):
        acc += wi * table(o + a * si)
    out = eps * (2.0 * math.pi * a) ** 2 / math.pi * acc
    return np.where(np.abs(o) + np.abs(a) <= 0.5 * math.pi + 1e-12, out, np.nan)  # closed: touching tail


class ExternalSinusoidClosedForm:
    """Closed-form first order of the external swimmer for ``phi = offset + A sin(2 pi t + phase)``.

    :meth:`point` for one point, :meth:`chunk` for many (one ``C`` per
    ``(rho, rf_over_L)``); registered in :data:`SINUSOID_CLOSED_FORMS`.
    """

    @staticmethod
    def point(p, amplitude: float, offset: float) -> tuple[float, float]:
        """``eps Delta Q1`` of one point with parameters ``p``."""
        from swimoc.theory.external import C

        dq = external_sinusoid_fo(C(p), p.eps, amplitude, offset)
        return float(dq[0]), float(dq[1])

    @staticmethod
    def chunk(v: dict, make_params) -> dict[str, list]:
        """Journal values of many points: ``v`` maps rho, rf_over_L, eps, amplitude, offset to arrays."""
        from swimoc.theory.external import C

        c = np.empty(v["eps"].size)
        for rho, rf in set(zip(v["rho"].tolist(), v["rf_over_L"].tolist())):
            sel = (v["rho"] == rho) & (v["rf_over_L"] == rf)
            c[sel] = C(make_params({"rho": rho, "eps": 1.0, "rf_over_L": rf}))
        dq = external_sinusoid_fo(1.0, v["eps"] * c, v["amplitude"], v["offset"])
        return {"dQ_x_fo": dq[0].tolist(), "dQ_y_fo": dq[1].tolist(), "dphi_fo": [0.0] * c.size}


#: Swimmer families whose first order of sinusoidal angle gaits has a closed form (the atlas's fast path).
SINUSOID_CLOSED_FORMS = Registry("closed-form sinusoid first order", {"external": ExternalSinusoidClosedForm()})


def batches_sinusoids(defn) -> bool:
    """True where :func:`external_sinusoid_orbit_chunk` evaluates ``defn``'s points in numpy batches: swimmer
    'external', drive 'angle', gait family 'sinusoid', evaluators among {'first_order', 'orbit'} with
    'orbit', the linear model, no string axis and the standard point variables (else: point by point)."""
    if not (defn.swimmer in SINUSOID_CLOSED_FORMS and defn.drive == "angle" and defn.gait.family == "sinusoid"
            and set(defn.evaluators) <= {"first_order", "orbit"} and "orbit" in defn.evaluators
            and getattr(defn, "model", "linear") == "linear" and not any(a.is_string for a in defn.axes)):
        return False  # (a model axis, or a nonlinear tail: the point-by-point evaluators)
    from swimoc.atlas.point import point_variables

    return set(point_variables(defn)[0]) == {"dQ_x", "dQ_y", "dphi", "torque_max", "residual", "max_deflection",
                                             "validity_flags", "wall_s"} | (
        {"dQ_x_fo", "dQ_y_fo", "dphi_fo"} if "first_order" in defn.evaluators else set())


def external_sinusoid_orbit_chunk(defn, arrays: dict, model_of) -> dict | None:
    """Orbits (and first order) of a chunk of external-swimmer sinusoid points, batched per model.

    For definitions with swimmer 'external', drive 'angle', gait family
    'sinusoid' and evaluators among {'first_order', 'orbit'}: the points are
    grouped by their parameters and each group goes through
    :func:`swimoc.solvers.spectral_sine.sinusoid_orbits` (one numpy batch, the tail
    in closed form; the same numbers to round-off as one
    :func:`~swimoc.solvers.periodic_orbit` per point).  Returns None
    for other definitions.

    Parameters
    ----------
    defn : SweepDefinition
    arrays : dict
        Per-point parameter arrays of the chunk (``rho``, ``eps``, ``rf_over_L``,
        ``amplitude``, ``offset``, ``phase``).
    model_of : callable
        ``model_of(point) -> ExternalSwimmer`` (the evaluator's model cache).

    Returns
    -------
    dict
        ``values`` (name -> list of float), ``status`` (evaluator -> list of
        status names) and ``message`` (list of str).
    """
    if not batches_sinusoids(defn):
        return None
    from swimoc.solvers.spectral_sine import sinusoid_orbits
    from swimoc.validity import indicator_grid
    from swimoc.validity_batch import estimate_flags

    n = arrays["amplitude"].size
    vals = {k: np.full(n, np.nan) for k in ("dQ_x", "dQ_y", "dphi", "torque_max", "residual", "max_deflection",
                                            "validity_flags")}
    orbit_status = ["ok"] * n
    msgs = [""] * n
    keys = list(zip(arrays["rho"].tolist(), arrays["eps"].tolist(), arrays["rf_over_L"].tolist()))
    groups: dict = {}
    for i, k in enumerate(keys):
        groups.setdefault(k, []).append(i)
    phase = arrays.get("phase", np.zeros(n))
    offset = arrays.get("offset", np.zeros(n))
    for (rho, eps, rf), idx in groups.items():
        model = model_of({"rho": rho, "eps": eps, "rf_over_L": rf})
        a_g, o_g, p_g = (np.asarray(v, dtype=float)[idx] for v in (arrays["amplitude"], offset, phase))
        # the external swimmer takes any sinusoid (no gait check): the tail in closed form (one harmonic)
        b = sinusoid_orbits(model, a_g, o_g, p_g, n_time=defn.resolution.n_time, deflection_x=indicator_grid())
        sel = np.asarray(idx)
        vals["dQ_x"][sel], vals["dQ_y"][sel] = b.dQ[:, 0], b.dQ[:, 1]
        vals["dphi"][sel], vals["torque_max"][sel], vals["residual"][sel] = b.dphi, b.torque_max, b.residual
        vals["max_deflection"][sel] = b.max_deflection
        ok_g = b.success
        # as the point-by-point evaluator: flags(estimate(Indicators(eps, rho, max_deflection, ...))), vectorised
        vals["validity_flags"][sel] = estimate_flags(eps, rho, np.where(ok_g, b.max_deflection, np.nan),
                                                     swimmer="external", model="linear")
        for j in np.flatnonzero(~ok_g).tolist():
            i = idx[j]
            orbit_status[i] = "not_converged"
            msgs[i] = (f"orbit: not converged: error estimate {b.error_estimate[j]:.3g} relative (tolerance "
                       f"1e-06) at n_time={int(b.n_time[j])}; raise [resolution].n_time")
            for k in vals:
                if k != "validity_flags":
                    vals[k][i] = np.nan
    out = {"values": {k: [None if not math.isfinite(x) else x for x in v.tolist()] for k, v in vals.items()},
           "status": {"orbit": orbit_status}, "message": msgs}  # (None: missing, as the point-by-point chunks)
    if "first_order" in defn.evaluators:
        from swimoc.theory.external import C

        from swimoc.atlas.point import make_params

        c = np.empty(n)
        for rho, rf in set(zip(arrays["rho"].tolist(), arrays["rf_over_L"].tolist())):
            s = (arrays["rho"] == rho) & (arrays["rf_over_L"] == rf)
            c[s] = C(make_params({"rho": rho, "eps": 1.0, "rf_over_L": rf}))
        dq = external_sinusoid_fo(1.0, arrays["eps"] * c, arrays["amplitude"], offset)
        out["values"].update({"dQ_x_fo": dq[0].tolist(), "dQ_y_fo": dq[1].tolist(), "dphi_fo": [0.0] * n})
        out["status"]["first_order"] = ["ok"] * n
    return out
