"""Closed-loop steering of the internal swimmer under the Brownian noise of its cargo (issue #13, item 4).

Physics
-------
Internal swimmer, rho = 0.2, eps = 0.7, joint-torque bound = peak torque of
alpha = 0.8 sin 2 pi t.  The cargo (a = 5 um, so L = 25 um) diffuses in water
at 298.15 K (mu = 0.890 mPa s): D_r = kT/(8 pi mu a^3) = 1.47e-3 rad^2/s,
D_t = kT/(6 pi mu a) = 4.9e-14 m^2/s, i.e. 1.47e-4 rad^2 and 7.9e-6 L^2 per
period at 10 Hz; Euler-Maruyama on the pose of the full-model simulation.
The target (-2, 0.2) lies AHEAD of the swimmer (it swims towards -x: dQ_x < 0)
and is reached without a loop; targets behind it need a turn of radius
|dQ| / |dphi| ~ 2.6 L (a loop of ~16 L, ~10^4 cycles) and are not studied here.

Question
--------
Does a closed loop end within 0.05 L of the target in >= 90 % of 20 seeds,
where the open-loop plan misses?  Controller: the pursuit law of
``swimoc.planning.feedback`` (turn-then-cruise candidates on the cycle maps of
the planning family's extreme gaits at the torque bound, decisions every k = 5
cycles and every cycle within 0.3 L, actuation off near the target while no
candidate comes within 0.03 L, stop on arrival, give up after twice the
nominal cycles).  Beside it, the budget that limits any controller (measured):
turn rate vs rotational diffusion, the direction cone (and the ~16 deg
artefact of a joint-angle jump), translational spread on the final approach,
and the pursuit law's success rates on a cheap cycle-map plant with each noise
alone (step ``surrogate``, ``--surrogate-seeds`` seeds, stored in
``surrogate.json`` and merged into the main JSON when present).

Run (from the project root; ~30-40 minutes on 2 shared cores)::

    nice python problems/plan_closed_loop.py [--seeds 20] [--k 5] [--surrogate-seeds 40]
    nice python problems/plan_closed_loop.py --only surrogate      # the two steps may run side by side
    nice python problems/plan_closed_loop.py --only closed_loop
    python problems/plan_closed_loop.py --plot-only

Writes ``results/planning/closed_loop/closed_loop.{npz,json,png}``.  The
previous study's receding-horizon (NLP re-plan every 20 cycles) numbers are
carried over into ``replan_previous`` when the old JSON is present.

Expect (measured, 20 seeds, k = 5, 16 steps per period; see the JSON): the
open loop never ends within 0.05 L (median miss 0.47 L); the pursuit law
arrives in 3 of 20 (15 %; the previous NLP re-plan every 20 cycles: 1 of 20),
far below 90 %.  Budget: turn rate u = 5.0e-4 rad/cycle, so the heading is
uncontrollable for 2 D_r / u^2 = 1170 cycles against a 1270-cycle trip
(heading std 0.61 rad over the trip, lateral std 0.71 L from it); over the
last 0.3 L the translational spread alone is 0.055 L > tol while the
direction cone (+-4.7 deg with alpha continuous; the ~16 deg of an offset
gait is an alpha-jump artefact, 2.6 deg with a smooth ramp) corrects 0.024 L.
On the cycle-map plant (40 seeds) the same law reaches 25 % with both
noises, 12 % with rotational diffusion alone, 62 % with translational alone;
with the OCP optima as a richer library (cruise 2.5e-3 L and turn 7.1e-4 rad
per cycle: 2 D_r / u^2 = 580 of 800 cycles) 10 % (15 %, 62 %) -- faster
gaits do not close the gap.  Results in ``surrogate.json``.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from swimoc.io import load_arrays, save_arrays
from swimoc.params import Params
from swimoc.planning import plan
from swimoc.planning.budget import alpha_jump_artefact, noise_budget, surrogate_rates
from swimoc.planning.closed_loop import closed_loop_trials
from swimoc.planning.execute import Noise
from swimoc.planning.feedback import PursuitOptions
from swimoc.planning.library import sine_library
from swimoc.planning.plot import plot_fan
from swimoc.planning.problem import Target
from swimoc.products import ProblemScript, Step, stderr_logger

ROOT = Path(__file__).resolve().parents[1]
TARGET = (-2.0, 0.2)

log = stderr_logger("plan_closed_loop")


def _setup():
    """Swimmer parameters, the cargo noise and the gait library of the study."""
    P = Params.paper(0.2, 0.7)
    return P, Noise.from_cargo(5e-6, 25e-6, 10.0, 298.15), sine_library(P)


def _previous_replan(path: Path):
    """The receding-horizon summary of the previous study (if its JSON holds one)."""
    try:
        old = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    res = old.get("results", {})
    if res.get("controller", "replan") != "replan":
        return old.get("replan_previous")
    if "success_rate" not in res:
        return None
    return {"success_rate": res["success_rate"], "trials": res["trials"], "k": old.get("k"),
            "position_error_median": res.get("position_error_median"),
            "position_error_max": res.get("position_error_max"),
            "provenance": old.get("provenance", {}).get("git_commit"),
            "note": "receding horizon (NLP re-plan every k cycles), previous run of this script"}


def _ocp_library(P):
    """The OCP gait library (None if not stored): the rate-limited internal optima pinned in
    ``results/planning/library_gaits/`` (commit 81d2950).  Every library gait starts and switches at
    alpha = 0; the physical turn optimum in ``results/internal_turn`` keeps alpha in [-1.2, -0.23] and
    cannot join such a library without a joint-angle jump (results/README.md, "Steering under cargo noise")."""
    from swimoc.planning.library import ocp_library

    files = {k: ROOT / "results" / "planning" / "library_gaits" / f"internal_{k}_rate_limited.npz"
             for k in ("thrust", "turn")}
    if not all(f.exists() for f in files.values()):
        return None, files
    return ocp_library(P, files["thrust"], files["turn"]), files


def compute_surrogate(args) -> Path:
    """The pursuit law on the cycle-map plant: success rates with both noises and each alone.

    For the planning family's extreme gaits (top-level keys) and, when the OCP
    optima are stored, for those (``ocp_optimal``: faster cruise and turn).
    """
    from swimoc.provenance import provenance

    P, noise, lib = _setup()
    opts = PursuitOptions(k=args.k)
    rates = surrogate_rates(lib, P, Target(*TARGET), noise, range(args.surrogate_seeds), 0.05, opts)
    log(f"surrogate (sine library): {rates}")
    ocp, files = _ocp_library(P)
    if ocp is not None:
        o = surrogate_rates(ocp, P, Target(*TARGET), noise, range(args.surrogate_seeds), 0.05, opts)
        o.update(library={k: v for k, v in ocp.to_dict().items() if k != "entries"},
                 entries=[{k: v for k, v in e.items() if k != "gait"} for e in ocp.to_dict()["entries"]],
                 budget=noise_budget(ocp, noise, math.hypot(*TARGET), 0.05, opts.r_near),
                 source=[str(f.relative_to(ROOT)) for f in files.values()])
        rates["ocp_optimal"] = o
        log(f"surrogate (OCP optima): {o}")
    rates["options"] = opts.to_dict()
    rates["provenance"] = provenance()
    args.out.mkdir(parents=True, exist_ok=True)
    side = args.out / "surrogate.json"
    side.write_text(json.dumps(rates, indent=1))
    log(f"surrogate -> {side}")
    return side


def compute(args) -> Path:
    """Plan, measure the budget, run the pursuit and open-loop trials under noise, store ``closed_loop.*``."""
    out = args.out / "closed_loop.npz"
    previous = _previous_replan(args.out / "closed_loop.json")
    P, noise, lib = _setup()
    pl = plan("internal", P, TARGET)
    log(f"plan: {pl.cycles} cycles ({pl.message}); noise {noise}")
    opts = PursuitOptions(k=args.k)
    budget = {"analytic": noise_budget(lib, noise, math.hypot(*TARGET), 0.05, opts.r_near),
              "alpha_jump": alpha_jump_artefact(P)}
    log(f"budget: {budget}")
    res = closed_loop_trials(pl, noise, args.k, range(args.seeds), 0.05, args.steps_per_period,
                             controller="pursuit", library=lib, pursuit_options=opts)
    log(f"closed loop: success {res['success_rate']:.0%}, median error {res['position_error_median']:.3g} L; "
        f"open loop: success {res['open_loop']['success_rate']:.0%}, "
        f"median {res['open_loop']['position_error_median']:.3g} L")
    side = args.out / "surrogate.json"
    if side.exists():  # written by the surrogate step (same target, noise and options)
        budget["surrogate"] = json.loads(side.read_text())
    closed, opened = res.pop("paths"), res.pop("open_paths")
    arrays = {"predicted": pl.predicted_path}
    arrays.update({f"closed_{i}": p for i, p in enumerate(closed)})
    arrays.update({f"open_{i}": p for i, p in enumerate(opened)})
    meta = {"target": {"x": TARGET[0], "y": TARGET[1], "phi": None}, "target_side": "ahead (dQ_x < 0)",
            "rho": P.rho, "tol": 0.05,
            "noise": noise.to_dict(), "noise_dimensional": {"a": 5e-6, "L": 25e-6, "frequency": 10.0,
                                                            "temperature": 298.15, "mu": 0.890e-3},
            "k": args.k, "steps_per_period": args.steps_per_period, "plan": pl.summary(), "results": res,
            "budget": budget, "replan_previous": previous, "title": ""}
    return save_arrays(out, arrays, meta)


def plot(args) -> Path:
    """Draw the fan of paths from ``closed_loop.npz``."""
    arrays, meta = load_arrays(args.out / "closed_loop.npz")
    n = meta["results"]["trials"]
    closed = [arrays[f"closed_{i}"] for i in range(n)]
    opened = [arrays[f"open_{i}"] for i in range(n) if f"open_{i}" in arrays]
    r = meta["results"]
    meta["title"] = (f"{n} seeds, {r.get('controller', 'replan')} k = {meta['k']}: closed loop within 0.05 L in "
                     f"{r['success_rate']:.0%} (median {r['position_error_median']:.2g} L), open loop "
                     f"{r['open_loop']['success_rate']:.0%} (median {r['open_loop']['position_error_median']:.2g} L)")
    return plot_fan(closed, opened, arrays["predicted"], meta, args.out / "closed_loop.png")


def _add_arguments(ap) -> None:
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--k", type=int, default=5)
    ap.add_argument("--steps-per-period", type=int, default=16)
    ap.add_argument("--surrogate-seeds", type=int, default=40)


#: The script: the cheap-plant rates (stored), then the trials (stored) and the fan (from the store).
SCRIPT = ProblemScript(name="plan_closed_loop", description="Closed loop vs open loop under cargo Brownian noise.",
                       steps=(Step("surrogate", compute_surrogate, None), Step("closed_loop", compute, plot)),
                       default_out=ROOT / "results" / "planning" / "closed_loop", add_arguments=_add_arguments)


def main(argv=None) -> int:
    """Compute (unless --plot-only), store and draw the closed-loop fan; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
