"""swimoc benchmarks: prints one ``name: value unit`` line per figure.

Run:  python benchmarks/run.py           (full, ~10 min)
      python benchmarks/run.py --quick   (a few minutes)
      python benchmarks/run.py --only external.orbit_ms_per_gait

Timings are wall-clock medians over repetitions after set-up (model building
and CasADi function generation are excluded and reported separately where
relevant).  Figures of layers that are not installed are skipped with a note
on stderr.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from typing import Callable

import numpy as np


def _median_time(fn: Callable[[], object], repeat: int) -> float:
    fn()  # warm-up (builds caches)
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def bench_external(quick: bool) -> list[tuple[str, float, str]]:
    from swimoc import ExternalSwimmer, Params, Sinusoid, periodic_orbit, simulate, velocity_modulated

    p = Params.paper(0.15, 0.4)
    t0 = time.perf_counter()
    model = ExternalSwimmer(p, "angle")
    setup = time.perf_counter() - t0
    gaits = [Sinusoid(a) for a in (0.5, 1.0, 2.0, 4.0, 6.0)] + [velocity_modulated(1.0, 0.5)]
    rep = 5 if quick else 20
    orbit = np.mean([_median_time(lambda g=g: periodic_orbit(model, g), rep) for g in gaits])
    torque_model = ExternalSwimmer(p, "torque")
    orbit_t = _median_time(lambda: periodic_orbit(torque_model, Sinusoid(2.0)), rep)
    steps = 100
    step = _median_time(lambda: simulate(model, Sinusoid(1.0), periods=2, steps_per_period=steps), 3) / 2
    return [
        ("external.model_setup_ms", setup * 1e3, "ms"),
        ("external.orbit_ms_per_gait", orbit * 1e3, "ms"),
        ("external.orbit_torque_drive_ms_per_gait", orbit_t * 1e3, "ms"),
        ("external.timestep_ms_per_period", step * 1e3, f"ms ({steps} Radau-3 steps)"),
    ]


def bench_internal(quick: bool) -> list[tuple[str, float, str]]:
    from swimoc import InternalSwimmer, Params, Sinusoid, periodic_orbit, simulate

    p = Params.paper(0.2, 0.7)
    model = InternalSwimmer(p, "angle")
    gaits = [Sinusoid(1.0), Sinusoid(0.8, offset=-0.3), Sinusoid(1.4)]
    rep = 3 if quick else 10
    orbit = np.mean([_median_time(lambda g=g: periodic_orbit(model, g), rep) for g in gaits])
    steps = 100
    step = _median_time(lambda: simulate(model, Sinusoid(1.0), periods=2, steps_per_period=steps), 3) / 2
    return [
        ("internal.orbit_ms_per_gait", orbit * 1e3, "ms"),
        ("internal.timestep_ms_per_period", step * 1e3, f"ms ({steps} Radau-3 steps)"),
    ]


def bench_ocp(quick: bool) -> list[tuple[str, float, str]]:
    try:
        from swimoc.ocp import bench
    except ImportError as exc:
        print(f"skip ocp: {exc}", file=sys.stderr)
        return []
    out = []
    for name, hook in (("external_thrust", bench.benchmark_external_thrust),
                       ("internal_turn", bench.benchmark_internal_turn)):
        r = hook()
        if not r["success"]:
            print(f"ocp.{name}: solve failed ({r['return_status']})", file=sys.stderr)
        out.append((f"ocp.{name}_s", r["wall_s"], f"s (build {r['build_s']:.2f} s, start {r['start_used']})"))
        out.append((f"ocp.{name}_iterations", r["iterations"], "IPOPT iterations"))
        out.append((f"ocp.{name}_nlp_variables", r["nlp_variables"], "variables"))
        out.append((f"ocp.{name}_nlp_constraints", r["nlp_constraints"], "constraints"))
    return out


def bench_atlas(quick: bool) -> list[tuple[str, float, str]]:
    try:
        from swimoc.atlas import bench
    except ImportError as exc:
        print(f"skip atlas: {exc}", file=sys.stderr)
        return []
    n = 400 if quick else 2000
    return [
        ("atlas.orbit_points_per_s", bench.orbit_points_per_s(workers=2, n=n), "points/s (2 workers)"),
        ("atlas.first_order_points_per_s", bench.first_order_points_per_s(), "points/s"),
    ]


def bench_nonlinear(quick: bool) -> list[tuple[str, float, str]]:
    from swimoc.physics.nonlinear.bench import orbit_figures

    return orbit_figures(quick)


GROUPS = {"external": bench_external, "internal": bench_internal, "ocp": bench_ocp, "atlas": bench_atlas,
          "nonlinear": bench_nonlinear}


def main(argv=None) -> int:
    """Run the benchmarks and print ``name: value unit`` lines."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions and smaller sweeps")
    ap.add_argument("--only", nargs="*", default=None, help=f"groups to run, among {sorted(GROUPS)}")
    args = ap.parse_args(argv)
    groups = args.only or list(GROUPS)
    for g in groups:
        if g not in GROUPS:
            ap.error(f"unknown group {g!r}; choose from {sorted(GROUPS)}")
    for g in groups:
        print(f"# {g}", file=sys.stderr, flush=True)
        for name, value, unit in GROUPS[g](args.quick):
            v = f"{value:.4g}" if isinstance(value, float) else str(value)
            print(f"{name}: {v} {unit}".rstrip(), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
