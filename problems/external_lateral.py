"""Optimal lateral motion of the externally actuated swimmer (beat axis fixed).

Question
--------
With the mean of phi fixed to 0 (beat axis e1), how fast can a torque-bounded
gait move the swimmer sideways (along +e2), compared with the paper's
velocity-modulated gaits?

Physics
-------
Paper, Section 3.2 ("Actuation velocity as a control parameter", Fig. 3): a
symmetric beat moves along its axis only; sideways motion needs a beat that is
fast where phi < 0 and slow where phi > 0 (``V . e2 = C sin(phi)`` with
``C < 0``).

**The unregularised problem has no optimum.**  Under the torque bound alone
(``|tau~| <= tau_max``, no rate limit) the lateral displacement keeps growing
as the torque-rate limit is relaxed and the mesh refined (0.00619 -> 0.01211
for ramp 0.2 -> 0.02, still +4 % at the last step:
``problems/external_lateral_bandwidth.py``,
``results/external_lateral/bandwidth.{npz,json,png}``).  So the answer reported
here is the **bandwidth-limited** one, a well-posed problem of its own: the
optimiser searches all torques ``|tau~| <= tau_max`` with a *stated* actuator
rate limit (a full swing takes at least 5 % of the period,
``TorqueRate(ramp=0.05)``, given explicitly below, not a default).  The
result's ``problem_solved`` says so and quotes the measured growth without
the limit; its ``convergence`` table is the bandwidth study (ramp, K,
objective), and ``stable`` is the Floquet stability of its re-simulated
orbit.  The baseline is the best velocity-modulated sinusoid
``phi = a (sin(2 pi t + m cos 2 pi t) - J1(m))`` (mean 0) whose actual peak
torque is within the bound.  rho = 0.15, eps = 0.4, tau_max from
``phi = sin(2 pi t)``.

Run (from the project root; about ten seconds; the bandwidth study first, a few minutes)::

    python problems/external_lateral_bandwidth.py
    python problems/external_lateral.py --modes 8
    python problems/external_lateral.py --plot-only

Writes ``results/external_lateral/`` and updates ``results/ocp_table.md``.

Expect: a one-stroke gait that sweeps the range phi < 0 at full torque in both
directions (phi down to about -1.35) and turns round slowly at low torque
while phi > 0 (up to about 0.73), with dQ ~ (-0.028, +0.011) per period: the
lateral displacement is about twice the best velocity-modulated sinusoid's
(~0.0055); re-simulation within 0.1 %, first order within ~2 %.
"""

from __future__ import annotations

import sys
from pathlib import Path

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.ocp.options import TorqueRate
from swimoc.products.ocp_bandwidth import attach_bandwidth
from swimoc.products.ocp_report import ocp_script
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]
#: The stated actuator limit of the headline: a full swing takes at least this fraction of the period.
RAMP = 0.05


def build(modes: int) -> GaitOCP:
    """The problem: rho = 0.15, eps = 0.4, mean phi = 0, displacement along +e2, actuator ramp :data:`RAMP`."""
    p = Params.paper(0.15, 0.4)
    return GaitOCP("external", p, "lateral", tau_max=reference_torque("external", p), nodes=modes, sense=1,
                   torque_rate=TorqueRate(ramp=RAMP))


def finish(res, opts):
    """Attach the bandwidth study (``bandwidth.json`` beside the result) and the exact problem statement."""
    return attach_bandwidth(res, opts.out / "bandwidth.json")


SCRIPT = ocp_script("external_lateral", build, __doc__.split("\n")[0], results_root=ROOT / "results",
                    finish=finish)

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
