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
the joint angle is driven through its rate, piecewise constant on pieces of free duration (8 in the global
search), here continued by doubling up to 32 (``--max-pieces``: every piece cut in two, warm-started;
the library's default stops after the search and says so), and the joint torque
is computed and bounded at the collocation points, between them, and (on the re-simulated gait) right
after every switch.  A servo on ``alpha(t)`` realises it; the result reports its Floquet stability under
the ideal servo and under the open-loop joint torque.

The study ``formulations`` (``results/internal_turn/formulations.json``) holds

* ``entries``: the open-loop torque formulation of the same physical problem against the angle
  formulation (each: success, objective, stability, realisation);
* ``convergence``: the default's continuation over the pieces, 8 -> 16 -> 32 (the restricted control
  space "at most P pieces" vanishes as P grows): each level's re-simulated objective, the differences
  and, where they shrink, the measured rate;
* ``extended``: the same continuation one doubling further (64 pieces), as far as it gets;
* ``rate_limited``: the older default, the torque-rate limited problem (``TorqueRate(ramp=0.05)``,
  ``DirectCollocation``), for reference.

Run (from the project root; the optimum under a minute, the study about eight)::

    python problems/internal_turn.py
    python problems/internal_turn.py --only formulations
    python problems/internal_turn.py --plot-only

Writes ``results/internal_turn/`` and updates ``results/ocp_table.md``.

Expect: a two-stroke gait turning by ~1.09e-3 rad per period with 32 pieces, ~2.95 times the best offset
sinusoid (~3.7e-4, offset ~ -0.42); 8 and 16 pieces ~9.35e-4 and ~9.5e-4, and a warning that the
continuation over the pieces is not converged (the last doubling gained ~15 %).  Stable under the ideal
servo, unstable (leading multiplier ~1.01) under the open-loop joint torque.  The open-loop torque
formulation fails (``resimulation_mismatch``; without the screening cap ``bound_violated``: alpha passes
1.2 between mesh points).  ``extended``: 64 pieces ~1.11e-3, still gaining.  The rate-limited problem
(ramp 0.05) gives ~8.5e-4.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.ocp.options import PhaseCollocation
from swimoc.products.internal_convergence import convergence_table, entry, extended, rate_limited
from swimoc.products.script import Step
from swimoc.products.store import write_json
from swimoc.products.ocp_report import ocp_script
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]
#: The optimum is continued over the pieces up to this many (swimoc.ocp.continuation; --max-pieces).
MAX_PIECES = 32


def build(modes: int) -> GaitOCP:
    """The problem: rho = 0.2, eps = 0.7, tau_max from alpha = 0.3 + 0.8 sin(2 pi t), CCW."""
    p = Params.paper(0.2, 0.7)
    return GaitOCP("internal", p, "turn", tau_max=reference_torque("internal", p), nodes=modes, sense=1)


#: The torque formulation's transcription in the study: two stroke families, 4 intervals per phase.
TORQUE_METHOD = PhaseCollocation(strokes=2, per_phase=4, max_refinements=1)


def compute_formulations(opts) -> Path:
    """Both formulations of the physical problem, the angle formulation's convergence over the pieces, and
    the rate-limited problem for reference."""
    problem = build(opts.modes)
    out = {"question": "internal turn, physical problem (|tau~| <= tau_max, |alpha| <= 1.2, no rate limit): "
                       "open-loop joint torque against servo-driven joint angle", "entries": []}
    default = None
    for method in (TORQUE_METHOD, replace(problem.physical_method(), max_pieces=opts.max_pieces)):
        try:
            res = problem.solve(method)
        except Exception as exc:  # noqa: BLE001 - a crash of one formulation is stored as what it is
            out["entries"].append({"formulation": method.formulation, "success": False,
                                   "return_status": "error", "message": f"{type(exc).__name__}: {exc}"})
            print(f"[formulations] {method.formulation}: error {exc}", file=sys.stderr, flush=True)
            continue
        out["entries"].append(entry(res))
        default = res if method.formulation == "angle" else default
        print(f"[formulations] {method.formulation}: {res.return_status}, objective {res.objective_value:.6g}, "
              f"stable {res.stable}", file=sys.stderr, flush=True)
    out["convergence"] = convergence_table(default) if default is not None else None
    out["extended"] = extended(problem, 2 * opts.max_pieces) if opts.max_pieces else None
    out["rate_limited"] = rate_limited(problem)
    return write_json(opts.out / "formulations.json", out)


SCRIPT = ocp_script("internal_turn", build, __doc__.split("\n")[0], results_root=ROOT / "results",
                    studies=(Step("formulations", compute_formulations, None),),
                    max_pieces=MAX_PIECES)

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
