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

Run (from the project root; about half a minute)::

    python problems/internal_turn.py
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
from pathlib import Path

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.products.ocp_report import ocp_script
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]


def build(modes: int) -> GaitOCP:
    """The problem: rho = 0.2, eps = 0.7, tau_max from alpha = 0.3 + 0.8 sin(2 pi t), CCW."""
    p = Params.paper(0.2, 0.7)
    return GaitOCP("internal", p, "turn", tau_max=reference_torque("internal", p), nodes=modes, sense=1)


SCRIPT = ocp_script("internal_turn", build, __doc__.split("\n")[0], results_root=ROOT / "results")

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
