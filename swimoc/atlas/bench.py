"""Benchmark hooks for ``benchmarks/run.py``: atlas throughput.

* :func:`orbit_points_per_s`: full periodic orbits of the external swimmer
  (spectral solver) per second through the atlas runner (worker start-up,
  chunking, journaling and netCDF assembly included).
* :func:`first_order_points_per_s`: vectorised first-order evaluators
  (:mod:`swimoc.atlas.fast`) per second on one core.
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import numpy as np

from swimoc.registry import Registry

__all__ = ["orbit_points_per_s", "first_order_points_per_s", "orbit_sweep_definition"]


def orbit_sweep_definition(n: int, *, chunk_points: int = 128, nodes: int = 10, n_time: int = 256):
    """An external-swimmer sinusoid sweep of about ``n`` orbit points (10 eps values x n/10 amplitudes)."""
    from swimoc.atlas.definition import parse_definition

    if int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    n_eps = 10 if n >= 10 else 1
    n_amp = max(1, int(round(n / n_eps)))
    return parse_definition({
        "atlas": {"name": "bench_orbits", "swimmer": "external", "drive": "angle", "evaluators": ["orbit"]},
        "physics": {"rho": 0.15},
        "gait": {"family": "sinusoid"},
        "resolution": {"nodes": nodes, "n_time": n_time},
        "axes": {"eps": {"start": 0.1, "stop": 2.0, "num": n_eps, "spacing": "log"},
                 "amplitude": {"start": 0.1, "stop": 8.0, "num": n_amp}},
        "run": {"chunk_points": chunk_points},
    })


def orbit_points_per_s(workers: int = 2, n: int = 2000, *, scheduler: str | None = None) -> float:
    """Full periodic orbits (external swimmer, sinusoids) per second, end to end.

    Parameters
    ----------
    workers : int
        Local worker processes (0: in this process).
    n : int
        About how many points (10 Machin numbers x n/10 amplitudes; nodes 10,
        256 time samples).
    scheduler : str, optional
        Dask scheduler address instead of local workers.

    Returns
    -------
    float
        Points per second of wall time, pool start-up and netCDF writing included.
    """
    from swimoc.atlas.runner import RunOptions, run_sweep

    defn = orbit_sweep_definition(n)
    with tempfile.TemporaryDirectory(prefix="swimoc-bench-") as tmp:
        t0 = time.perf_counter()
        s = run_sweep(defn, Path(tmp) / "bench.nc", RunOptions(workers=workers, scheduler=scheduler,
                                                                progress=False))
        wall = time.perf_counter() - t0
    if not s.complete or s.points_failed:
        raise RuntimeError(f"benchmark sweep incomplete: {s}")
    return defn.n_points / wall


def _external_fo_bench(rng, eps, n):
    from swimoc.atlas.fast import external_sinusoid_fo
    from swimoc.params import Params
    from swimoc.theory.external import C

    c = C(Params.paper(0.15, 0.4))
    amp = rng.uniform(0.0, 10.0, n)
    off = rng.uniform(-1.0, 1.0, n)
    return lambda: external_sinusoid_fo(c, eps, amp, off)


def _internal_fo_bench(rng, eps, n):
    from swimoc.atlas.fast import WTable, internal_sinusoid_dphi_fo
    from swimoc.params import Params
    from swimoc.theory.internal import InternalTheory

    table = WTable(InternalTheory(Params.paper(0.2, 0.7)))
    amp = rng.uniform(0.0, 0.7, n)
    off = rng.uniform(-0.8, 0.8, n)
    return lambda: internal_sinusoid_dphi_fo(table, eps, amp, off)


#: Vectorised first-order kernels benchmarked per swimmer family: ``(rng, eps, n) -> run()``.
FIRST_ORDER_KERNELS = Registry("first-order benchmark swimmer", {"external": _external_fo_bench,
                                                                  "internal": _internal_fo_bench})


def first_order_points_per_s(n: int = 1_000_000, *, swimmer: str = "external", repeat: int = 3,
                             seed: int = 0) -> float:
    """Vectorised first-order evaluations per second (one core, best of ``repeat``).

    Parameters
    ----------
    n : int
        Points per evaluation (random sinusoids).
    swimmer : {'external', 'internal'}
        ``external``: ``dQ = eps C (2 pi)^2 A J1(A) (cos o, sin o)`` (both
        components); ``internal``: ``dphi`` by Gauss-Chebyshev quadrature on a
        tabulated ``W(alpha)`` (the one-off table build, ~30 ms, is excluded).
        The kernels are :data:`FIRST_ORDER_KERNELS`.
    repeat : int
    seed : int

    Returns
    -------
    float
        Points per second.
    """
    if int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    build = FIRST_ORDER_KERNELS[FIRST_ORDER_KERNELS.check(swimmer, "swimmer")]
    rng = np.random.default_rng(seed)
    eps = rng.uniform(0.05, 2.0, int(n))
    run = build(rng, eps, int(n))
    best = math.inf
    for _ in range(max(1, int(repeat))):
        t0 = time.perf_counter()
        out = run()
        best = min(best, time.perf_counter() - t0)
    if not np.all(np.isfinite(out)):
        raise RuntimeError("first-order benchmark produced non-finite values")
    return int(n) / best
