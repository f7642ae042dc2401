"""Resuming an IPOPT solve that stopped at its iteration cap, from its last iterate.

A warm-started refinement (a finer mesh, more pieces) starts next to its optimum and most often stops at the
iteration cap nearly converged; one more run from its last iterate and multipliers finishes it.  A run that
stopped far from feasibility is diverging and is not resumed.  Every refinement step of the phase
transcription goes through :func:`resumed`: the fine level of the search, the continuation over the pieces
(:mod:`swimoc.ocp.continuation`) and the mesh refinements.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

__all__ = ["RESUMED_STATUSES", "RESUME_MAX_VIOLATION", "resumed"]

#: IPOPT statuses after which a solve is resumed once from its last iterate and multipliers (warm): a
#: refinement that stops at the iteration cap is most often nearly converged (measured: the optimal-gain
#: atlas point eps = 0.1, tau_max = 4 stopped at 314 iterations at 0.03054 and converges when resumed; without
#: it the backup start won with 0.0162, half the optimum).
RESUMED_STATUSES = ("Maximum_Iterations_Exceeded",)
#: ... if its last iterate is nearly feasible (scaled rows; the atlas point above: 2e-4): a diverging run
#: (e.g. the nonlinear eps = 10 thrust's two-stroke fine NLPs) is not resumed.
RESUME_MAX_VIOLATION = 1e-2


def resumed(nlp, raw, scale: float, min_thrust: float, tie_break: float):
    """``raw``, or, if it stopped with a status in :data:`RESUMED_STATUSES` at a nearly feasible iterate
    (max violation <= :data:`RESUME_MAX_VIOLATION`), the solve of ``nlp`` resumed warm from that iterate (one
    more run of at most ``max_iter``; the iterations and wall time of both runs counted in the result).

    Parameters
    ----------
    nlp : PhaseNLP
        The NLP ``raw`` solved (its ``solve(w, scale, min_thrust, tie_break, warm=True)`` re-uses the
        multipliers it kept for ``raw.w``).
    raw : RawSolution
    scale, min_thrust, tie_break : float
        The objective scale, thrust floor and tie-break weight of the run being resumed.
    """
    if (raw.return_status not in RESUMED_STATUSES or not np.all(np.isfinite(raw.w))
            or not raw.max_violation <= RESUME_MAX_VIOLATION):
        return raw
    more = nlp.solve(raw.w, scale, min_thrust, tie_break, warm=True)
    return replace(more, iterations=raw.iterations + more.iterations, wall_s=raw.wall_s + more.wall_s)
