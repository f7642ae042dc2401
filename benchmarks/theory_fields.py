"""Benchmark of the internal swimmer's first-order fields W(alpha), V(alpha) on 10^6 angles (vectorised, chunked).

Run:  python benchmarks/theory_fields.py [--quick] [--json]

Replaces the former timed test ``test_vectorised_speed`` (correctness -- vectorised
equals scalar -- is tested in tests/test_theory_internal.py).  Prints one
``name: median unit (min .., max .., n repeats)`` line per figure, as
``benchmarks/run.py`` does (kept in its own file; ``run.py`` belongs to the solvers'
benchmarks), and the ratio of W to V time measured in the same run (absolute times
on a shared machine are noisy).  Interpolant set-up is excluded (done once before
timing).  The old test's budget was 1 s for each of W and V on 10^6 points.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np


def _times(fn, repeat: int) -> list[float]:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def main(argv=None) -> int:
    """Time W and V of :class:`swimoc.theory.internal.InternalTheory` at the paper's rho = 0.2, eps = 1."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    args = ap.parse_args(argv)
    from swimoc.params import Params
    from swimoc.theory.internal import InternalTheory

    th = InternalTheory(Params.paper(0.2, 1.0))
    a = np.linspace(-1.5, 1.5, 1_000_000)
    th.V(a[:10])  # build the interpolants (not timed)
    repeat = 3 if args.quick else 7
    figs = []
    for name, fn in (("theory_internal_W_1e6", lambda: th.W(a)), ("theory_internal_V_1e6", lambda: th.V(a))):
        t = _times(fn, repeat)
        figs.append({"name": name, "median": statistics.median(t), "min": min(t), "max": max(t), "n": repeat,
                     "unit": "s", "help": "W or V on 10^6 angles in [-1.5, 1.5], interpolants built beforehand"})
    figs.append({"name": "theory_internal_V_over_W", "median": figs[1]["median"] / figs[0]["median"],
                 "unit": "ratio", "help": "V time / W time, same run"})
    if args.json:
        json.dump({"figures": figs}, sys.stdout)
        print()
    else:
        for f in figs:
            print(f"# {f['help']}")
            extra = f" (min {f['min']:.3g}, max {f['max']:.3g}, {f['n']} repeats)" if "min" in f else ""
            print(f"{f['name']}: {f['median']:.3g} {f['unit']}{extra}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
