"""Validity flags of many results at once (the atlases' ``validity_flags`` variable, vectorised).

:func:`estimate_flags` returns, for arrays of ``eps``, ``rho`` and
``max_deflection``, the same bitmask as ``flags(estimate(Indicators(...)))``
point by point (:mod:`swimoc.validity`): the thresholds of
:func:`~swimoc.validity.linear_model_estimate` compared on whole arrays and
the validity map of the nonlinear tail
(:func:`swimoc.physics.nonlinear.validity.linear_model_error_from_deflection`)
read once per Machin number for all the deflections of that ``eps``.  With
another estimator plugged in (:func:`~swimoc.validity.use_estimator`) it
falls back to the point-by-point evaluation, so the result never differs
from it.  ``tests/test_validity.py`` checks both agree over a grid that
crosses every threshold.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["estimate_flags", "map_errors"]


def map_errors(swimmer: str, eps: float, deflection: np.ndarray) -> np.ndarray:
    """:func:`~swimoc.physics.nonlinear.validity.linear_model_error_from_deflection` for many deflections.

    Parameters
    ----------
    swimmer : {'external', 'internal'}
    eps : float
        One Machin number (> 0).
    deflection : array
        Linear max tail deflections (tail lengths), all > 0.

    Returns
    -------
    ndarray
        The map's relative error of dQ per deflection (NaN where the map has none),
        the same arithmetic as the scalar function, element by element.
    """
    from swimoc.physics.nonlinear.validity import _interp, _logs, _table

    eps = float(eps)
    if not (math.isfinite(eps) and eps > 0):
        raise ValueError(f"eps must be > 0, got {eps!r}")
    d = np.asarray(deflection, dtype=float)
    if not np.all(d > 0):
        raise ValueError("deflection must be > 0")
    t = _table(swimmer)
    le, la = _logs(swimmer, "eps", 0.0), _logs(swimmer, "amplitude", 0.0)
    ld = _logs(swimmer, "deflection", 1e-300)
    i, wi = _interp(le, math.log(eps))
    col = (1 - wi) * ld[:, i] + wi * ld[:, i + 1]
    lnd = np.log(d)
    la_eq = np.interp(lnd, col, la, left=np.nan, right=np.nan)
    out_of_table = ~np.isfinite(la_eq)
    if np.any(out_of_table):  # deflection ~ A outside the tabulated deflections (as the scalar function)
        k = np.where(lnd < col[0], 0, la.size - 1)
        la_eq = np.where(out_of_table, la[k] + lnd - col[k], la_eq)
    xq = np.clip(np.log(np.abs(np.exp(la_eq))), la[0], la[-1])  # linear_model_error's log(|amplitude|)
    j = np.clip(np.searchsorted(la, xq) - 1, 0, la.size - 2)
    wj = (xq - la[j]) / (la[j + 1] - la[j])
    z = _logs(swimmer, "dQ", 1e-12)  # rows: amplitude, columns: eps
    v = ((1 - wi) * (1 - wj) * z[j, i] + wi * (1 - wj) * z[j, i + 1] + (1 - wi) * wj * z[j + 1, i]
         + wi * wj * z[j + 1, i + 1])
    out = np.exp(v)
    if eps < t["eps"][0]:
        out = out * (eps / t["eps"][0]) ** 2
    return out


def _pointwise(eps, rho, defl, swimmer, model) -> np.ndarray:
    from swimoc.validity import Indicators, estimate, flags

    return np.array([flags(estimate(Indicators(eps=e, rho=r, max_deflection=None if not math.isfinite(d) else d,
                                               swimmer=swimmer, model=model)))
                     for e, r, d in zip(eps.tolist(), rho.tolist(), defl.tolist())], dtype=np.int64)


def estimate_flags(eps, rho, max_deflection=None, *, swimmer: str | None = None,
                   model: str | None = "linear") -> np.ndarray:
    """``flags(estimate(Indicators(eps, rho, max_deflection, swimmer=..., model=...)))`` per point, vectorised.

    Parameters
    ----------
    eps, rho : array_like
        Parameters of each point (broadcast together with ``max_deflection``).
    max_deflection : array_like or None
        Max tail deflection of each point; NaN (or None for all) where not computed.
    swimmer, model : str or None
        As the :class:`~swimoc.validity.Indicators` fields (shared by all points).

    Returns
    -------
    ndarray of int64
        The :data:`~swimoc.validity.FLAG_BITS` bitmask of each point.
    """
    from swimoc import validity as v
    from swimoc.physics.nonlinear.validity import VALIDITY_THRESHOLD

    dflt = np.nan if max_deflection is None else max_deflection
    eps, rho, defl = (np.asarray(a, dtype=float) for a in np.broadcast_arrays(eps, rho, dflt))
    shape = eps.shape
    eps, rho, defl = eps.ravel(), rho.ravel(), defl.ravel()
    if v._ESTIMATOR[0] is not v.linear_model_estimate:  # a plugged-in estimator: its own answer, point by point
        return _pointwise(eps, rho, defl, swimmer, model).reshape(shape)
    T, B = v.THRESHOLDS, v.FLAG_BITS
    out = np.zeros(eps.shape, dtype=np.int64)
    linear = model in (None, "linear")
    if linear:
        with np.errstate(invalid="ignore"):
            severe = defl > T["deflection_severe"]
            out |= np.where(severe, B["deflection_severe"], np.where(defl > T["deflection_warn"], B["deflection"], 0))
        out |= np.where(eps > T["eps_sign"], B["eps_sign"], np.where(
            eps > T["eps_strong"], B["eps_strong"], np.where(eps > T["eps_warn"], B["eps"], 0)))
        if swimmer in ("external", "internal"):
            with np.errstate(invalid="ignore"):
                has = defl > 0
            for e in np.unique(eps[has]).tolist():
                sel = np.flatnonzero(has & (eps == e))
                with np.errstate(invalid="ignore"):
                    out[sel] |= np.where(map_errors(swimmer, e, defl[sel]) > VALIDITY_THRESHOLD, B["validity_map"], 0)
    out |= np.where(rho > T["rho_warn"], B["rho"], 0)
    return out.reshape(shape)
