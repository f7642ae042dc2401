"""Linear vs nonlinear orbit of any gait: the linear model's error computed, not read from the validity map.

Kept apart from :mod:`swimoc.physics.nonlinear.validity` (which only reads tables, and is read by
:mod:`swimoc.validity` for every orbit's warnings) because it runs the orbit
solvers: this way ``swimoc.validity -> nonlinear.validity`` does not lead back
to :mod:`swimoc.solvers.orbit`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["compare_models"]


def compare_models(swimmer: str, params, gait, drive: str = "angle", modes: int = 8,
                   intervals: int = 24) -> dict[str, float]:
    """Linear vs nonlinear orbit of any gait: relative differences of dQ and dphi (a ~1 s computation).

    Returns ``{'rel_dQ', 'rel_dphi', 'dQ_linear', 'dQ_nonlinear', 'dphi_linear', 'dphi_nonlinear',
    'error_estimate'}`` (``rel_dphi`` NaN when the nonlinear dphi is ~ 0); ``error_estimate`` is the
    nonlinear orbit's own (relative, two resolutions).
    """
    from swimoc.physics.nonlinear.orbit import nonlinear_orbit
    from swimoc.registry import make_model
    from swimoc.solvers.orbit import periodic_orbit

    lin = periodic_orbit(make_model(swimmer, params, drive, modes), gait)
    nl = nonlinear_orbit(make_model(swimmer, params, drive, modes, model="nonlinear"), gait, intervals=intervals)
    dq_nl = float(np.linalg.norm(nl.dQ))
    rel_dq = float(np.linalg.norm(lin.dQ - nl.dQ) / dq_nl) if dq_nl > 0 else float("nan")
    rel_dphi = abs(lin.dphi - nl.dphi) / abs(nl.dphi) if abs(nl.dphi) > 1e-12 * max(dq_nl, 1e-300) else float("nan")
    return {"rel_dQ": rel_dq, "rel_dphi": float(rel_dphi), "dQ_linear": [float(v) for v in lin.dQ],
            "dQ_nonlinear": [float(v) for v in nl.dQ], "dphi_linear": float(lin.dphi),
            "dphi_nonlinear": float(nl.dphi), "error_estimate": float(nl.convergence["error_estimate"])}
