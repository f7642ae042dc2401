"""Benchmark figures of the nonlinear tail (``benchmarks/run.py --only nonlinear``).

``nonlinear.orbit_s``: wall time of one periodic orbit of the angle-driven
external swimmer (phi = sin 2 pi t, rho = 0.15, eps = 10) to 1e-4 relative,
*cold*: building the model and the mapped collocation solver, the Newton
solve, and the coarser second solve of the error estimate (which must itself
be <= 1e-4).  The error against a fine reference (12 modes, 64 intervals) is
reported beside it, and the warm time (solver already built, e.g. the next
gait of a sweep).
"""

from __future__ import annotations

import statistics
import time

__all__ = ["orbit_figures"]


def orbit_figures(quick: bool = False, modes: int = 7, intervals: int = 18) -> list[tuple[str, float, str]]:
    """``[(name, value, unit), ...]`` for the nonlinear orbit at eps = 10 (see module docs)."""
    from swimoc.gaits.sinusoid import Sinusoid
    from swimoc.params import Params
    from swimoc.physics.nonlinear.external import NonlinearExternalSwimmer
    from swimoc.physics.nonlinear.orbit import mapped_collocation_orbit, nonlinear_orbit

    p = Params.paper(0.15, 10.0)
    gait = Sinusoid(1.0)
    cold, warm = [], []
    for _ in range(2 if quick else 5):
        t0 = time.perf_counter()
        model = NonlinearExternalSwimmer(p, modes=modes)
        orbit = nonlinear_orbit(model, gait, intervals=intervals)
        cold.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        nonlinear_orbit(model, gait, intervals=intervals)
        warm.append(time.perf_counter() - t0)
    ref = mapped_collocation_orbit(NonlinearExternalSwimmer(p, modes=12), gait, intervals=64)
    err = abs(orbit.dQ[0] - ref.dQ[0]) / abs(ref.dQ[0])
    return [
        ("nonlinear.orbit_s", statistics.median(cold), f"s (eps=10, cold: build + solve + error estimate; "
                                                       f"{modes} modes, {intervals} intervals)"),
        ("nonlinear.orbit_warm_s", statistics.median(warm), "s (solver built)"),
        ("nonlinear.orbit_error_estimate", float(orbit.convergence["error_estimate"]), "relative"),
        ("nonlinear.orbit_error", float(err), "relative (vs 12 modes, 64 intervals)"),
    ]
