"""How wrong is the paper's linear model?  Its relative error against the nonlinear tail.

Two ways:

:func:`linear_model_error`
    instant: interpolates the validity maps of ``problems/nonlinear_validity.py``
    (results/nonlinear/validity_*; tabulated in :mod:`.validity_table`) for the
    reference gait families: the external sinusoid ``phi = A sin 2 pi t``
    (rho = 0.15) and the internal offset gait ``alpha = 0.3 + A sin 2 pi t``
    (rho = 0.2).  For other gaits and cargo sizes it is an indication only
    (use :func:`~swimoc.physics.nonlinear.compare.compare_models`).
:func:`swimoc.physics.nonlinear.compare.compare_models`
    computes it for any gait and parameters: one linear and one nonlinear
    orbit at a small resolution (about 1 s).

Both return ``|linear - nonlinear| / |nonlinear|`` of dQ (or dphi).  The
relative error does *not* vanish as the amplitude A -> 0 at fixed eps: the
linear longitudinal balance drops the O(A^2) drag term (gamma-1) y_t y_x
(:mod:`.limits`); it grows like eps^2 at small eps for time-symmetric gaits
(like eps for the lateral displacement of gaits without time symmetry).
"""

from __future__ import annotations

import math

import numpy as np

from swimoc.params import finite_float

__all__ = ["linear_model_error", "linear_model_error_from_deflection", "map_warning", "VALIDITY_THRESHOLD"]

#: Relative error past which the linear model's results should carry a warning.
VALIDITY_THRESHOLD = 0.10


def _table(swimmer: str) -> dict:
    from swimoc.physics.nonlinear.validity_table import TABLES

    if swimmer not in TABLES:
        raise ValueError(f"swimmer must be one of {tuple(TABLES)}, got {swimmer!r}")
    return TABLES[swimmer]


def _interp(x: np.ndarray, xq: float) -> tuple[int, float]:
    """Cell index and weight of ``xq`` in the increasing grid ``x`` (clamped)."""
    xq = min(max(xq, float(x[0])), float(x[-1]))
    i = min(max(int(np.searchsorted(x, xq)) - 1, 0), x.size - 2)
    return i, (xq - x[i]) / (x[i + 1] - x[i])


_LOGS: dict = {}


def _logs(swimmer: str, key: str, floor: float) -> np.ndarray:
    """``log(max(table[key], floor))`` of a validity table, computed once per (swimmer, key)."""
    k = (swimmer, key, floor)
    if k not in _LOGS:
        v = np.log(np.maximum(np.asarray(_table(swimmer)[key], dtype=float), floor))
        v.setflags(write=False)
        _LOGS[k] = v
    return _LOGS[k]


def linear_model_error(swimmer: str, eps: float, amplitude: float, quantity: str = "dQ") -> float:
    """Relative error of the linear model's per-cycle ``quantity`` from the validity map.

    Parameters
    ----------
    swimmer : {'external', 'internal'}
    eps : float
        Machin number (> 0).
    amplitude : float
        Gait amplitude A [rad] of the reference family (sinusoid; internal: about offset 0.3).
    quantity : {'dQ', 'dphi'}
        'dphi' for the internal swimmer only.

    Returns
    -------
    float
        ``|lin - nl| / |nl|``, bilinear in (log eps, log A) of the log of the map.  Outside the
        map: for eps below it scaled by ``(eps / eps_min)^2`` (the measured small-eps law);
        for amplitudes below it the value at the smallest amplitude (the A -> 0 limit is
        reached there); above the map (eps or A) the edge value, a *lower* estimate since the
        error grows with both.  NaN where the map has no value (a solve failed).
    """
    eps = finite_float("eps", eps)
    amplitude = abs(finite_float("amplitude", amplitude))
    if eps <= 0:
        raise ValueError(f"eps must be > 0, got {eps!r}")
    if amplitude == 0:
        raise ValueError("amplitude must be nonzero (the relative error of a zero displacement is undefined)")
    t = _table(swimmer)
    if quantity not in t:
        raise ValueError(f"quantity must be one of {tuple(k for k in ('dQ', 'dphi') if k in t)} for the "
                         f"{swimmer} swimmer, got {quantity!r}")
    le, la = _logs(swimmer, "eps", 0.0), _logs(swimmer, "amplitude", 0.0)
    z = _logs(swimmer, quantity, 1e-12)  # rows: amplitude, columns: eps
    i, wi = _interp(le, math.log(eps))
    j, wj = _interp(la, math.log(amplitude))
    v = ((1 - wi) * (1 - wj) * z[j, i] + wi * (1 - wj) * z[j, i + 1] + (1 - wi) * wj * z[j + 1, i]
         + wi * wj * z[j + 1, i + 1])
    out = float(np.exp(v))
    if eps < t["eps"][0]:
        out *= (eps / t["eps"][0]) ** 2
    return out


def linear_model_error_from_deflection(swimmer: str, eps: float, deflection: float, quantity: str = "dQ") -> float:
    """:func:`linear_model_error` at the reference-family amplitude with the same linear tail deflection.

    For results of any gait the validity map is read at the amplitude A of the
    reference gait (external sinusoid, internal offset gait) whose *linear* max
    tail deflection (tail lengths) at this eps equals ``deflection``: an
    indication, not a computation (:func:`swimoc.physics.nonlinear.compare.compare_models` computes it).
    """
    eps = finite_float("eps", eps)
    deflection = finite_float("deflection", deflection)
    if eps <= 0:
        raise ValueError(f"eps must be > 0, got {eps!r}")
    if deflection <= 0:
        raise ValueError(f"deflection must be > 0, got {deflection!r}")
    t = _table(swimmer)
    le, la = _logs(swimmer, "eps", 0.0), _logs(swimmer, "amplitude", 0.0)
    ld = _logs(swimmer, "deflection", 1e-300)  # rows: amplitude
    i, wi = _interp(le, math.log(eps))
    col = (1 - wi) * ld[:, i] + wi * ld[:, i + 1]  # log deflection against log A at this eps (increasing)
    la_eq = float(np.interp(math.log(deflection), col, la, left=np.nan, right=np.nan))
    if not math.isfinite(la_eq):  # outside the tabulated deflections: deflection ~ A (linear model)
        k = 0 if math.log(deflection) < col[0] else -1
        la_eq = la[k] + math.log(deflection) - col[k]
    return linear_model_error(swimmer, eps, math.exp(la_eq), quantity)


def map_warning(ind) -> str | None:
    """A warning sentence if the validity map puts the linear model's error past :data:`VALIDITY_THRESHOLD`.

    ``ind`` is a :class:`swimoc.validity.Indicators` of a *linear*-model result
    (``swimmer``, ``eps``, ``max_deflection`` used); None when within the
    threshold, for other models, or when the indicators lack the deflection.
    """
    if getattr(ind, "model", None) not in (None, "linear") or ind.swimmer not in ("external", "internal"):
        return None
    if ind.max_deflection is None or not ind.max_deflection > 0:
        return None
    err = linear_model_error_from_deflection(ind.swimmer, ind.eps, ind.max_deflection)
    if not err > VALIDITY_THRESHOLD:
        return None
    from swimoc.registry import swimmer as swimmer_family

    offset = _table(ind.swimmer)["offset"]
    ref = f"{swimmer_family(ind.swimmer).angle} = {f'{offset:g} + ' if offset else ''}A sin 2 pi t"
    return (f"validity map (nonlinear tail, issue #12): the linear model's dQ is off by about {100 * err:.0f} % at "
            f"eps = {ind.eps:g} with tail deflection {ind.max_deflection:.3g} L (read for the reference gait {ref}; "
            "swimoc simulate --model nonlinear computes it)")
