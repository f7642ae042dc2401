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
from bisect import bisect_left, bisect_right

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


def _lists(swimmer: str, key: str, floor: float) -> list:
    """:func:`_logs` as (nested) Python lists: scalar reads without numpy scalar overhead."""
    k = ("list", swimmer, key, floor)
    if k not in _LOGS:
        _LOGS[k] = _logs(swimmer, key, floor).tolist()
    return _LOGS[k]


def _cell(x: list, xq: float) -> tuple[int, float]:
    """:func:`_interp` on a Python list (``bisect_left`` is ``np.searchsorted``: the same cell and weight)."""
    xq = min(max(xq, x[0]), x[-1])
    i = min(max(bisect_left(x, xq) - 1, 0), len(x) - 2)
    return i, (xq - x[i]) / (x[i + 1] - x[i])


def _np_interp(xq: float, xp: list, fp: list) -> float:
    """``np.interp(xq, xp, fp, left=nan, right=nan)`` of one point, the same floating-point operations."""
    if xq != xq or xq > xp[-1] or xq < xp[0]:
        return math.nan
    if xq == xp[-1]:
        return fp[-1]
    j = bisect_right(xp, xq) - 1
    if xp[j] == xq:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    v = slope * (xq - xp[j]) + fp[j]
    if v != v:
        v = slope * (xq - xp[j + 1]) + fp[j + 1]
        if v != v and fp[j] == fp[j + 1]:
            v = fp[j]
    return v


_EPS_CELLS: dict = {}


def _map_error(swimmer: str, eps: float, deflection: float) -> float:
    """:func:`linear_model_error_from_deflection` for validated ``eps > 0``, ``deflection > 0`` (dQ), fast.

    The same floating-point operations on Python floats, with what depends on
    ``eps`` alone (its cell and the deflection column) cached per (swimmer, eps):
    :func:`map_warning` reads the map once per result.  ``tests/test_validity.py``
    checks it equals the public function.
    """
    key = (swimmer, eps)
    hit = _EPS_CELLS.get(key)
    if hit is None:
        le = _lists(swimmer, "eps", 0.0)
        i, wi = _cell(le, math.log(eps))
        ld = _lists(swimmer, "deflection", 1e-300)
        col = [(1 - wi) * row[i] + wi * row[i + 1] for row in ld]
        z = _lists(swimmer, "dQ", 1e-12)
        e0 = float(_table(swimmer)["eps"][0])
        hit = (i, wi, col, [(row[i], row[i + 1]) for row in z], (eps / e0) ** 2 if eps < e0 else None)
        if len(_EPS_CELLS) >= 256:
            _EPS_CELLS.clear()
        _EPS_CELLS[key] = hit
    i, wi, col, zi, small = hit
    la = _lists(swimmer, "amplitude", 0.0)
    ldf = math.log(deflection)
    la_eq = _np_interp(ldf, col, la)
    if not math.isfinite(la_eq):
        k = 0 if ldf < col[0] else -1
        la_eq = la[k] + ldf - col[k]
    # linear_model_error(swimmer, eps, exp(la_eq)): its cell in amplitude, bilinear in the logs
    try:
        amplitude = math.exp(la_eq)
    except OverflowError:
        amplitude = math.inf
    if not 0.0 < amplitude < math.inf:  # the public function's error (amplitude zero or not finite)
        return linear_model_error_from_deflection(swimmer, eps, deflection)
    j, wj = _cell(la, math.log(amplitude))
    (z00, z01), (z10, z11) = zi[j], zi[j + 1]
    v = (1 - wi) * (1 - wj) * z00 + wi * (1 - wj) * z01 + (1 - wi) * wj * z10 + wi * wj * z11
    out = float(np.exp(v))
    if small is not None:
        out *= small
    return out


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
    err = _map_error(ind.swimmer, float(ind.eps), float(ind.max_deflection))  # (the same arithmetic, cached per eps)
    if not err > VALIDITY_THRESHOLD:
        return None
    from swimoc.registry import swimmer as swimmer_family

    offset = _table(ind.swimmer)["offset"]
    ref = f"{swimmer_family(ind.swimmer).angle} = {f'{offset:g} + ' if offset else ''}A sin 2 pi t"
    return (f"validity map (nonlinear tail, issue #12): the linear model's dQ is off by about {100 * err:.0f} % at "
            f"eps = {ind.eps:g} with tail deflection {ind.max_deflection:.3g} L (read for the reference gait {ref}; "
            "swimoc simulate --model nonlinear computes it)")
