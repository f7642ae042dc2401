"""Closed-loop steering of the internal swimmer under the Brownian noise of its cargo (issue #13, item 4).

Physics
-------
Internal swimmer, rho = 0.2, eps = 0.7, gaits and planner as in
``problems/plan_targets.py``.  The cargo (a = 5 um, so L = 25 um) diffuses in
water at 298.15 K (mu = 0.890 mPa s): D_r = kT/(8 pi mu a^3) = 1.47e-3 rad^2/s,
D_t = kT/(6 pi mu a) = 4.9e-14 m^2/s, i.e. 1.47e-4 rad^2 and 7.9e-6 L^2 per
period at 10 Hz; Euler-Maruyama on the pose of the full-model simulation.
The swimmer's steering authority under the torque bound is small: at most
~5e-4 rad per period (turning radius ~2.7 L) against a heading diffusion of
sqrt(2 D_r n) -- noise wins over control for n < ~1200 periods.

Question
--------
The open-loop plan to a target ~2 L away drifts off; does a receding-horizon
controller re-planning every k = 20 cycles from the measured pose (warm
started; closest-approach re-plans when the target can no longer be reached
without a loop) end within 0.05 L of the target in >= 90 % of 20 seeds?

Run (from the project root; ~10 minutes on 2 cores)::

    python problems/plan_closed_loop.py [--seeds 20] [--k 20]
    python problems/plan_closed_loop.py --plot-only

Writes ``results/planning/closed_loop/closed_loop.{npz,json,png}``.

Expect (measured, 20 seeds, k = 20, 16 steps per period): the open loop misses
by 0.18-1.07 L (median 0.43 L, none within 0.05 L); the closed loop ends closer
(median 0.19 L) but, with this little steering authority against this noise,
only 1 of 20 seeds within 0.05 L -- issue #13's ">= 90 %" is NOT met.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from swimoc.io import load_arrays, save_arrays
from swimoc.params import Params
from swimoc.planning import plan
from swimoc.planning.closed_loop import closed_loop_trials
from swimoc.planning.execute import Noise
from swimoc.planning.plot import plot_fan
from swimoc.products import ProblemScript, Step, stderr_logger

ROOT = Path(__file__).resolve().parents[1]
TARGET = (-2.0, 0.2)


log = stderr_logger("plan_closed_loop")


def compute(args) -> Path:
    """Plan, run the closed- and open-loop trials under noise, store ``closed_loop.npz/.json``."""
    out = args.out / "closed_loop.npz"
    P = Params.paper(0.2, 0.7)
    noise = Noise.from_cargo(5e-6, 25e-6, 10.0, 298.15)
    pl = plan("internal", P, TARGET)
    log(f"plan: {pl.cycles} cycles ({pl.message}); noise {noise}")
    res = closed_loop_trials(pl, noise, args.k, range(args.seeds), 0.05, args.steps_per_period)
    log(f"closed loop: success {res['success_rate']:.0%}, median error {res['position_error_median']:.3g} L; "
        f"open loop: success {res['open_loop']['success_rate']:.0%}, "
        f"median {res['open_loop']['position_error_median']:.3g} L")
    closed, opened = res.pop("paths"), res.pop("open_paths")
    arrays = {"predicted": pl.predicted_path}
    arrays.update({f"closed_{i}": p for i, p in enumerate(closed)})
    arrays.update({f"open_{i}": p for i, p in enumerate(opened)})
    meta = {"target": {"x": TARGET[0], "y": TARGET[1], "phi": None}, "rho": P.rho, "tol": 0.05,
            "noise": noise.to_dict(), "noise_dimensional": {"a": 5e-6, "L": 25e-6, "frequency": 10.0,
                                                            "temperature": 298.15, "mu": 0.890e-3},
            "k": args.k, "steps_per_period": args.steps_per_period, "plan": pl.summary(), "results": res,
            "title": ""}
    return save_arrays(out, arrays, meta)


def plot(args) -> Path:
    """Draw the fan of paths from ``closed_loop.npz``."""
    arrays, meta = load_arrays(args.out / "closed_loop.npz")
    n = meta["results"]["trials"]
    closed = [arrays[f"closed_{i}"] for i in range(n)]
    opened = [arrays[f"open_{i}"] for i in range(n) if f"open_{i}" in arrays]
    r = meta["results"]
    meta["title"] = (f"{n} seeds, k = {meta['k']}: closed loop within 0.05 L in {r['success_rate']:.0%} "
                     f"(median {r['position_error_median']:.2g} L), open loop {r['open_loop']['success_rate']:.0%} "
                     f"(median {r['open_loop']['position_error_median']:.2g} L)")
    return plot_fan(closed, opened, arrays["predicted"], meta, args.out / "closed_loop.png")


def _add_arguments(ap) -> None:
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--k", type=int, default=20)
    ap.add_argument("--steps-per-period", type=int, default=16)


#: The script: the trials (stored), then the fan (from the store).
SCRIPT = ProblemScript(name="plan_closed_loop", description="Closed loop vs open loop under cargo Brownian noise.",
                       steps=(Step("closed_loop", compute, plot),),
                       default_out=ROOT / "results" / "planning" / "closed_loop", add_arguments=_add_arguments)


def main(argv=None) -> int:
    """Compute (unless --plot-only), store and draw the closed-loop fan; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
