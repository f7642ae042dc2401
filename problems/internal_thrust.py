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
``alpha(t)`` realises it), here continued by doubling the pieces up to 32 (``--max-pieces``; the library's
default stops after the 8-piece search and says so).  The study ``convergence``
(``results/internal_thrust/convergence.json``) reads that continuation off the stored optimum
(``summary.json``: the restriction to P pieces vanishes as P grows), continues it one doubling further
(``extended``: 64 pieces), and solves the older default, the torque-rate limited problem (ramp 0.05),
for reference.

Run (from the project root; the optimum under a minute, the study about five)::

    python problems/internal_thrust.py
    python problems/internal_thrust.py --only convergence
    python problems/internal_thrust.py --plot-only

Writes ``results/internal_thrust/`` and updates ``results/ocp_table.md``.

Expect: thrust ~2.88e-3 per period with 32 pieces, about 1.7 times the best sinusoid (~1.7e-3); 8 and 16
pieces ~2.77e-3 and ~2.83e-3, and a warning that the continuation over the pieces is not converged (the
last doubling gained 2 %; ``extended``, 64 pieces: ~2.92e-3, still gaining).  Stable under the ideal
servo, unstable under the open-loop joint torque.  The
rate-limited problem (ramp 0.05) gives ~2.78e-3.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.products.internal_convergence import convergence_table, extended, rate_limited
from swimoc.products.ocp_report import ocp_script
from swimoc.products.script import Step
from swimoc.products.store import write_json
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]
#: The optimum is continued over the pieces up to this many (swimoc.ocp.continuation; --max-pieces).
MAX_PIECES = 32


def build(modes: int) -> GaitOCP:
    """The problem: rho = 0.2, eps = 0.7, tau_max from alpha = 0.3 + 0.8 sin(2 pi t)."""
    p = Params.paper(0.2, 0.7)
    return GaitOCP("internal", p, "thrust", tau_max=reference_torque("internal", p), nodes=modes)


def compute_convergence(opts) -> Path:
    """The angle formulation over the pieces, and the rate-limited problem for reference."""
    problem = build(opts.modes)
    summary = opts.out / "summary.json"
    if not summary.exists():
        raise SystemExit(f"{summary} is missing: run the optimum first (python problems/internal_thrust.py)")
    out = {"question": "internal thrust, physical problem (|tau~| <= tau_max, |alpha| <= 1.2, no rate limit): "
                       "convergence of the angle formulation over the pieces of the joint-angle rate",
           "convergence": convergence_table(json.loads(summary.read_text())),
           "extended": extended(problem, 2 * opts.max_pieces) if opts.max_pieces else None,
           "rate_limited": rate_limited(problem)}
    return write_json(opts.out / "convergence.json", out)


SCRIPT = ocp_script("internal_thrust", build, __doc__.split("\n")[0], results_root=ROOT / "results",
                    studies=(Step("convergence", compute_convergence, None),),
                    max_pieces=MAX_PIECES)

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
