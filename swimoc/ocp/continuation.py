"""Continuation over the pieces of a phase transcription: the restricted control space made to vanish.

The angle formulation (internal swimmer) drives the joint angle through a
rate that is piecewise constant on ``P`` pieces of free duration.  That is a
restricted control space; its optimum converges to the physical one as ``P``
grows.  Independent global searches at each ``P`` land on different local
optima (a non-monotone table), so the pieces are *continued* instead
(:func:`double_pieces`): every piece of the ``P``-piece optimum is cut in two
at its middle interval boundary, which is exactly that optimum as a point of
the ``2P``-piece NLP (the ``P``-piece control space is contained in the
``2P``-piece one), and IPOPT starts from it and its multipliers; the optimum
found is then put back on the full number of intervals per piece from its
collocation polynomials (:func:`transfer`) and solved again.  A level whose
re-simulated objective falls below the previous one's is not taken
(:data:`LOSS_RTOL`); the successive differences measure what the restriction
still costs.

The continuation stops at ``max_pieces`` or as soon as one doubling gains
less than ``pieces_rtol`` (relative, on the exact objective of the control);
a result that stops at ``max_pieces`` while still gaining says so in its
warnings, together with the limit extrapolated from the measured rate of the
differences (:func:`~swimoc.ocp.extrapolation.doubling_limit`) when they shrink.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from swimoc.ocp.extrapolation import doubling_limit
from swimoc.ocp.phase_starts import PhaseStart
from swimoc.ocp.records import Candidate, ConvergenceRow
from swimoc.ocp.resume import resumed
from swimoc.solvers.collocation import lagrange_basis

__all__ = ["resample", "split_pieces", "transfer", "exact_split", "double_pieces", "continue_pieces",
           "piece_levels", "pieces_limit", "LOSS_RTOL"]

#: A doubling whose exact objective falls more than this (relative) below the previous level's is not taken
#: (it cannot be better: the previous optimum is feasible for it; the solver went elsewhere).
LOSS_RTOL = 1e-4


def piece_levels(nlp, w) -> tuple[np.ndarray, np.ndarray]:
    """Durations ``H`` (P,) and control levels (P,) of a phase-controlled solution ``w`` of ``nlp``."""
    u = nlp.unscaled(w)
    L = nlp.layout
    if not L.phase_controls:
        raise ValueError("the continuation over pieces needs a control constant on each phase "
                         "(PhaseCollocation controls='phase')")
    return np.asarray(u["H"], float), np.asarray(u["controls"], float)[::L.per_phase]


def resample(nlp, w, t: np.ndarray, side: str = "right") -> tuple[np.ndarray, np.ndarray]:
    """States and algebraic unknowns of the collocation solution ``w`` of ``nlp`` at times ``t`` in [0, 1]
    (unscaled), from each interval's own collocation polynomials (states: through the interval's start and
    stages; algebraics: through its stages and, where the NLP has one, its left value).  At an interval
    boundary ``side='right'`` takes the interval that starts there, ``'left'`` the one that ends there (the
    algebraics jump where the control does).  Resolves the graded layers after the switches, which a linear
    interpolation of samples does not.

    Returns
    -------
    (x, z) : arrays of shape (len(t), na) and (len(t), nz)
    """
    L, S, sch = nlp.layout, nlp.scales, nlp.scheme
    xs, X, Z, Z0, U, H = L.split(np.asarray(w, float))
    H = np.maximum(H, 0.0)
    H = H / H.sum()
    tg = nlp.grid(H)
    t = np.asarray(t, float)
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")
    k = np.clip(np.searchsorted(tg, t, side=side) - 1, 0, L.K - 1)
    h = np.diff(tg)[k]
    tau = np.where(h > 0, (t - tg[k]) / np.where(h > 0, h, 1.0), 0.0)
    B = sch.lagrange(tau)  # (d + 1, n): basis through 0, tau_1..tau_d
    nodes_x = np.concatenate([xs[:-1][:, None, :], X], axis=1)  # (K, d + 1, na)
    x = np.einsum("rn,nra->na", B, nodes_x[k]) * S.x
    if Z0 is not None:
        nodes_z = np.concatenate([Z0[:, None, :], Z], axis=1)
        z = np.einsum("rn,nra->na", B, nodes_z[k]) * S.z
    else:  # algebraics on the stages only: the degree d - 1 polynomial through them
        z = np.einsum("rn,nra->na", lagrange_basis(sch.tau[1:], tau), Z[k]) * S.z
    return x, z


def split_pieces(H: np.ndarray, levels: np.ndarray, pieces: int, min_phase: float | None = None):
    """The same piecewise-constant control on ``pieces`` pieces: every piece cut into equal parts, two each
    where that keeps them at least ``min_phase`` long (default :data:`~swimoc.ocp.phase_nlp.MIN_PHASE`), one
    where it does not, and the longest pieces into more parts to make up the count.

    Returns
    -------
    (H, levels) : arrays of length ``pieces``
    """
    from swimoc.ocp.phase_nlp import MIN_PHASE

    m = MIN_PHASE if min_phase is None else float(min_phase)
    H, levels = np.asarray(H, float), np.asarray(levels, float)
    if pieces < H.size or H.size != levels.size:
        raise ValueError(f"pieces must be >= {H.size} (the pieces of H and levels), got {pieces}")
    parts = np.where(H >= 2.0 * m, 2, 1)
    while parts.sum() > pieces:  # fewer parts than two each asked for: undo the shortest splits
        i = int(np.argmin(np.where(parts > 1, H, np.inf)))
        parts[i] -= 1
    while parts.sum() < pieces:
        i = int(np.argmax(H / (parts + 1)))  # the part that stays longest when cut once more
        if H[i] / (parts[i] + 1) < m:
            raise ValueError(f"cannot cut the pieces into {pieces} parts of at least {m:g}")
        parts[i] += 1
    return np.repeat(H / parts, parts), np.repeat(levels, parts)


def transfer(nlp_to, cand: Candidate, H_to: np.ndarray, levels_to: np.ndarray) -> np.ndarray:
    """Guess for ``nlp_to`` from ``cand`` when the control of ``nlp_to`` (phase durations ``H_to``, levels
    ``levels_to``) is the same as ``cand``'s, on a finer cut of its phases (:func:`split_pieces`) or a finer
    mesh: the states and algebraics are read off ``cand``'s collocation polynomials (:func:`resample`) at
    ``nlp_to``'s points, so the guess is feasible up to the collocation defect between the old points."""
    src = cand.nlp
    if nlp_to.form.names != src.form.names or nlp_to.form.z_names != src.form.z_names:
        raise ValueError("transfer needs the same formulation and tail modes in both NLPs")
    H_to, levels_to = np.asarray(H_to, float), np.asarray(levels_to, float)
    L, S = nlp_to.layout, nlp_to.scales
    if H_to.size != L.phases or levels_to.size != L.phases:
        raise ValueError(f"H_to and levels_to need {L.phases} entries, got {H_to.size} and {levels_to.size}")
    tg = nlp_to.grid(H_to)
    h = np.diff(tg)
    ts = tg[:-1, None] + h[:, None] * nlp_to.scheme.tau[None, 1:]
    xs, z0 = resample(src, cand.w, tg[:-1])  # the interval starts (algebraics: after the switch)
    x_end = np.asarray(src.layout.split(cand.w)[0][-1], float) * src.scales.x  # the cycle's end state
    xs = np.vstack([xs, x_end[None, :]]) / S.x
    Xf, Zf = resample(src, cand.w, ts.ravel(), side="left")  # a stage at an interval's end belongs to it
    X = (Xf / S.x).reshape(L.K, L.degree, L.na)
    Z = (Zf / S.z).reshape(L.K, L.degree, L.nz)
    Z0 = z0 / S.z if L.left_algebraic else None
    return L.pack(xs, X, Z, Z0, levels_to / S.c, H_to)


def exact_split(src, w, nlp_to):
    """The solution ``w`` of ``src`` (P phases, m intervals each, geometric grading g) as a point of
    ``nlp_to``, the NLP with 2P phases of m/2 intervals and the same grading: every phase cut at its middle
    interval boundary.
    The intervals, their unknowns and every row stay the same (geometric grading: any run of consecutive
    intervals of a phase is itself graded by g), so the point is exactly as feasible as ``w``, with the same
    objective; only the phase durations ``H`` and the per-phase controls are re-indexed.  The one exception:
    a phase shorter than :data:`~swimoc.ocp.phase_nlp.MIN_PHASE` / a (a, the fraction of its first half)
    gives a half below the shortest-phase bound, which the solver clips.

    Returns
    -------
    (w2, lam) : the primal vector of ``nlp_to``, and the multipliers ``(lam_x, lam_g)`` of ``w`` mapped
    onto it (None where ``src`` kept none)
    """
    L, L2 = src.layout, nlp_to.layout
    m = L.per_phase
    if m % 2 or not L.phase_controls:
        raise ValueError(f"exact_split needs an even number of intervals per phase and controls per phase, "
                         f"got per_phase={m}")
    a = float(np.sum(src.frac[: m // 2]))
    if (L2.phases, L2.per_phase) != (2 * L.phases, m // 2) or not np.allclose(nlp_to.frac, src.frac[: m // 2] / a):
        raise ValueError("nlp_to must have twice the phases of src, half its intervals each, the same grading")
    w = np.asarray(w, float).ravel()
    xs, X, Z, Z0, U, H = L.split(w)
    H2 = np.ravel(np.column_stack([H * a, H * (1.0 - a)]))
    w2 = L2.pack(xs, X, Z, Z0, np.repeat(U, 2), H2)
    lam = src.multipliers_of(w)
    if lam is not None:
        lx, lg = lam
        o, o2 = L.offsets, L2.offsets
        lx2 = np.zeros(L2.n)
        lx2[: o2["U"]] = lx[: o["U"]]
        lx2[o2["U"]:o2["H"]] = np.repeat(lx[o["U"]:o["H"]], 2) / 2.0
        lx2[o2["H"]:] = np.repeat(lx[o["H"]:], 2)
        lam = (lx2, np.asarray(lg, float).copy())
    return w2, lam


def _grading(nlp) -> float:
    f = nlp.frac
    return float(f[1] / f[0]) if f.size > 1 else 1.0


def double_pieces(problem, levels, cur: Candidate, scale: float, min_thrust: float, candidate):
    """One step of the continuation: ``cur``'s control on twice its pieces, optimised.

    With an even number ``m`` of intervals per phase, first the exact split (:func:`exact_split`: the same
    intervals, every phase cut at its middle boundary, warm-started with the multipliers: a local step from
    the previous optimum) at ``m / 2`` intervals per piece, then that optimum on ``m`` intervals per piece
    (:func:`transfer`, controls held while the states settle, then everything free).  With an odd ``m``
    the second step alone, from the split control (:func:`split_pieces`).

    ``candidate(nlp, raw, start, level, order, scale)`` makes a :class:`Candidate` of a raw IPOPT solution
    (:func:`swimoc.ocp.search._candidate`).

    If the split solve fails (it starts feasible, but IPOPT can still wander off), the second step starts
    from the split control of ``cur`` itself instead, as with an odd ``m``; the failed split is returned
    among the ``failed`` candidates (listed in the result's starts, never dropped).

    Returns
    -------
    (candidate, iterations, failed) : the last solve's candidate, the IPOPT iterations of each solve (a
    tuple: split, restore; the restore alone with an odd ``m``) and the failed intermediate candidates
    (a tuple: the failed split, or empty)
    """
    P2, m = 2 * cur.nlp.layout.phases, cur.nlp.layout.per_phase
    g = _grading(cur.nlp)
    its, failed = [], []
    src = cur
    H2 = lev2 = None
    if m % 2 == 0:
        nlp_h = levels.nlp(problem.nodes, m // 2, P2, grading=g)
        w2, lam = exact_split(cur.nlp, cur.w, nlp_h)
        raw = resumed(nlp_h, nlp_h.solve(w2, scale, min_thrust, 0.0, multipliers=lam), scale, min_thrust, 0.0)
        its.append(raw.iterations)
        half = candidate(nlp_h, raw, PhaseStart(cur.start, np.zeros(P2), np.zeros(P2), cur.description),
                          f"pieces {P2} (split)", cur.order, scale)
        if half.success:
            src = half
            H2, lev2 = piece_levels(half.nlp, half.w)
        else:
            failed.append(half)
    if H2 is None:
        H2, lev2 = split_pieces(*piece_levels(cur.nlp, cur.w), P2)
    nlp2 = levels.nlp(problem.nodes, m, P2, grading=g)
    raw = resumed(nlp2, nlp2.solve(transfer(nlp2, src, H2, lev2), scale, min_thrust, 0.0, settle=True,
                                   settle_warm=True), scale, min_thrust, 0.0)
    its.append(raw.iterations)
    c2 = candidate(nlp2, raw, PhaseStart(cur.start, np.zeros(P2), np.zeros(P2), cur.description),
                    f"pieces {P2}", cur.order, scale)
    return c2, tuple(its), tuple(failed)


def continue_pieces(problem, method, levels, best: Candidate, table: list, cands: list, scale: float,
                    min_thrust: float, candidate, exact, log) -> tuple[Candidate, str, object]:
    """Double the pieces of ``best`` up to ``method.max_pieces`` (see module docs).

    Every level is appended to ``cands`` and, when it succeeds, to ``table`` (its ``pieces`` and the exact
    objective of its control with the validation's modes).  A level that fails or loses against the
    previous one (by more than :data:`LOSS_RTOL`) ends the continuation and is reported in ``cands``.
    ``candidate`` builds a :class:`Candidate` (see :func:`double_pieces`), ``exact(nlp, w)`` is the exact
    (re-simulated) objective of a solution's control, ``log(msg)`` reports progress.

    Returns
    -------
    (candidate, note, limit)
        The last successful level's candidate (``best`` itself if no doubling succeeded), a warning
        (empty if none) when the continuation stopped at ``max_pieces`` while the last doubling still gained
        more than ``pieces_rtol``, or ended on a failed or losing level: the restricted control space then
        still costs what the table shows; and the :class:`~swimoc.ocp.extrapolation.LimitEstimate` of the
        table's exact objectives over the pieces (None with fewer than three levels or differences that do
        not shrink).
    """
    if method.max_pieces is None:
        return best, "", None
    cur, gain, note = best, 0.0, ""
    J_cur = exact(cur.nlp, cur.w)
    if table and table[-1].pieces is None:
        table[-1] = replace(table[-1], pieces=cur.nlp.layout.phases, exact_objective=J_cur)
    while 2 * cur.nlp.layout.phases <= method.max_pieces:
        P2 = 2 * cur.nlp.layout.phases
        c2, its, failed = double_pieces(problem, levels, cur, scale, min_thrust, candidate)
        for f in failed:
            cands.append(f)
            log(f"continuation to {P2} pieces: the split failed ({f.return_status}, {f.iterations} it); "
                f"restored from the split control instead")
        c2 = replace(c2, iterations=int(sum(its)))
        nlp2 = c2.nlp
        J2 = exact(nlp2, c2.w) if c2.success else float("nan")
        c2 = replace(c2, exact_objective=J2)
        cands.append(c2)
        log(f"continuation to {P2} pieces: {c2.return_status}, objective {c2.objective:.6g} (exact {J2:.6g}), "
            f"{c2.iterations} it ({' + '.join(str(i) for i in its)}: split, restore)")
        if not (c2.success and np.isfinite(J2)):
            note = (f"the continuation over the pieces stopped at {P2 // 2} pieces: the {P2}-piece level "
                    f"failed ({c2.return_status})" + (f"; the last doubling gained {gain:.3g}" if gain else ""))
            break
        new_gain = (J2 - J_cur) / abs(J_cur) if np.isfinite(J_cur) and J_cur else float("inf")
        if new_gain < -LOSS_RTOL:
            log(f"continuation to {P2} pieces lost {-new_gain:.2g} (relative) against {P2 // 2} pieces: kept "
                f"{P2 // 2}")
            note = (f"the continuation over the pieces stopped at {P2 // 2} pieces: the {P2}-piece level fell "
                    f"{-new_gain:.3g} below it (a worse local optimum)")
            break
        gain = new_gain
        table.append(ConvergenceRow("none", problem.nodes, nlp2.layout.per_phase, nlp2.layout.K, c2.objective,
                                    c2.iterations, pieces=P2, exact_objective=J2))
        cur, J_cur = c2, J2
        note = ""
        if abs(gain) < method.pieces_rtol:
            break
    else:
        if gain and abs(gain) >= method.pieces_rtol:
            note = (f"the continuation over the pieces is not converged: the last doubling (to "
                    f"{cur.nlp.layout.phases} pieces, max_pieces) gained {gain:.3g} (relative), more than "
                    f"pieces_rtol = {method.pieces_rtol:g}; the physical optimum lies higher")
    limit = pieces_limit(table)
    if note and limit is not None:
        note += f"; {limit.phrase()}"
    return cur, note, limit


def pieces_limit(table):
    """The :class:`~swimoc.ocp.extrapolation.LimitEstimate` of the exact objectives of a convergence table's
    ``pieces`` rows (the continuation's levels), or None (see
    :func:`~swimoc.ocp.extrapolation.doubling_limit`)."""
    rows = [r for r in table if r.pieces is not None and np.isfinite(r.exact_objective)]
    if len(rows) < 3:
        return None
    return doubling_limit([r.pieces for r in rows], [r.exact_objective for r in rows])
