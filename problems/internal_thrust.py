"""Optimal thrust of the internally actuated swimmer under a joint-torque bound.

Question
--------
Which periodic joint torque ``|tau~(t)| <= tau_max`` moves the swimmer furthest
head-first per period (along the mean cargo axis), compared with the best
sinusoid ``alpha = o + a sin(2 pi t)``?

Physics
-------
Paper, Section 4: ``Delta_0 Q = eps int_Omega V dpsi dalpha + O(eps^2)`` with
``V . e1 < 0`` for ``|alpha| < pi/2`` (head-first swimming).  The frame is the
one where the cycle mean of the cargo angle phi is 0; thrust = ``-dQ . e1``.
Joint-torque rate bounded (5 % ramp), ``|alpha| <= 1.2``; rho = 0.2, eps = 0.7,
``tau_max`` = the peak joint torque of ``alpha = 0.3 + 0.8 sin(2 pi t)``.

Run (from the project root; about half a minute)::

    python problems/internal_thrust.py
    python problems/internal_thrust.py --plot-only

Writes ``results/internal_thrust/`` and updates ``results/ocp_table.md``.

Expect: a symmetric one-stroke bang-bang torque (alpha a triangle-like wave),
thrust ~0.0028 per period, about 1.6 times the best sinusoid (~0.0017, no
offset), nearly straight (dphi ~ 2e-5); first order within ~1 %.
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
    """The problem: rho = 0.2, eps = 0.7, tau_max from alpha = 0.3 + 0.8 sin(2 pi t)."""
    p = Params.paper(0.2, 0.7)
    return GaitOCP("internal", p, "thrust", tau_max=reference_torque("internal", p), nodes=modes)


SCRIPT = ocp_script("internal_thrust", build, __doc__.split("\n")[0], results_root=ROOT / "results")

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
