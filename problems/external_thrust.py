"""Optimal thrust of the externally actuated swimmer under a torque bound.

Question
--------
Among all periodic external torques ``|tau~(t)| <= tau_max`` (``tau_ext = eps tau~``),
which one moves the swimmer furthest head-first per period, and how much better
than the best sinusoid is it?

Physics
-------
Paper, Section 3 and Appendix (prescribed torque).  At leading order
``phidot0 = tau~ / T0`` and ``Delta Q = eps C int_0^1 phidot0^2 e_phi0 dt``
(``C < 0``), so the thrust is bounded by ``eps |C| (tau_max / T0)^2`` and the
optimum is bang-bang: full torque, reversed as often as the tail's stiff
relaxation allows.  The problem solved is the physical one: ``|tau~| <=
tau_max`` and nothing else (no torque-rate limit, no regularisation), by the
switching-time transcription (``PhaseCollocation``: piecewise-constant torque,
switch times free) with a global search over 1..4 strokes and mixed starts.
rho = 0.15, eps = 0.4 (the paper's Figs. 2-4), ``tau_max`` = the peak torque
of ``phi = sin(2 pi t)``; the mean of phi is 0 (beat axis e1, head-first -e1).

Run (from the project root; under a minute)::

    python problems/external_thrust.py --no-study   # the optimum, stored and drawn
    python problems/external_thrust.py --ramp 0.05  # with an actuator rate limit instead
    python problems/external_thrust.py --plot-only

Writes ``results/external_thrust/`` (optimal_gait.npz/.json, summary.json,
gait.png, motility.png, trajectory.png, snapshots.png) and updates
``results/ocp_table.md``; ``summary.json`` holds the convergence table.

Expect: a three-stroke bang-bang torque with a short pause (about 0.3 % of the
period, a small counter-torque) at each switch, thrust ~0.0536 per period,
about 1.96 times the best sinusoid (0.0274), below the leading-order bound
0.062; re-simulation (spectral orbit of the exact piecewise-constant torque, 4
more modes) within 0.05 %; the orbit is stable (the tail relaxes).
"""

from __future__ import annotations

import sys
from pathlib import Path

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.products import Step, write_json
from swimoc.products.ocp_report import mesh_convergence, ocp_script, plot_mesh_convergence
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]
NAME = "external_thrust"


def build(modes: int) -> GaitOCP:
    """The problem: rho = 0.15, eps = 0.4, tau_max from phi = sin(2 pi t)."""
    p = Params.paper(0.15, 0.4)
    return GaitOCP("external", p, "thrust", tau_max=reference_torque("external", p), nodes=modes)


def compute_mesh(opts) -> Path:
    """Mesh convergence of the rate-limited (ramp 0.05, the old default) and the unregularised optimum of
    DirectCollocation from the same start (stored)."""
    rows = mesh_convergence(opts.problem(), intervals=(20, 30, 40, 60, 80, 120), degree=opts.degree,
                            start="square2", ramps=(0.05, "off"))
    return write_json(opts.out / "mesh_convergence.json", {"start": "square2", "rows": rows,
                                                           "note": "ramp None = no torque-rate bound"})


def plot_mesh(opts) -> Path:
    """The mesh study, drawn from ``mesh_convergence.json``."""
    return plot_mesh_convergence(opts.out / "mesh_convergence.json", opts.out / "mesh_convergence.png")


SCRIPT = ocp_script(NAME, build, __doc__.split("\n")[0], results_root=ROOT / "results",
                    studies=(Step("mesh", compute_mesh, plot_mesh),))

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
