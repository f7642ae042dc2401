"""Lateral steering of the external swimmer: the unregularised problem, and its well-posed bandwidth limit.

Physics
-------
Paper, Section 3.2 (Fig. 3): with the mean beat axis fixed (mean phi = 0), a
torque ``|tau~| <= tau_max`` moves the swimmer sideways (+e2) only through an
asymmetric beat.  rho = 0.15, eps = 0.4, tau_max = the peak torque of
``phi = sin 2 pi t`` (2.468), 8 tail modes.

Question
--------
1. Is the lateral problem with the torque bound alone well posed?  The
   transcription needs a torque-rate limit ``TorqueRate(ramp)`` (a full swing
   takes at least ``ramp`` of the period).  We let ``ramp -> 0``, refine the
   mesh with it (``K >= 2 / ramp`` intervals, so one ramp spans at least two
   intervals), warm-start each step from the last and watch the objective.
2. The well-posed version: the rate bound as an explicit *actuator* limit
   (bandwidth ``~ 1 / ramp``).  The same table is then the trade-off curve
   "lateral displacement per period vs actuator rate limit".

Run (from the project root; a few minutes, the finest step dominates)::

    python problems/external_lateral_bandwidth.py
    python problems/external_lateral_bandwidth.py --plot-only

Writes ``results/external_lateral/bandwidth.{npz,json,png}``.

Expect: the objective keeps growing as the ramp shrinks (0.00619, 0.00927,
0.01099, 0.01163, 0.01211 at ramp 0.2, 0.1, 0.05, 0.03, 0.02; still +4 % in
the last step) while the NLP becomes ever harder (12-34 IPOPT iterations up to
ramp 0.03, 234 at 0.02; issue #8: ramp 0.01 at K = 200 did not converge in
1500): no optimum of the unregularised problem is reported, only the
bandwidth-limited one at each stated ramp.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from swimoc.products import ProblemScript, Step

ROOT = Path(__file__).resolve().parents[1]
RAMPS = (0.2, 0.1, 0.05, 0.03, 0.02)


def run(out: Path, ramps=RAMPS, nodes: int = 8) -> Path:
    """Solve the lateral problem at each ramp (warm-started continuation) and store the table."""
    from swimoc import Params
    from swimoc.io import save_arrays
    from swimoc.ocp import GaitOCP
    from swimoc.ocp.options import DirectCollocation, TorqueRate
    from swimoc.registry import reference_torque

    p = Params.paper(0.15, 0.4)
    base = GaitOCP("external", p, "lateral", tau_max=reference_torque("external", p), nodes=nodes, sense=1)
    rows, prev = [], None
    for ramp in ramps:
        K = max(40, int(math.ceil(2.0 / ramp)))
        t0 = time.perf_counter()
        res = replace(base, torque_rate=TorqueRate(ramp=ramp)).solve(
            DirectCollocation(intervals=K), start="auto" if prev is None else "modulated", warm=prev)
        wall = time.perf_counter() - t0
        row = {"ramp": ramp, "intervals": K, "success": bool(res.success), "status": str(res.return_status),
               "objective": float(res.objective_value),
               "resimulated": float(res.resimulated.get("objective", math.nan)),
               "iterations": int(res.iterations), "wall_s": wall, "torque_peak": float(res.torque_max),
               "problem_solved": str(res.problem_solved)}
        rows.append(row)
        print(f"ramp {ramp:<5} K {K:<4} {row['status']:<20} objective {row['objective']:.6g} "
              f"(re-simulated {row['resimulated']:.6g}), {row['iterations']} it, {wall:.0f} s", file=sys.stderr)
        if res.success:
            prev = res
    ok = [r for r in rows if r["success"]]
    growing = all(b["objective"] > a["objective"] for a, b in zip(ok, ok[1:]))
    meta = {"problem": base.to_dict(), "rows": rows,
            "unregularised_well_posed": False if growing else None,
            "note": ("lateral objective vs actuator torque-rate limit (ramp = shortest full swing, in periods), "
                     "mesh refined with the ramp (K >= 2/ramp), each step warm-started from the last. "
                     + ("The objective grows at every step as ramp -> 0 (still by a few % at the smallest ramp) "
                        "while the NLP gets much harder (iterations): no optimum of the torque-bound-only problem "
                        "was found or is reported (a supremum may exist; bounded torque bounds the speed); only "
                        "the rate-limited (bandwidth-limited) problem at a stated ramp is solved."
                        if growing else "The objective did not grow at every step: see rows."))}
    arrays = {k: np.array([r[k] for r in rows], dtype=float)
              for k in ("ramp", "intervals", "objective", "resimulated", "iterations", "wall_s", "torque_peak")}
    arrays["success"] = np.array([r["success"] for r in rows])
    return save_arrays(out / "bandwidth.npz", arrays, meta)


def plot(out: Path) -> Path:
    """Draw the trade-off curve from ``bandwidth.npz`` (an Agg figure, no pyplot state)."""
    from swimoc.io import load_arrays
    from swimoc.plotting import new_figure, savefig

    a, meta = load_arrays(out / "bandwidth.npz")
    ok = a["success"].astype(bool)
    fig = new_figure(5.0, 3.6)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(1 / a["ramp"][ok], a["objective"][ok], "o-", label="NLP optimum (local)")
    ax.plot(1 / a["ramp"][ok], a["resimulated"][ok], "x", label="re-simulated")
    for r, k, y in zip(a["ramp"][ok], a["intervals"][ok], a["objective"][ok]):
        ax.annotate(f"K={int(k)}", (1 / r, y), textcoords="offset points", xytext=(4, -10), fontsize=7)
    ax.set_xlabel("actuator rate limit 1/ramp (full swings per period)")
    ax.set_ylabel("lateral displacement per period  dQ.e2 / L")
    ax.set_title("External lateral: objective vs torque-rate limit\n"
                 "(still growing at the smallest ramp: no unregularised optimum)", fontsize=9)
    ax.legend(fontsize=8)
    return savefig(fig, out / "bandwidth.png")


def _out(args) -> Path:
    return args.results / "external_lateral" if args.results is not None else args.out


#: The script: the ramp sweep (stored), then its curve (from the store).
SCRIPT = ProblemScript(
    name="external_lateral_bandwidth", description=__doc__.split("\n")[0],
    steps=(Step("bandwidth", lambda a: run(_out(a)), lambda a: plot(_out(a))),),
    default_out=ROOT / "results" / "external_lateral",
    add_arguments=lambda ap: ap.add_argument("--results", type=Path, default=None,
                                             help="results root (--out is then ROOT/external_lateral)"))


def main(argv=None) -> int:
    """Command line: run + store + plot, or ``--plot-only``; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
