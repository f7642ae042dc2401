"""Screening of the phase transcription's starts (step 1 of :mod:`swimoc.ocp.search`).

Every start of :func:`swimoc.ocp.phase_starts.phase_start_names` is solved
cheaply (``screen_modes`` tail modes, ``screen_per_phase`` intervals per
phase) with at most ``screen_max_iter`` IPOPT iterations.  A start that
reaches the cap is stopped and listed with status :data:`SCREEN_CAP_STATUS`
(never silently dropped).  Once every start has run, a stopped start is
solved again without the cap, from the same initial guess, only if it may
still compete (:func:`_to_resume`): IPOPT then takes the uncapped run's
path, so the cap never changes a start's result, it only drops starts that
cannot win.  The decision uses iteration counts and objective values only,
so it does not depend on timing, thread count or the order in which starts
are listed.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from swimoc.ocp.phase_starts import (guess_from_samples, orbit_of_pattern, phase_start_names, sine_start,
                                     stroke_pattern, with_quadratures)

__all__ = ["screen_starts", "PRUNE_GAP", "SCREEN_CAP_STATUS"]

#: A screened optimum that stays this far (relative) below the best, even with its mesh error, is not refined
#: (:func:`swimoc.ocp.search._worth_refining`); a start stopped by the screening cap this far below the best
#: converged start is not resumed.
PRUNE_GAP = 0.10
#: Status of a screening start stopped at the screening's iteration cap (``PhaseCollocation.screen_max_iter``).
SCREEN_CAP_STATUS = "screen_iteration_cap"


def screen_cap(method) -> int | None:
    """The screening level's IPOPT iteration cap (None: no cap below ``ipopt.max_iter``)."""
    cap = getattr(method, "screen_max_iter", None)
    return int(cap) if cap is not None and cap < method.ipopt.max_iter else None


def _to_resume(cands: list, capped: list) -> list:
    """The capped screening starts ``(candidate, ...)`` that may still compete, in start order.

    All of them when no start converged; else those whose last iterate's objective (the NLP's, feasible
    or not) reaches within :data:`PRUNE_GAP` of the best converged start's ranking value (its exact
    objective: the rule that prunes the refinement).
    """
    good = [c.score for c in cands if c.success]
    if not good:
        return list(capped)
    top = max(good)
    return [item for item in capped
            if not np.isfinite(item[0].objective) or item[0].objective >= (1.0 - PRUNE_GAP) * top]


def screen_starts(problem, method, levels, baseline, scale: float, min_thrust: float, *, candidate, exact,
                  log) -> list:
    """Solve every start at the screening resolution; the candidates, in start order (those solved again
    without the cap last).

    Parameters
    ----------
    problem : GaitOCP
    method : PhaseCollocation
    levels : swimoc.ocp.levels.Levels
        The NLPs per resolution (``levels.nlp(modes, per_phase, phases, max_iter)``).
    baseline : OCPResult
        The best sinusoid (the ``'sine'`` start).
    scale, min_thrust : float
        As for :meth:`~swimoc.ocp.phase_nlp.PhaseNLP.solve`.
    candidate : callable
        ``candidate(nlp, raw, start, level, order, scale) -> Candidate``.
    exact : callable
        ``exact(nlp, w) -> float``: the exact objective of a solution's control (ranking).
    log : callable
        Progress messages.

    Returns
    -------
    list of Candidate
    """
    m_s, modes_s = method.screen_per_phase, min(method.screen_modes, problem.nodes)
    cap = screen_cap(method)
    cands, capped = [], []
    for order, name in enumerate(phase_start_names(problem, method)):
        try:
            if name == "sine":
                st, t, smp = sine_start(problem, baseline, modes_s, method.pieces or 2)
            else:
                st = stroke_pattern(name, phases=method.pieces)
                _, t, smp = orbit_of_pattern(problem, st, modes_s, method.formulation)
            nlp_s = levels.nlp(modes_s, m_s, st.H.size, cap)
            w0 = guess_from_samples(nlp_s, st, t, with_quadratures(nlp_s.form, t, smp))
        except (ValueError, RuntimeError) as exc:
            log(f"start {name}: could not be built ({exc})")
            continue
        raw = nlp_s.solve(w0, scale, min_thrust, method.tie_break)
        c = candidate(nlp_s, raw, st, "screen", order, scale)
        if cap is not None and raw.return_status == "Maximum_Iterations_Exceeded":
            c = replace(c, success=False, return_status=SCREEN_CAP_STATUS)
            capped.append((c, st, w0))
        elif c.success:
            c = replace(c, exact_objective=exact(nlp_s, c.w))
        cands.append(c)
        log(f"screen {name}: {c.return_status}, objective {c.objective:.6g} (exact {c.exact_objective:.6g}), "
            f"{c.iterations} it")
    for c, st, w0 in _to_resume(cands, capped):
        # a stopped start that may still compete: the same start again without the cap
        nlp_s = levels.nlp(modes_s, m_s, c.nlp.layout.phases)
        raw = nlp_s.solve(w0, scale, min_thrust, method.tie_break)
        cr = candidate(nlp_s, raw, st, "screen", c.order, scale)
        if cr.success:
            cr = replace(cr, exact_objective=exact(nlp_s, cr.w))
        cands.append(cr)
        log(f"screen {c.start} (again without the cap): {cr.return_status}, objective {cr.objective:.6g} "
            f"(exact {cr.exact_objective:.6g}), {cr.iterations} it")
    return cands
