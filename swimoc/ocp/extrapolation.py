"""The limit of a doubling sequence, estimated from its measured rate (Richardson-type extrapolation).

The continuation over the pieces (:mod:`swimoc.ocp.continuation`) produces the exact objective ``J_k`` of
the optimum with ``P_k = 2^k P_0`` pieces.  When the successive differences ``d_k = J_k - J_{k-1}`` shrink
geometrically, ``d_{k+1} = r d_k`` with ``0 < r < 1`` (an algebraic rate ``O(P^-p)`` gives ``r = 2^-p``),
the remaining gain of the last level is the geometric tail ``d_n r / (1 - r)``.  The ratio ``r`` is
*measured* from the last two differences, never assumed; where three differences are known the two
measured ratios are compared, and the estimate is flagged ``asymptotic=False`` when they disagree by more
than a factor of two (the sequence is not yet in its asymptotic regime, and the estimate is only
indicative), ``asymptotic=None`` when only one ratio is known (unconfirmed).

The estimate is reported beside the last level's value, never in place of it: the last level is a gait
that was solved and re-simulated, the limit is not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["LimitEstimate", "doubling_limit", "RATIO_AGREEMENT"]

#: Two measured ratios agree (the sequence is taken to be asymptotic) when within this factor of each other.
RATIO_AGREEMENT = 2.0


@dataclass(frozen=True)
class LimitEstimate:
    """The extrapolated limit of a doubling sequence.

    Attributes
    ----------
    limit : float
        ``J_n + d_n r / (1 - r)``.
    error : float
        ``|d_n r / (1 - r)|``: the estimated distance of the last level ``J_n`` from the limit (and the size
        of the extrapolation, hence its uncertainty's scale).
    ratio : float
        The measured ratio ``r = d_n / d_{n-1}``.
    order : float
        The measured algebraic order ``p = -log2 r``.
    ratios : tuple of float
        Every measured ratio ``d_k / d_{k-1}``, oldest first.
    asymptotic : bool or None
        The last two measured ratios agree within :data:`RATIO_AGREEMENT` (True) or not (False); None when
        only one ratio is known (three levels: nothing confirms the rate).
    levels : tuple of int
        The resolutions (e.g. pieces) of the values used.
    """

    limit: float
    error: float
    ratio: float
    order: float
    ratios: tuple
    asymptotic: bool | None
    levels: tuple

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"limit": float(self.limit), "error": float(self.error), "ratio": float(self.ratio),
                "order": float(self.order), "ratios": [float(r) for r in self.ratios],
                "asymptotic": None if self.asymptotic is None else bool(self.asymptotic),
                "levels": [int(v) for v in self.levels]}

    def phrase(self) -> str:
        """One clause for a warning or a report."""
        return (f"extrapolated limit {self.limit:.5g} +- {self.error:.2g} (differences shrinking by a measured "
                f"{self.ratio:.2f} per doubling, order {self.order:.2f}"
                + {True: "", False: "; the measured ratios disagree, so only indicative",
                   None: "; one measured ratio, unconfirmed"}[self.asymptotic] + ")")


def doubling_limit(levels, values) -> LimitEstimate | None:
    """The limit of ``values`` on a sequence of ``levels`` that doubles from one entry to the next.

    Parameters
    ----------
    levels : sequence of int
        Resolutions, each twice the previous one.
    values : sequence of float
        The quantity at each resolution.

    Returns
    -------
    LimitEstimate or None
        None when there are fewer than three values, when the last two differences do not share a sign or do
        not shrink (no measured contraction, so no estimate), or when the last difference is zero (converged:
        the limit is the last value, error 0).

    Raises
    ------
    ValueError
        If ``levels`` and ``values`` differ in length, a level does not double the previous one, or a value
        is not finite.
    """
    lv = [int(v) for v in levels]
    J = np.asarray(values, float)
    if len(lv) != J.size:
        raise ValueError(f"levels and values must have the same length, got {len(lv)} and {J.size}")
    if any(b != 2 * a for a, b in zip(lv[:-1], lv[1:])):
        raise ValueError(f"levels must double from one entry to the next, got {lv}")
    if not np.all(np.isfinite(J)):
        raise ValueError("values must be finite")
    if J.size < 3:
        return None
    d = np.diff(J)
    if d[-1] == 0.0:
        return LimitEstimate(float(J[-1]), 0.0, 0.0, math.inf, (0.0,), True, tuple(lv[-3:]))
    ratios = tuple(float(b / a) for a, b in zip(d[:-1], d[1:]) if a != 0.0)
    if d[-2] == 0.0:
        return None
    r = float(d[-1] / d[-2])
    if not 0.0 < r < 1.0:
        return None
    tail = float(d[-1] * r / (1.0 - r))
    asym = None
    if len(ratios) >= 2:
        a, b = ratios[-2], ratios[-1]
        asym = bool(a > 0 and b > 0 and max(a, b) <= RATIO_AGREEMENT * min(a, b))
    return LimitEstimate(float(J[-1] + tail), abs(tail), r, -math.log2(r), ratios, asym, tuple(lv[-3:]))
