"""Optimal thrust of the internally actuated swimmer under a joint-torque bound.

Question
--------
Which periodic joint motion, within ``|tau~(t)| <= tau_max`` and ``|alpha| <= 1.2``, moves the swimmer
furthest head-first per period (along the mean cargo axis), compared with the best sinusoid
``alpha = o + a sin(2 pi t)``?

Physics
-------
Paper, Section 4: ``Delta_0 Q = eps int_Omega V dpsi dalpha + O(eps^2)`` with ``V . e1 < 0`` for
``|alpha| < pi/2`` (head-first swimming).  The frame is the one where the cycle mean of the cargo angle
phi is 0; thrust = ``-dQ . e1``.  rho = 0.2, eps = 0.7, ``tau_max`` = the peak joint torque of
``alpha = 0.3 + 0.8 sin(2 pi t)``.

The problem solved is the *physical* one (``|tau~| <= tau_max``, ``|alpha| <= 1.2``, periodicity; no
torque-rate limit), in the default angle formulation (``GaitOCP.physical_method()``: the joint-angle rate
piecewise constant on pieces of free duration, the joint torque computed and bounded; a servo on
``alpha(t)`` realises it).  Here the search has start families of 1 to 3 strokes on 12 pieces
(``--strokes 3 --pieces 12``, the library default's), continued by doubling the pieces up to 96
(``--max-pieces``; the library default: 48); the result carries the
limit over the pieces extrapolated from the measured rate of the differences (``limit_estimate``).  The
study ``convergence`` (``results/internal_thrust/convergence.json``) reads that continuation off the stored
optimum (``summary.json``: the restriction to P pieces vanishes as P grows), continues the 1-2-stroke
search on 8 pieces to 64 as a cross-check of the search (``families``), and solves the older
default, the torque-rate limited problem (ramp 0.05), for reference.

Run (from the project root; the optimum about two minutes, the study about one more)::

    python problems/internal_thrust.py
    python problems/internal_thrust.py --only convergence
    python problems/internal_thrust.py --plot-only

Writes ``results/internal_thrust/`` and updates ``results/ocp_table.md``.

Expect: thrust ~2.928e-3 per period with 96 pieces (a two-stroke gait), about 1.73 times the best
sinusoid (~1.7e-3); 12, 24, 48 pieces ~2.80e-3, ~2.88e-3, ~2.91e-3, and a warning that the continuation
over the pieces is not converged (the last doubling gained ~0.5 %) with the extrapolated limit ~2.94e-3
(measured ratios ~0.40, ~0.43).  Stable under the ideal servo, unstable under the open-loop joint torque.
``families``: the 1-2-stroke search continued to 64 pieces ~2.917e-3.  The rate-limited problem (ramp
0.05) gives ~2.78e-3.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.products.internal_convergence import continued, convergence_table, rate_limited
from swimoc.products.ocp_report import ocp_script
from swimoc.products.script import Step
from swimoc.products.store import write_json
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]
#: The search's start families: 1..STROKES strokes (--strokes), on PIECES pieces
#: (--pieces), continued over the pieces up to MAX_PIECES (swimoc.ocp.continuation; --max-pieces).
STROKES, PIECES, MAX_PIECES = 3, 12, 96
#: The cross-check: the 1-2-stroke search on 8 pieces (the library default before round 7) continued up to this
#: many.
CHECK_MAX_PIECES = 64


def build(modes: int) -> GaitOCP:
    """The problem: rho = 0.2, eps = 0.7, tau_max from alpha = 0.3 + 0.8 sin(2 pi t)."""
    p = Params.paper(0.2, 0.7)
    return GaitOCP("internal", p, "thrust", tau_max=reference_torque("internal", p), nodes=modes)


def compute_convergence(opts) -> Path:
    """The angle formulation's convergence over the pieces (read off the stored optimum), the 1-2-stroke search
    continued as a cross-check of the search, and the rate-limited problem for reference."""
    problem = build(opts.modes)
    summary = opts.out / "summary.json"
    if not summary.exists():
        raise SystemExit(f"{summary} is missing: run the optimum first (python problems/internal_thrust.py)")
    out = {"question": "internal thrust, physical problem (|tau~| <= tau_max, |alpha| <= 1.2, no rate limit): "
                       "convergence of the angle formulation over the pieces of the joint-angle rate",
           "convergence": convergence_table(json.loads(summary.read_text())),
           "families": [continued(problem, CHECK_MAX_PIECES, strokes=2, pieces=8)],
           "rate_limited": rate_limited(problem)}
    return write_json(opts.out / "convergence.json", out)


SCRIPT = ocp_script("internal_thrust", build, __doc__.split("\n")[0], results_root=ROOT / "results",
                    studies=(Step("convergence", compute_convergence, None),),
                    max_pieces=MAX_PIECES, strokes=STROKES, pieces=PIECES)

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
