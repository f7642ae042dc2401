"""Fastest turning of the internally actuated swimmer under a joint-torque bound.

Question
--------
Which periodic joint motion, within ``|tau~(t)| <= tau_max`` (``tau_int = eps tau~``) and
``|alpha| <= alpha_max = 1.2``, turns the swimmer fastest counter-clockwise, and how does it compare
with the paper's turning gait, an offset sinusoid ``alpha = o + a sin(2 pi t)``?

Physics
-------
Paper, Section 4 (Figs. 5-6): ``Delta phi = eps int_Omega W dpsi dalpha + O(eps^2)`` with ``W`` odd in
alpha, so a beat around ``alpha* < 0`` or a velocity-modulated beat turns the swimmer.  rho = 0.2,
eps = 0.7; ``tau_max`` = the peak joint torque of ``alpha = 0.3 + 0.8 sin(2 pi t)``.  The baseline is the
best offset sinusoid (amplitude and offset searched) within the same torque and angle bounds.

The problem solved is the *physical* one: ``|tau~| <= tau_max``, ``|alpha| <= 1.2`` and periodicity, no
torque-rate limit.  The transcription is the default angle formulation (``GaitOCP.physical_method()``):
the joint angle is driven through its rate, piecewise constant on pieces of free duration, and the joint
torque is computed and bounded at the collocation points, between them, and (on the re-simulated gait)
right after every switch.  The global search here has start families of 1 to 3 strokes on 12 pieces
(``--strokes 3 --pieces 12``, the library default's), and its optimum is continued by doubling the
pieces up to 96 (the library default: 48) (``--max-pieces``: every
piece cut in two, warm-started).  The result carries the limit over the pieces extrapolated from the
measured rate of the differences (``limit_estimate``), with its error estimate.  A servo on ``alpha(t)``
realises it; the result reports its Floquet stability under the ideal servo and under the open-loop
joint torque.

The study ``formulations`` (``results/internal_turn/formulations.json``) holds

* ``entries``: the open-loop torque formulation of the same physical problem against the angle
  formulation (each: success, objective, stability, realisation; the angle entry is the stored optimum);
* ``convergence``: the optimum's continuation over the pieces, 12 -> 24 -> 48 -> 96 (the restricted
  control space "at most P pieces" vanishes as P grows): each level's re-simulated objective, the
  differences, the measured rate and the extrapolated limit;
* ``families``: the cross-check of the search, the 1-2-stroke search on 8 pieces (the library default
  before round 7) continued to 64 pieces;
* ``rate_limited``: the older default, the torque-rate limited problem (``TorqueRate(ramp=0.05)``,
  ``DirectCollocation``), for reference.

Run (from the project root; the optimum about four minutes, the study about two more)::

    python problems/internal_turn.py
    python problems/internal_turn.py --only formulations
    python problems/internal_turn.py --plot-only

Writes ``results/internal_turn/`` and updates ``results/ocp_table.md``.

Expect: a two-stroke gait (reached from the three-stroke start) turning by ~1.116e-3 rad per period with
96 pieces, ~3.0 times the best offset sinusoid (~3.7e-4, offset ~ -0.42); 12, 24, 48 pieces ~9.89e-4,
~1.076e-3, ~1.107e-3, and a warning that the continuation over the pieces is not converged (the last
doubling gained ~0.8 %) with the extrapolated limit ~1.119e-3 (measured ratios ~0.36, ~0.27).  Stable
under the ideal servo, unstable (leading multiplier ~1.01) under the open-loop joint torque.  The open-loop
torque formulation fails (``bound_violated``: alpha passes 1.2 between mesh points).  ``families``: the
1-2-stroke search continued to 64 pieces ~1.108e-3.  The rate-limited problem (ramp 0.05) gives ~8.5e-4.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.ocp.options import PhaseCollocation
from swimoc.products.internal_convergence import continued, convergence_table, entry, rate_limited
from swimoc.products.script import Step
from swimoc.products.store import write_json
from swimoc.products.ocp_report import ocp_script
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]
#: The search's start families: 1..STROKES strokes (--strokes), on PIECES pieces
#: (--pieces; 4 per stroke of the 3-stroke family), continued over the pieces up to MAX_PIECES
#: (swimoc.ocp.continuation; --max-pieces).
STROKES, PIECES, MAX_PIECES = 3, 12, 96
#: The cross-check: the 1-2-stroke search on 8 pieces (the library default before round 7) continued up to this
#: many.
CHECK_MAX_PIECES = 64


def build(modes: int) -> GaitOCP:
    """The problem: rho = 0.2, eps = 0.7, tau_max from alpha = 0.3 + 0.8 sin(2 pi t), CCW."""
    p = Params.paper(0.2, 0.7)
    return GaitOCP("internal", p, "turn", tau_max=reference_torque("internal", p), nodes=modes, sense=1)


#: The torque formulation's transcription in the study: two stroke families, 4 intervals per phase.
TORQUE_METHOD = PhaseCollocation(strokes=2, per_phase=4, max_refinements=1)


def compute_formulations(opts) -> Path:
    """Both formulations of the physical problem (the angle formulation's entry and its convergence over the
    pieces read off the stored optimum, not solved again), the 1-2-stroke search on 8 pieces continued as a
    cross-check of the search, and the rate-limited problem for reference."""
    problem = build(opts.modes)
    summary = opts.out / "summary.json"
    if not summary.exists():
        raise SystemExit(f"{summary} is missing: run the optimum first (python problems/internal_turn.py)")
    stored = json.loads(summary.read_text())
    out = {"question": "internal turn, physical problem (|tau~| <= tau_max, |alpha| <= 1.2, no rate limit): "
                       "open-loop joint torque against servo-driven joint angle", "entries": []}
    try:
        res = problem.solve(TORQUE_METHOD)
        out["entries"].append(entry(res))
        print(f"[formulations] torque: {res.return_status}, objective {res.objective_value:.6g}, "
              f"stable {res.stable}", file=sys.stderr, flush=True)
    except Exception as exc:  # noqa: BLE001 - a crash of one formulation is stored as what it is
        out["entries"].append({"formulation": "torque", "success": False, "return_status": "error",
                               "message": f"{type(exc).__name__}: {exc}"})
        print(f"[formulations] torque: error {exc}", file=sys.stderr, flush=True)
    out["entries"].append(entry(stored))
    out["convergence"] = convergence_table(stored)
    out["families"] = [continued(problem, CHECK_MAX_PIECES, strokes=2, pieces=8)]
    out["rate_limited"] = rate_limited(problem)
    return write_json(opts.out / "formulations.json", out)


SCRIPT = ocp_script("internal_turn", build, __doc__.split("\n")[0], results_root=ROOT / "results",
                    studies=(Step("formulations", compute_formulations, None),),
                    max_pieces=MAX_PIECES, strokes=STROKES, pieces=PIECES)

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
