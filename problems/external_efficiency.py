"""Most efficient thrust of the externally actuated swimmer (the physical problem, and why it is well posed).

Question
--------
At the torque bound of ``phi = sin(2 pi t)`` and at least the thrust of the best
sinusoid, which periodic torque gives the largest displacement per energy
dissipated per period, and by how much does it beat the sinusoid?  Is the
problem with the torque bound alone well posed (unlike lateral steering)?

Physics
-------
The energy dissipated per period equals the work of the external torque,
``(B/L) eps int tau~ phidot dt = xi_perp omega L^3 E`` with ``E = int tau~ phidot``;
the efficiency is ``thrust / E`` (units ``1/(xi_perp omega L^2)``).  At leading
order ``thrust / E = eps |C| / T0 * <cos phi0>`` weighted by ``phidot0^2``: every
small-amplitude gait has the same efficiency ``eps |C| / T0``, so without a
thrust floor the problem degenerates to the zero gait.  With the floor
(the best sinusoid's thrust) the optimum trades amplitude for stroke
frequency, and it is **smooth** (no switches): the problem solved is the
physical one, ``|tau~| <= tau_max`` and nothing else, by the torque-rate
collocation with the rate unbounded on the meshes K = 20, 40, 80, each
warm-started (``swimoc.ocp.unregularised``; the convergence table is in
``summary.json``).  The ``regularisation`` study solves the same problem with
an actuator rate limit ``TorqueRate(ramp)`` for ramps 0.3 ... 0.05 (the same thrust floor): the value
rises as the limit loosens and reaches the physical optimum once the limit
is inactive (ramp below ``2 tau_max / peak rate`` ~ 0.18), so the problem is
well posed.  rho = 0.15, eps = 0.4.

Run (from the project root; a few minutes, mostly the study)::

    python problems/external_efficiency.py
    python problems/external_efficiency.py --no-study
    python problems/external_efficiency.py --plot-only

Writes ``results/external_efficiency/`` (summary.json, optimal_gait.npz/.json,
figures; regularisation.npz/.json/.png) and updates ``results/ocp_table.md``.

Expect: a two-stroke smooth gait, efficiency ~0.003857 against ~0.003557 for
the sinusoid (ratio ~1.084), below the leading-order ceiling
eps |C| / T0 ~ 0.00405; the mesh table changes by < 1e-4 relative from K = 40
to 80; the peak torque rate ~28 (a full swing in ~18 % of the period); the
rate-limited values equal it for ramp <= 0.15 and fall below it for ramp >= 0.2.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.products import Step
from swimoc.products.ocp_report import ocp_script
from swimoc.registry import reference_torque

ROOT = Path(__file__).resolve().parents[1]
#: Actuator rate limits of the regularisation study (shortest full swing, in periods).
RAMPS = (0.3, 0.2, 0.15, 0.1, 0.05)


def build(modes: int) -> GaitOCP:
    """The problem: rho = 0.15, eps = 0.4, thrust floor = the best sinusoid's thrust."""
    p = Params.paper(0.15, 0.4)
    return GaitOCP("external", p, "efficiency", tau_max=reference_torque("external", p), nodes=modes)


def compute_regularisation(opts) -> Path:
    """The objective against an actuator rate limit (K >= 40, each warm-started from the previous, tighter limit),
    beside the stored physical optimum: stored in ``regularisation.npz`` (+ JSON metadata)."""
    from swimoc.io import save_arrays
    from swimoc.ocp.options import DirectCollocation, TorqueRate
    from swimoc.products.store import read_json

    phys = read_json(opts.out / "summary.json")
    # the same thrust floor as the physical problem (a tight limit may exclude the sinusoid that defines it)
    base = replace(opts.build(opts.modes), min_thrust=float(phys["baseline"]["min_thrust"]))
    rows, prev = [], None
    for ramp in RAMPS:
        K = max(40, int(math.ceil(2.0 / ramp)))
        t0 = time.perf_counter()
        res = replace(base, torque_rate=TorqueRate(ramp=ramp)).solve(
            DirectCollocation(intervals=K, degree=opts.degree), start="square2", warm=prev, refine=False)
        rate_max = TorqueRate(ramp=ramp).rate_max(base.tau_max)
        peak = float(np.max(np.abs(res.rates))) if res.success else math.nan
        rows.append({"ramp": ramp, "intervals": K, "success": bool(res.success), "status": str(res.return_status),
                     "objective": float(res.objective_value),
                     "resimulated": float(res.resimulated.get("objective", math.nan)),
                     "rate_max": rate_max, "peak_rate": peak, "active": bool(peak >= 0.99 * rate_max),
                     "iterations": int(res.iterations), "wall_s": time.perf_counter() - t0})
        print(f"ramp {ramp:<5} K {K:<4} {res.return_status:<20} objective {res.objective_value:.7g} peak rate "
              f"{peak:.4g} (bound {rate_max:.4g})", file=sys.stderr)
        if res.success:
            prev = res
    J = float(phys["objective_value"])
    peak_phys = max(r.get("peak_rate") or 0.0 for r in phys.get("convergence", [{}]))
    inactive = [r for r in rows if r["success"] and not r["active"]]
    agree = all(abs(r["objective"] - J) <= 1e-4 * J for r in inactive)
    meta = {"problem": base.to_dict(), "rows": rows, "physical_objective": J, "physical_peak_rate": peak_phys,
            "physical_convergence": phys.get("convergence"), "unregularised_well_posed": bool(inactive and agree),
            "note": ("efficiency vs actuator torque-rate limit (ramp = shortest full swing, in periods), K = max(40, "
                     "2/ramp), warm-started from the previous limit; 'active' = the optimum's peak rate reaches the "
                     "bound.  The physical optimum (no limit, summary.json) has peak rate "
                     f"{peak_phys:.4g}: every limit looser than that is inactive and "
                     + ("gives the same objective (within 1e-4): the unregularised problem is well posed, its value "
                        "converges (mesh table in summary.json)." if inactive and agree else
                        "did NOT give the same objective: see rows."))}
    arrays = {k: np.array([r[k] for r in rows], dtype=float)
              for k in ("ramp", "intervals", "objective", "resimulated", "rate_max", "peak_rate", "iterations")}
    arrays["success"] = np.array([r["success"] for r in rows])
    arrays["active"] = np.array([r["active"] for r in rows])
    return save_arrays(opts.out / "regularisation.npz", arrays, meta)


def plot_regularisation(opts) -> Path:
    """The objective against the rate limit, drawn from ``regularisation.npz``."""
    from swimoc.io import load_arrays
    from swimoc.plotting import new_figure, savefig

    a, meta = load_arrays(opts.out / "regularisation.npz")
    ok = a["success"].astype(bool)
    fig = new_figure(5.0, 3.6)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(1 / a["ramp"][ok], a["objective"][ok], "o-", label="rate-limited optimum (K = 40)")
    act = ok & a["active"].astype(bool)
    ax.plot(1 / a["ramp"][act], a["objective"][act], "s", mfc="none", ms=9, label="rate bound active")
    ax.axhline(meta["physical_objective"], color="k", lw=0.8, ls="--",
               label="physical optimum (no rate limit)")
    ax.axvline(meta["physical_peak_rate"] / (2 * meta["problem"]["tau_max"]), color="0.5", lw=0.8, ls=":",
               label="limit = the optimum's peak rate")
    ax.set_xlabel("actuator rate limit 1/ramp (full swings per period)")
    ax.set_ylabel("efficiency  thrust / work")
    ax.set_title("External efficiency: well posed (the limit stops binding)", fontsize=9)
    ax.legend(fontsize=7)
    return savefig(fig, opts.out / "regularisation.png")


SCRIPT = ocp_script("external_efficiency", build, __doc__.split("\n")[0], results_root=ROOT / "results",
                    studies=(Step("regularisation", compute_regularisation, plot_regularisation),))

if __name__ == "__main__":
    sys.exit(SCRIPT.main())
