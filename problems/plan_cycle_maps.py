"""Cycle maps of the internal swimmer and their errors against the full periodic orbit (issue #13, item 1).

Physics
-------
A cycle of a periodic gait moves the swimmer rigidly by (dQ_body, dphi) in its
periodic regime.  Three smooth (cubic B-spline, CasADi) maps of these
per-cycle motions over gait parameters, at rho = 0.2, eps = 0.7:

* ``orbit-grid``: direct periodic-orbit solves on an 8 x 11 grid of the
  planner's family ``alpha = s A + A sin(2 pi t - asin s)`` (A in [0.2, 0.82], s in [-0.9, 0.9]);
* ``atlas``: the stored atlas ``results/atlases/internal_offset_rotation.nc``
  (phase-0 sinusoids ``O + A sin 2 pi t``, A in [0.2, 0.82], O in [-0.5, 0.5]);
* ``first-order``: the paper's first-order (Stokes-area) dQ and dphi on a 6 x 7 grid.

Question
--------
How far is each map from the full periodic orbit at off-grid points?

Run (from the project root; about a minute)::

    python problems/plan_cycle_maps.py

Writes ``results/planning/cyclemaps/errors.json`` (and refreshes the stored
orbit-grid map ``internal_rho0.2_eps0.7.{npz,json}`` the planner loads).

Expect: orbit grid ~1e-4 relative in dQ and dphi; atlas ~1e-6 (its grid is
denser); first order a few per cent (eps = 0.7 is not small).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from swimoc.io import write_json
from swimoc.params import Params
from swimoc.planning import atlas_cycle_map, first_order_cycle_map, orbit_cycle_map
from swimoc.products import ProblemScript, Step, stderr_logger

ROOT = Path(__file__).resolve().parents[1]


def compute(args) -> Path:
    """Build the three maps, measure their errors at 8 seeded off-grid points, store."""
    log = stderr_logger("plan_cycle_maps")
    P = Params.paper(0.2, 0.7)
    out = args.out
    res = {}
    for name, build in (("orbit-grid", lambda: orbit_cycle_map(P, "internal", sizes=(8, 11), check_points=8)),
                        ("atlas", lambda: atlas_cycle_map(ROOT / "results" / "atlases" / "internal_offset_rotation.nc",
                                                          P, check_points=8)),
                        ("first-order", lambda: first_order_cycle_map(P, "internal", sizes=(6, 7), check_points=8))):
        t0 = time.perf_counter()
        m = build()
        res[name] = {"error": m.error, "grid_sizes": [len(g) for g in m.grid], "family": type(m.family).__name__,
                     "box": {n: [lo, hi] for n, lo, hi in zip(m.family.names, m.family.lower, m.family.upper)},
                     "wall_s": time.perf_counter() - t0}
        log(f"{name}: dQ_rel {m.error['dQ_rel']:.2e}, dphi_rel {m.error['dphi_rel']:.2e} "
            f"({res[name]['wall_s']:.1f} s)")
        if name == "orbit-grid":
            m.save(out / "internal_rho0.2_eps0.7")
    return write_json(out / "errors.json", res)


#: The script: one product (the maps and their measured errors; no figure).
SCRIPT = ProblemScript(name="plan_cycle_maps", description=__doc__.split("\n")[0],
                       steps=(Step("cyclemaps", compute, None),),
                       default_out=ROOT / "results" / "planning" / "cyclemaps")


def main(argv=None) -> int:
    """Build and store the maps; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
