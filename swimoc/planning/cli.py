"""``swimoc plan``: a gait schedule to a target pose, validated by the full model (open / closed loop).

Example::

    swimoc plan internal --rho 0.2 --eps 0.7 --target=-4,0.5,0 --json
    swimoc plan internal --target=-6,0 --obstacle=-3,0.05,0.3 --json
    swimoc plan internal --target=-3,0.3 --noise-cargo 5,25,10 --closed-loop 20 --trials 5 --json

(write ``--target=-4,0.5`` with ``=`` when the first number is negative, or argparse
takes it for an option).
``--json`` prints one object on stdout (keys ``success, planned, reached,
cycles, schedule, predicted_pose, simulated_pose, pose_error,
min_obstacle_clearance, wall_s, closed_loop`` and more); logs go to stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

__all__ = ["add_plan_parser", "run_plan"]



def _floats(text: str, n: tuple, name: str) -> list[float]:
    parts = [s for s in text.split(",") if s.strip()]
    if len(parts) not in n:
        raise argparse.ArgumentTypeError(f"{name} takes {' or '.join(map(str, n))} comma-separated numbers, "
                                         f"got {text!r}")
    try:
        return [float(s) for s in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name}: bad number in {text!r}") from None


def add_plan_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``plan`` subcommand to an argparse ``subparsers`` object (sets ``func=run_plan``)."""
    from swimoc.registry import swimmer_names

    p = subparsers.add_parser(
        "plan", help="plan a gait schedule to a target pose (cycle map + IPOPT), validate by the full model",
        description="Sequence gait cycles (run-length schedule) that take the swimmer from the origin (phi = 0) "
                    "to a target pose, under a torque bound, around keep-out discs; simulate it with the full "
                    "model; optionally under Brownian noise of the cargo, open and closed loop.")
    p.add_argument("swimmer", choices=swimmer_names())
    p.add_argument("--rho", type=float, default=None, help="cargo radius / tail length (default 0.2 internal)")
    p.add_argument("--eps", type=float, default=None, help="Machin number (default 0.7 internal)")
    p.add_argument("--target", required=True, type=lambda s: _floats(s, (2, 3), "--target"),
                   help="X,Y[,PHI] in the lab frame (units of L); without PHI the heading is free "
                        "(write --target=-4,0.5 when X is negative)")
    p.add_argument("--obstacle", action="append", default=[], type=lambda s: _floats(s, (3,), "--obstacle"),
                   metavar="X,Y,R", help="keep-out disc for the cargo (repeatable)")
    p.add_argument("--waypoint", action="append", default=[], type=lambda s: _floats(s, (2,), "--waypoint"),
                   metavar="X,Y", help="pass through this position (repeatable, in order)")
    p.add_argument("--torque-max", "--tau-bound", dest="torque_max", type=float, default=None,
                   help="bound on max |tau~| of every gait (default: peak torque of alpha = 0.8 sin 2 pi t / "
                        "phi = sin 2 pi t)")
    p.add_argument("--objective", choices=("cycles", "energy"), default="cycles")
    p.add_argument("--cycles", type=int, default=None, help="total cycles M for --objective energy")
    p.add_argument("--segments", type=int, default=3, help="gait runs per leg (default 3)")
    p.add_argument("--noise-dr", type=float, default=0.0, help="rotational diffusion D_r [rad^2 per period]")
    p.add_argument("--noise-dt", type=float, default=0.0, help="translational diffusion D_t [L^2 per period]")
    p.add_argument("--noise-cargo", type=lambda s: _floats(s, (3, 4), "--noise-cargo"), default=None,
                   metavar="A_UM,L_UM,F_HZ[,T_K]", help="cargo noise from a [um], L [um], frequency [Hz], T [K] "
                   "(water, Stokes-Einstein-Debye); overrides --noise-dr/--noise-dt")
    p.add_argument("--closed-loop", type=int, default=None, metavar="K",
                   help="receding-horizon control under the noise, re-planning every K cycles")
    p.add_argument("--controller", choices=("replan", "pursuit"), default="replan",
                   help="closed-loop controller: NLP re-plan every K cycles (default) or the pursuit feedback "
                        "law on the cycle map deciding every K cycles and stopping on arrival")
    p.add_argument("--trials", type=int, default=5, help="closed-loop seeds (default 5)")
    p.add_argument("--tol", type=float, default=0.05, help="closed-loop success radius [L] (default 0.05)")
    p.add_argument("--seed", type=int, default=0, help="noise seed (closed loop: first of --trials seeds)")
    p.add_argument("--steps-per-period", type=int, default=32, help="time steps per period of the simulation")
    p.add_argument("--no-simulate", action="store_true", help="plan only (no full-model simulation)")
    p.add_argument("--thermal-noise", action="store_true",
                   help="with --swimmer: the cargo's Brownian noise at the swimmer's own temperature "
                        "(overrides --noise-dr/--noise-dt)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    from swimoc.cli_common import add_swimmer_file_arg

    add_swimmer_file_arg(p)
    p.set_defaults(func=run_plan)
    return p


def _finite(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    return x


def run_plan(args) -> int:
    """Run ``swimoc plan`` from parsed arguments; returns the exit status (0 planned, 1 planner failure)."""
    from swimoc.params import Params
    from swimoc.planning import PlanOptions, plan
    from swimoc.planning.execute import Noise

    from swimoc.cli_common import swimmer_from_args

    t0 = time.perf_counter()
    sw = swimmer_from_args(args)
    if sw is not None:
        if args.rho is not None or args.eps is not None:
            raise ValueError(f"--swimmer fixes the physical parameters; drop --{'rho' if args.rho is not None else 'eps'}")
        params = sw.params
    else:
        from swimoc.registry import swimmer

        rho0, eps0 = swimmer(args.swimmer).paper_params
        params = Params.paper(args.rho if args.rho is not None else rho0,
                              args.eps if args.eps is not None else eps0)
    if args.thermal_noise and (sw is None or sw.temperature is None):
        raise ValueError("--thermal-noise needs --swimmer FILE.toml with a temperature")
    if args.closed_loop is not None and args.closed_loop < 1:
        raise ValueError(f"--closed-loop K must be >= 1, got {args.closed_loop}")
    if args.trials < 1:
        raise ValueError(f"--trials must be >= 1, got {args.trials}")
    if args.thermal_noise:
        noise = Noise.from_cargo(sw.cargo_radius, sw.tail_length, sw.frequency, sw.temperature, sw.viscosity)
    elif args.noise_cargo is not None:
        a, L, f = args.noise_cargo[:3]
        T = args.noise_cargo[3] if len(args.noise_cargo) == 4 else 298.15
        noise = Noise.from_cargo(a * 1e-6, L * 1e-6, f, T)
    else:
        noise = Noise(args.noise_dr, args.noise_dt)
    opts = PlanOptions(objective=args.objective, cycles=args.cycles, torque_max=args.torque_max,
                       segments=args.segments)
    pl = plan(args.swimmer, params, tuple(args.target), args.obstacle, args.waypoint, opts)
    print(f"swimoc plan: {pl.status}: {pl.message}; {pl.cycles} cycles, planned in {pl.wall_s:.2f} s",
          file=sys.stderr)
    out = {"success": bool(pl.success), "planned": bool(pl.success), "status": pl.status, "message": pl.message,
           "cycles": pl.cycles, "schedule": pl.schedule, "predicted_pose": pl.predicted_pose.tolist(),
           "path_length": pl.path_length(), "torque_bound": pl.torque_max, "plan_wall_s": pl.wall_s,
           "predicted_clearance": pl.predicted_clearance(), "problem": pl.summary()["problem"],
           "relaxed": pl.relaxed, "starts": pl.starts, "cycle_map": pl.cycle_map.to_dict(),
           "transients": None if pl.transients is None else pl.transients.tolist(),
           "simulated_pose": None, "pose_error": None, "min_obstacle_clearance": None, "closed_loop": None,
           "noise": noise.to_dict()}
    if pl.success and not args.no_simulate:
        ex = pl.simulate(noise=noise if noise.active else None, seed=args.seed,
                         steps_per_period=args.steps_per_period)
        tol_pos = 0.02 * pl.path_length()
        reached = ex.pose_error["position"] <= tol_pos and (
            ex.pose_error["heading"] is None or ex.pose_error["heading"] <= 0.05)
        out.update({"simulated_pose": ex.simulated_pose.tolist(), "pose_error": ex.pose_error,
                    "min_obstacle_clearance": ex.min_obstacle_clearance, "max_deviation": ex.max_deviation,
                    "torque_peak": ex.torque_peak, "reproduction": ex.reproduction, "simulate_wall_s": ex.wall_s,
                    "reached": bool(reached), "tolerance": {"position": tol_pos, "heading": 0.05},
                    "success": bool(pl.success and reached)})
        print(f"swimoc plan: simulated pose error {ex.pose_error}", file=sys.stderr)
    if pl.success and args.closed_loop is not None:
        if not noise.active:
            raise ValueError("--closed-loop needs noise (--noise-dr/--noise-dt or --noise-cargo)")
        from swimoc.planning.closed_loop import closed_loop_trials

        cl = closed_loop_trials(pl, noise, args.closed_loop, range(args.seed, args.seed + args.trials), args.tol,
                                args.steps_per_period, controller=args.controller)
        cl.pop("paths", None)
        cl.pop("open_paths", None)
        out["closed_loop"] = cl
    if sw is not None:
        from swimoc.dimensional import dimensional_block

        out["dimensional"] = dimensional_block(sw)
        out["swimmer_table"] = sw.to_table()
    try:
        from swimoc.provenance import provenance

        out["provenance"] = provenance()
    except ImportError:  # pragma: no cover
        pass
    out["wall_s"] = time.perf_counter() - t0
    if args.json:
        print(json.dumps(_finite(out), allow_nan=False))
    else:
        print(f"planned: {pl.success} ({pl.cycles} cycles), predicted pose {pl.predicted_pose.round(4).tolist()}")
        for r in pl.schedule:
            print(f"  {r['cycles']:6d} x {r['gait']}")
        if out["simulated_pose"] is not None:
            print(f"simulated pose {out['simulated_pose']}, error {out['pose_error']}")
        if out["closed_loop"] is not None:
            cl = out["closed_loop"]
            print(f"closed loop ({cl['controller']}, k={cl['k']}): success {cl['success_rate']:.0%} of {cl['trials']}; open loop "
                  f"{cl['open_loop']['success_rate']:.0%}")
    return 0 if pl.success else 1
