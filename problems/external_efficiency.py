"""Most efficient thrust of the externally actuated swimmer.

Question
--------
At the torque bound of ``phi = sin(2 pi t)`` and at least the thrust of the best
sinusoid, which periodic torque gives the largest displacement per energy
dissipated per period, and by how much does it beat the sinusoid?

Physics
-------
The energy dissipated per period equals the work of the external torque,
``(B/L) eps int tau~ phidot dt = xi_perp omega L^3 E`` with ``E = int tau~ phidot``;
the efficiency is ``thrust / E`` (units ``1/(xi_perp omega L^2)``).  At leading
order ``thrust / E = eps |C| / T0 * <cos phi0>`` weighted by ``phidot0^2``: every
small-amplitude gait has the same efficiency ``eps |C| / T0``, so without a
thrust floor the problem degenerates to the zero gait.  With the floor
(the best sinusoid's thrust) the optimum trades amplitude for stroke
frequency; the torque-rate bound (5 % ramp) limits the stroke count.
rho = 0.15, eps = 0.4.

Run (from the project root; a few seconds)::

    python problems/external_efficiency.py
    python problems/external_efficiency.py --plot-only

Writes ``results/external_efficiency/`` and updates ``results/ocp_table.md``.

Expect: a two-stroke gait, efficiency ~0.00386 against ~0.00356 for the
sinusoid (ratio ~1.08), below the leading-order ceiling eps |C| / T0 ~ 0.00405.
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
    """The problem: rho = 0.15, eps = 0.4, thrust floor = the best sinusoid's thrust."""
    p = Params.paper(0.15, 0.4)
    return GaitOCP("external", p, "efficiency", tau_max=reference_torque("external", p), nodes=modes)


SCRIPT = ocp_script("external_efficiency", build, __doc__.split("\n")[0], results_root=ROOT / "results")

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
