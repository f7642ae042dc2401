"""The angle formulation's own checks of the joint-torque bound (a path constraint on a computed torque).

* :func:`switch_torque_peak`: the re-simulated joint torque right after every switch of the rate (the
  shooting samples each piece after its start; the torque jumps at the start itself);
* :func:`back_off`: where the re-simulated torque still exceeds the bound between the collocation points,
  the NLP's torque rows are backed off by that excess and the same NLP re-solved from the solution and its
  multipliers (:meth:`swimoc.ocp.phase_nlp.PhaseNLP.solve` with ``warm``), so that the gait holds the
  bound; each step is a row of the convergence table.
"""

from __future__ import annotations

import numpy as np

from swimoc.ocp.records import ConvergenceRow
from swimoc.ocp.shooting import SAMPLES_PER_PIECE, merge_pieces

__all__ = ["switch_torque_peak", "back_off", "MAX_BACKOFFS", "BACKOFF_MARGIN"]

#: Re-solves with the NLP's torque rows backed off by the re-simulated excess (at most).
MAX_BACKOFFS = 2
#: ... and the extra margin of each back-off (relative).
BACKOFF_MARGIN = 2e-4
#: Relative excess held as a success (the issue's 1e-3) and the largest one backed off.
BOUND_RTOL, MAX_EXCESS = 1e-3, 0.05


def switch_torque_peak(sh, orb, u) -> float:
    """Peak ``|tau~|`` right after every switch of a shooting orbit's piecewise-constant rate.

    Parameters
    ----------
    sh : Shooting
        The angle-formulation shooter that produced ``orb``.
    orb : ShootingOrbit
    u : dict
        The candidate's ``PhaseNLP.unscaled`` read-out (edges, controls).
    """
    e, v = merge_pieces(u["edges"], u["controls"])
    names = sh.form.names
    X = np.array([[orb.samples[n][k * SAMPLES_PER_PIECE] for n in names] for k in range(v.size)]) / sh.S
    tau = np.array(sh.tau_of.map(v.size)(X.T, (v / sh.c_scale)[None, :])).ravel()
    return float(np.max(np.abs(tau)))


def back_off(problem, best, val, scale, min_thrust, table, cands, *, candidate, validate, log):
    """Back the NLP's torque rows off by the re-simulated excess until the gait holds the bound.

    Parameters
    ----------
    problem : GaitOCP
    best : Candidate
        The solved candidate (its ``nlp`` holds the multipliers of ``best.w``).
    val : Validation
        Its re-simulation.
    scale, min_thrust : float
        As for :meth:`PhaseNLP.solve`.
    table, cands : list
        The convergence table and the candidates (appended to).
    candidate : callable
        ``candidate(nlp, raw, start, level, order, scale) -> Candidate``.
    validate : callable
        ``validate(candidate) -> Validation``.
    log : callable
        Progress messages.

    Returns
    -------
    (Candidate, Validation, float)
        The final candidate, its validation and the factor of the bound its torque rows were held to.
    """
    from swimoc.ocp.phase_starts import PhaseStart

    factor = 1.0
    for _ in range(MAX_BACKOFFS):
        if not np.isfinite(val.objective) or val.bound_excess <= BOUND_RTOL or val.bound_excess > MAX_EXCESS:
            break
        factor = factor / (1.0 + val.bound_excess) * (1.0 - BACKOFF_MARGIN)
        raw = best.nlp.solve(best.w, scale, min_thrust, 0.0, torque_factor=factor, warm=True)
        cb = candidate(best.nlp, raw, PhaseStart(best.start, np.zeros(1), np.zeros(1), best.description),
                       "backed_off", best.order, scale)
        cands.append(cb)
        log(f"torque rows backed off to {factor:.5f} x the bound: {cb.return_status}, objective "
            f"{cb.objective:.6g}, {cb.iterations} it")
        if not cb.success:
            break
        table.append(ConvergenceRow(f"NLP torque rows at {factor:.5f} x bound", problem.nodes,
                                    best.nlp.layout.per_phase, best.nlp.layout.K, cb.objective, cb.iterations))
        best = cb
        val = validate(best)
        log(f"re-simulation: {val.objective:.6g} (error {val.objective_error:.2e}), torque excess "
            f"{val.bound_excess:.2e}")
    return best, val, factor
