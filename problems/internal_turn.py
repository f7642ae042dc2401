"""Fastest turning of the internally actuated swimmer under a joint-torque bound.

Question
--------
Which periodic joint torque ``|tau~(t)| <= tau_max`` (``tau_int = eps tau~``)
turns the swimmer fastest counter-clockwise, and how does it compare with the
paper's turning gait, an offset sinusoid ``alpha = o + a sin(2 pi t)``?

Physics
-------
Paper, Section 4 (Figs. 5-6): ``Delta phi = eps int_Omega W dpsi dalpha + O(eps^2)``
with ``W`` odd in alpha, so a beat around ``alpha* < 0`` or a velocity-modulated
beat turns the swimmer.  The optimiser searches joint torques with bounded rate
(5 % ramp) and ``|alpha| <= alpha_max = 1.2`` (< pi/2).  rho = 0.2, eps = 0.7;
``tau_max`` = the peak joint torque of ``alpha = 0.3 + 0.8 sin(2 pi t)``
(a moderate offset beat).  The baseline is the best offset sinusoid (amplitude
and offset searched) within the same torque and angle bounds.

Both formulations of the *physical* problem (``|tau~| <= tau_max`` and the
angle bound, no rate limit; the switching-time transcription) are solved by
the study ``formulations`` and stored in
``results/internal_turn/formulations.json``: the open-loop joint torque
(``torque``) and the servo-driven joint angle (``angle``: alpha driven through
its rate, the joint torque computed and bounded).  Each entry says whether it
passed its re-simulation checks, its Floquet multipliers and how it must be
realised.  The optimum of the main step (``optimal_gait.*``) is still the
stated rate-limited problem: the torque formulation of the physical problem
does not yet hold the angle bound between its mesh points (see the stored
entry), so it is not the default.

Run (from the project root; the optimum about half a minute, the
formulations study several minutes)::

    python problems/internal_turn.py
    python problems/internal_turn.py --only formulations
    python problems/internal_turn.py --plot-only

Writes ``results/internal_turn/`` and updates ``results/ocp_table.md``.

Expect: a one-stroke gait -- a fast full-torque sweep up from alpha = -1.2
and a slow return at low torque -- turning by ~8.6e-4 rad per period, about
2.3 times the best offset sinusoid (~3.7e-4, offset ~ -0.42).  Re-simulation
within 0.1 %.  The first-order theory predicts only ~40 % of the rotation:
at eps = 0.7 this gait turns mostly at second order (NOTES.md).
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.ocp.options import PhaseCollocation
from swimoc.products.script import Step
from swimoc.products.store import write_json
from swimoc.products.ocp_report import ocp_script
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]


def build(modes: int) -> GaitOCP:
    """The problem: rho = 0.2, eps = 0.7, tau_max from alpha = 0.3 + 0.8 sin(2 pi t), CCW."""
    p = Params.paper(0.2, 0.7)
    return GaitOCP("internal", p, "turn", tau_max=reference_torque("internal", p), nodes=modes, sense=1)


#: The study's transcription: two stroke families, 4 intervals per phase, one refinement if the
#: re-simulation disagrees (the default ``PhaseCollocation()`` takes far longer for this swimmer).
STUDY_METHOD = PhaseCollocation(strokes=2, per_phase=4, max_refinements=1)


def _entry(res) -> dict:
    rs = res.resimulated
    d = {"formulation": res.formulation, "success": bool(res.success), "return_status": res.return_status,
         "message": res.message, "problem_solved": res.problem_solved, "realisation": res.realisation,
         "objective": res.objective_value, "ratio_vs_baseline": res.ratio_vs_baseline,
         "baseline_objective": res.baseline.objective if res.baseline is not None else None,
         "stable": res.stable, "floquet_multipliers": [[float(np.real(m)), float(np.imag(m))]
                                                        for m in (res.floquet_multipliers or ())],
         "convergence": [r.to_dict() for r in res.convergence], "wall_s": res.wall_s,
         "method": res.method.to_dict()}
    if rs is not None:
        d["resimulated"] = {k: rs.get(k) for k in ("objective", "objective_error", "torque_peak", "bound_excess",
                                                   "angle_peak", "angle_excess", "neutral_multipliers", "modes",
                                                   "method")}
    return d


def compute_formulations(opts) -> Path:
    """Solve the physical problem in both formulations; store what each found and whether it validated."""
    problem = build(opts.modes)
    out = {"question": "internal turn, physical problem (|tau~| <= tau_max, |alpha| <= 1.2, no rate limit): "
                       "open-loop joint torque against servo-driven joint angle", "entries": []}
    for form in ("torque", "angle"):
        res = problem.solve(replace(STUDY_METHOD, formulation=form))
        out["entries"].append(_entry(res))
        print(f"[internal_turn] {form}: {res.return_status}, objective {res.objective_value:.6g}, "
              f"stable {res.stable}", file=sys.stderr, flush=True)
    return write_json(opts.out / "formulations.json", out)


SCRIPT = ocp_script("internal_turn", build, __doc__.split("\n")[0], results_root=ROOT / "results",
                    studies=(Step("formulations", compute_formulations, None),))

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
