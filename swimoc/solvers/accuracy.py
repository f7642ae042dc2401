"""Tolerances, error estimates and the adaptive-resolution verdict shared by the orbit solvers.

Every orbit carries an embedded estimate of its time-discretisation error on
the per-cycle quantities dQ and dphi (``OrbitResult.error_estimate``).  It is
held to a relative tolerance (default :data:`DEFAULT_RTOL`) against the size of
the net motion ``max(|dQ|, |dphi|)``, plus a round-off floor: a net
displacement is the small mean of a much larger oscillating velocity, so it
cannot be resolved below about :data:`ROUNDOFF` times the peak velocity.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DEFAULT_RTOL", "ROUNDOFF", "verdict", "next_pow2", "needed_by_order", "not_converged_message"]

#: Default relative tolerance on dQ and dphi.
DEFAULT_RTOL = 1e-6
#: Round-off floor, relative to the peak cargo velocity (and peak angular rate).
ROUNDOFF = 1e-12


def check_rtol(rtol: float) -> float:
    """Return ``rtol`` as a float if it lies in (0, 0.1], else raise ValueError naming it."""
    try:
        v = float(rtol)
    except (TypeError, ValueError):
        raise ValueError(f"rtol must be a number, got {rtol!r}") from None
    if not (0.0 < v <= 0.1):
        raise ValueError(f"rtol must be in (0, 0.1], got {rtol!r}")
    return v


def verdict(e_dq: float, e_dphi: float, dq: np.ndarray, dphi: float, floor: float, rtol: float) -> tuple[bool, float]:
    """``(converged, relative)`` for absolute estimates ``e_dq``, ``e_dphi`` of one orbit.

    Converged when ``max(e_dq, e_dphi) <= rtol * max(|dQ|, |dphi|) + floor``;
    ``relative`` is ``max(e_dq, e_dphi) / max(|dQ|, |dphi|)`` (inf for zero motion with a nonzero error).
    """
    e = max(float(e_dq), float(e_dphi))
    dq = np.asarray(dq, dtype=float).ravel()
    scale = max(math.sqrt(float(dq @ dq)), abs(float(dphi)))
    if not math.isfinite(e):
        return False, math.inf
    rel = e / scale if scale > 0 else (0.0 if e == 0 else math.inf)
    return bool(e <= rtol * scale + floor), rel


def next_pow2(n: float) -> int:
    """Smallest power of two >= n (and >= 1)."""
    return 1 << max(0, math.ceil(math.log2(max(float(n), 1.0))))


def needed_by_order(res: int, rel: float, rtol: float, order: float) -> int | None:
    """Resolution at which an error ``rel`` at resolution ``res`` decaying with ``order`` meets ``rtol``."""
    if not (math.isfinite(rel) and rel > 0 and order > 0):
        return None
    f = (rel / rtol) ** (1.0 / order)
    if not math.isfinite(f) or f > 1e12:
        return None
    return int(math.ceil(res * max(f, 1.0)))


def not_converged_message(name: str, reached: int, rel: float, rtol: float, needed: int | None, why: str) -> str:
    """The message of a ``not_converged`` result: the resolution reached and the one needed."""
    need = f"needs {name} >= {needed} ({why})" if needed else f"needs a finer {name} than can be estimated"
    return (f"not converged: error estimate {rel:.3g} relative (tolerance {rtol:g}) at {name}={reached}; "
            f"{need}")
