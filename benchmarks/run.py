"""swimoc benchmarks: one ``name: median unit (min .., max .., n repeats)`` line per figure.

Run:  python benchmarks/run.py           (full)
      python benchmarks/run.py --quick   (a few minutes)
      python benchmarks/run.py --only external internal --json

Every figure is timed over repeats and printed with its median, min and max
(``--json``: one JSON object with a list of figures on stdout; logs on stderr).
Each figure's help line (``# ...`` before it, ``help`` in JSON) says what it
includes: set-up or not, error estimate, Floquet multipliers, pool start-up.
Figures with a reference print the ratio measured in the same run: the
machine is shared and absolute times are noisy, the ratios are what counts.
The reference for the external orbit is a plain numpy per-harmonic solve
(``benchmarks/reference_external.py``).  Figures of layers that are not
installed are skipped with a note on stderr.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


class Figure(dict):
    """One benchmark figure: name, median, min, max, unit, repeats, help."""


def _fig(name: str, samples, unit: str, help: str, scale: float = 1.0) -> Figure:
    s = [float(v) * scale for v in np.atleast_1d(samples)]
    return Figure(name=name, median=statistics.median(s), min=min(s), max=max(s), unit=unit, repeats=len(s),
                  help=help)


def _ratio(name: str, a: Figure, b: Figure, help: str) -> Figure:
    """Ratio of two figures' medians (spread: min/max over max/min)."""
    return Figure(name=name, median=a["median"] / b["median"], min=a["min"] / b["max"], max=a["max"] / b["min"],
                  unit="x", repeats=min(a["repeats"], b["repeats"]), help=help)


def _times(fn: Callable[[], object], repeat: int, number: int = 1, warm: bool = True) -> list[float]:
    """Seconds per call of ``fn`` over ``repeat`` repeats of ``number`` calls (after one warm-up call)."""
    if warm:
        fn()
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        out.append((time.perf_counter() - t0) / number)
    return out


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _subprocess_s(args: list[str], repeat: int, cwd: str | None = None, env: dict | None = None) -> list[float]:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, *args], env=_env() if env is None else env, cwd=cwd,
                           capture_output=True, text=True)
        out.append(time.perf_counter() - t0)
        if r.returncode != 0:
            raise RuntimeError(f"{' '.join(args)} failed ({r.returncode}): {r.stderr.strip()[-400:]}")
    return out


# --------------------------------------------------------------------------- external swimmer
def bench_external(quick: bool) -> list[Figure]:
    from reference_external import ReferenceExternal  # next to this script (sys.path[0])
    from swimoc import ExternalSwimmer, Params, Sinusoid, periodic_orbit, simulate, velocity_modulated

    try:
        from swimoc.solvers import periodic_orbits
    except ImportError:  # an older swimoc (benchmarking a previous commit)
        periodic_orbits = None

    p = Params.paper(0.15, 0.4)
    rep = 5 if quick else 15
    setup = []
    for i in range(rep):
        q = Params.paper(0.15, 0.4 + 1e-3 * (i + 1))  # a new model each time (nothing cached per model)
        t0 = time.perf_counter()
        m = ExternalSwimmer(q, "angle")
        periodic_orbit(m, Sinusoid(1.0))
        setup.append(time.perf_counter() - t0)
    model = ExternalSwimmer(p, "angle")
    gaits = [Sinusoid(a) for a in (0.5, 1.0, 2.0, 4.0, 6.0)] + [velocity_modulated(1.0, 0.5)]
    ref = ReferenceExternal(model, 256)
    for g in gaits:  # the reference computes the same numbers
        o = periodic_orbit(model, g)
        assert o.discretisation["n_time"] == 256 and o.success, o.discretisation
        assert np.allclose(ref.dQ(g), o.dQ, rtol=1e-10, atol=1e-14), "reference disagrees"
        if hasattr(ref, "dQ_unfactored"):
            assert np.allclose(ref.dQ_unfactored(g), o.dQ, rtol=1e-10, atol=1e-14), "reference disagrees"
    number = 20
    orbit, refs, refs_unf = [], [], []
    # more repeats than the set-up figure: a repeat costs ~0.1 s, and the median of 5 moved by 30 % between runs
    for _ in range(3 * rep):  # interleaved, so that all see the same machine load
        orbit.append(np.mean([_times(lambda g=g: periodic_orbit(model, g), 1, number, warm=False)[0]
                              for g in gaits]))
        refs.append(np.mean([_times(lambda g=g: ref.dQ(g), 1, number, warm=False)[0] for g in gaits]))
        if hasattr(ref, "dQ_unfactored"):
            refs_unf.append(np.mean([_times(lambda g=g: ref.dQ_unfactored(g), 1, number, warm=False)[0]
                                     for g in gaits]))
    f_orbit = _fig("external.orbit_ms_per_gait", orbit, "ms", "one periodic_orbit after set-up (model built, "
                   "transfer matrices cached): drive sampled from the gait, n_time auto (256 here), error estimate, "
                   "peak torque on the 8x grid, Floquet multipliers, OrbitResult with trajectory, model-validity "
                   "warnings (tail deflection, validity map); mean over 6 gaits (5 sinusoids, 1 expression gait)",
                   1e3)
    f_ref = _fig("external.reference_orbit_ms_per_gait", refs, "ms", "benchmarks/reference_external.py: plain "
                 "numpy per-harmonic solve of the same orbits (dQ only; transfer matrices (2 pi i k - A)^-1 B "
                 "factored once per model, as swimoc caches them), same run", 1e3)
    extra_ref = [_fig("external.reference_unfactored_orbit_ms_per_gait", refs_unf, "ms", "the same reference "
                      "re-solving (2 pi i k - A) X_k = B U_k on every call (the reference of earlier runs), same "
                      "run", 1e3)] if refs_unf else []
    torque_model = ExternalSwimmer(p, "torque")
    orbit_t = _times(lambda: periodic_orbit(torque_model, Sinusoid(2.0)), rep, number)
    G = 1000
    bg = [Sinusoid(a) for a in np.linspace(0.1, 8.0, G)]
    if periodic_orbits is not None:
        periodic_orbits(model, bg[:8])
        batch = [G / t for t in _times(lambda: periodic_orbits(model, bg), 3 if quick else 7)]
    else:  # one orbit after another
        batch = [G / t for t in _times(lambda: [periodic_orbit(model, g) for g in bg], 1, warm=False)]
    steps = 100
    step = _times(lambda: simulate(model, Sinusoid(1.0), periods=2, steps_per_period=steps), 3)
    return [
        _fig("external.model_setup_ms", setup, "ms", "new ExternalSwimmer (symbolic DAE, linear core) and its first "
             "orbit (transfer matrices, Floquet multipliers)", 1e3),
        f_orbit, f_ref,
        _ratio("external.orbit_ratio_to_reference", f_orbit, f_ref, "orbit time / reference time (factored "
               "once), same run"),
        *extra_ref,
        _fig("external.orbit_torque_drive_ms_per_gait", orbit_t, "ms", "torque-drive spectral orbit after set-up "
             "(as external.orbit_ms_per_gait), tau~ = 2 sin 2 pi t", 1e3),
        _fig("external.batched_orbits_per_s", batch, "orbits/s", f"periodic_orbits(model, gaits): {G} sinusoids, "
             "one process, n_time auto, dQ/dphi/peak torque/error estimate per gait (without periodic_orbits: "
             "a loop of periodic_orbit)"),
        _fig("external.timestep_ms_per_period", [t / 2 for t in step], "ms", f"Radau-3 time stepping, {steps} steps "
             "per period, 2 periods, error estimate included (a second run at half the steps)", 1e3),
    ]


# --------------------------------------------------------------------------- internal swimmer
def bench_internal(quick: bool) -> list[Figure]:
    from swimoc import InternalSwimmer, Params, Sinusoid, periodic_orbit, simulate

    rep = 3 if quick else 7
    gait = Sinusoid(0.8, offset=-0.3)
    t0 = time.perf_counter()
    model = InternalSwimmer(Params.paper(0.2, 0.7), "angle")
    periodic_orbit(model, gait, intervals=32)
    first = time.perf_counter() - t0
    try:
        from swimoc.solvers import jit
        jit_status = jit.STATUS
    except ImportError:  # an older swimoc (benchmarking a previous commit)
        jit_status = "no JIT"
    uncached = []
    if jit_status in ("compiled", "cached"):
        code = ("import time; from swimoc import InternalSwimmer, Params, Sinusoid, periodic_orbit; "
                "t0 = time.perf_counter(); periodic_orbit(InternalSwimmer(Params.paper(0.2, 0.7), 'angle'), "
                "Sinusoid(0.8, offset=-0.3), intervals=32); print(time.perf_counter() - t0)")
        env = dict(_env(), SWIMOC_JIT_CACHE="0")
        for _ in range(1 if quick else 3):
            r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
            if r.returncode == 0:
                uncached.append(float(r.stdout.strip().splitlines()[-1]))
    second = []
    for i in range(rep):  # new parameter values: no rebuild (parameters are CasADi symbols)
        t0 = time.perf_counter()
        periodic_orbit(InternalSwimmer(Params.paper(0.2 + 0.01 * (i + 1), 0.7 + 0.05 * i), "angle"), gait,
                       intervals=32)
        second.append(time.perf_counter() - t0)
    gaits = [Sinusoid(1.0), Sinusoid(0.8, offset=-0.3), Sinusoid(1.4)]
    try:
        import swimoc.solvers.orbit_collocation as oc
        newton = getattr(oc, "NEWTON", None)
    except ImportError:  # pragma: no cover
        oc, newton = None, None
    orbit, whole = [], []
    rep_orbit = 15 if quick else 31  # enough samples for a meaningful median on a shared machine
    for _ in range(rep_orbit):  # interleaved with the reference (same machine load)
        orbit.append(np.mean([_times(lambda g=g: periodic_orbit(model, g, intervals=32), 1, 3, warm=False)[0]
                              for g in gaits]))
        if newton is not None:
            oc.NEWTON = "casadi"
            try:
                whole.append(np.mean([_times(lambda g=g: periodic_orbit(model, g, intervals=32), 1, 3)[0]
                                      for g in gaits]))
            finally:
                oc.NEWTON = newton
    auto = [np.mean([_times(lambda g=g: periodic_orbit(model, g), 1, 1, warm=False)[0] for g in gaits])
            for _ in range(9 if quick else 21)]
    steps = 100
    step = _times(lambda: simulate(model, Sinusoid(1.0), periods=2, steps_per_period=steps), 3)
    f_orbit = _fig("internal.orbit_ms_per_gait", orbit, "ms", "collocation orbit at K=32 after the first build: "
                   "solves at K=16 (cold start, error estimate) and K=32 (warm), each Newton to residual 1e-10, "
                   "Floquet multipliers (the monodromy from the Newton maps), trajectory outputs, validity "
                   "warnings; mean over 3 gaits", 1e3)
    refs = []
    if whole:
        f_whole = _fig("internal.orbit_whole_system_newton_ms_per_gait", whole, "ms", "the same orbits with "
                       "CasADi's rootfinder on the whole sparse collocation system (swimoc.solvers.orbit_collocation"
                       ".NEWTON = 'casadi', the solver before the condensed Newton), same run", 1e3)
        refs = [f_whole, _ratio("internal.orbit_ratio_to_whole_system_newton", f_orbit, f_whole,
                                "condensed Newton / whole-system Newton, same run")]
    return [
        _fig("internal.first_build_s", [first], "s", "first orbit of the session (K=32): CasADi builds of the "
             "condensed Newton's stage functions and of the parametric outputs, compiled to C once per model "
             f"class/drive/modes and machine (swimoc.solvers.jit, on-disk cache: {jit_status}), and their maps at "
             "K=16 and 32"),
        *([_fig("internal.first_build_uncached_s", uncached, "s", "the same first orbit in a fresh process with "
                "SWIMOC_JIT_CACHE=0 (the C compiler runs: the cost of the first process on a machine), measured "
                "inside after import")] if uncached else []),
        _fig("internal.new_params_first_orbit_s", second, "s", "first orbit (K=32) of a new (rho, eps): model "
             "construction, no collocation rebuild"),
        f_orbit, *refs,
        _fig("internal.orbit_auto_ms_per_gait", auto, "ms", "intervals auto (from 32, doubled until the 1e-6 "
             "estimate holds; K=64 for these gaits); mean over 3 gaits", 1e3),
        _fig("internal.timestep_ms_per_period", [t / 2 for t in step], "ms", f"Radau-3 time stepping, {steps} steps "
             "per period, 2 periods, error estimate included", 1e3),
    ]


# --------------------------------------------------------------------------- start-up
def bench_startup(quick: bool) -> list[Figure]:
    rep = 3 if quick else 7
    base = _subprocess_s(["-c", "pass"], rep)
    imp = _subprocess_s(["-c", "import swimoc"], rep)
    sim = ["-m", "swimoc", "simulate", "external", "--rho", "0.15", "--eps", "0.4", "--gait", "sine:amplitude=1",
           "--json"]
    cli = _subprocess_s(sim, rep)
    with tempfile.TemporaryDirectory() as prefix:  # bytecode cached (as an installed package), outside the repo
        env = _env()
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = prefix
        _subprocess_s(sim, 1, env=env)  # writes the cache
        cli_pyc = _subprocess_s(sim, rep, env=env)
    f_base = _fig("startup.python_s", base, "s", "python -c pass (the interpreter alone), same run")
    f_imp = _fig("startup.import_swimoc_s", imp, "s", "python -c 'import swimoc' (lazy: no casadi, matplotlib, "
                 "scipy.interpolate, atlas)")
    f_cli = _fig("startup.simulate_external_s", cli, "s", "swimoc simulate external --gait sine:amplitude=1 --json, "
                 "end to end (interpreter, imports, model, orbit, first-order theory, JSON)")
    return [f_base, f_imp, f_cli, _ratio("startup.simulate_external_ratio_to_python", f_cli, f_base,
                                         "simulate end to end / bare interpreter start, same run"),
            _fig("startup.simulate_external_cached_bytecode_s", cli_pyc, "s", "as startup.simulate_external_s but "
                 "with bytecode caching on (a warm PYTHONPYCACHEPREFIX; the figure above compiles every swimoc "
                 "module from source when the environment sets PYTHONDONTWRITEBYTECODE)")]


# --------------------------------------------------------------------------- optimal control
def _ocp_runs(hook: str, repeat: int, budget_s: float) -> list[dict]:
    """``swimoc.ocp.bench.<hook>()`` in a fresh interpreter per repeat (cold caches: every repeat pays the NLP
    builds); the times are measured inside, after ``import swimoc``.  Repeats stop early once ``budget_s``
    is spent (a slow default problem is timed once in quick mode)."""
    code = f"import json; from swimoc.ocp import bench; print(json.dumps(bench.{hook}(), default=str))"
    runs, spent = [], 0.0
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True, text=True)
        spent += time.perf_counter() - t0
        if r.returncode != 0:
            raise RuntimeError(f"ocp bench {hook} failed ({r.returncode}): {r.stderr.strip()[-400:]}")
        runs.append(json.loads(r.stdout.strip().splitlines()[-1]))
        if spent > budget_s:
            break
    return runs


def bench_ocp(quick: bool) -> list[Figure]:
    try:
        from swimoc.ocp import bench
    except ImportError as exc:
        print(f"skip ocp: {exc}", file=sys.stderr)
        return []
    out = []
    rep = 3 if quick else 5
    hooks = [("external_thrust", "benchmark_external_thrust", "the default external thrust problem"),
             ("internal_turn", "benchmark_internal_turn", "the default internal turn problem")]
    if hasattr(bench, "benchmark_internal_turn_rate_limited"):
        hooks.append(("internal_turn_rate_limited", "benchmark_internal_turn_rate_limited",
                      "the internal turn problem with the stated torque-rate limit TorqueRate(), DirectCollocation"))
    for name, hook, what in hooks:
        runs = _ocp_runs(hook, rep, budget_s=60.0 if quick else 600.0)
        r = runs[0]
        for x in runs:
            if not x["success"]:
                print(f"ocp.{name}: solve failed ({x['return_status']})", file=sys.stderr)
        method = r.get("method_name", r["method"].get("kind", "?"))
        out.append(_fig(f"ocp.{name}_s", [x["wall_s"] for x in runs], "s",
                        f"{what}, problem.solve() end to end in a fresh process per repeat: NLP builds, baseline, "
                        f"every start, refinement, validation ({method}; start used {r['start_used']}; objective "
                        f"{r['objective_value']:.7g}; solved: {r.get('problem_solved', '')})"))
        out.append(_fig(f"ocp.{name}_build_s", [x["build_s"] for x in runs], "s",
                        f"NLP construction inside ocp.{name}_s (every NLP the solve built)"))
        for key, unit, hlp in (("iterations", "IPOPT iterations", "the winner's IPOPT iterations (all its levels)"),
                               ("iterations_total", "IPOPT iterations", "IPOPT iterations over all starts and levels"),
                               ("ipopt_s", "s", "IPOPT wall time over all starts and levels (a part of the end-to-end figure)"),
                               ("screen_capped", "starts", "screening starts stopped at the screening's IPOPT "
                                "iteration cap (PhaseCollocation.screen_max_iter; listed in the result's starts "
                                "as screen_iteration_cap), their iterations counted in iterations_total"),
                               ("nlp_variables", "variables", "NLP variables (final level)"),
                               ("nlp_constraints", "constraints", "NLP constraints (final level)")):
            if key in r:
                out.append(_fig(f"ocp.{name}_{key}", [x[key] for x in runs], unit, f"{hlp}, ocp.{name}_s"))
    if hasattr(bench, "benchmark_iteration_cost"):  # #11: per-IPOPT-iteration cost K = 40 -> 160 (aim <= 4.5x)
        c = bench.benchmark_iteration_cost(repeats=2 if quick else 3)
        for k, t in zip(c["K"], c["per_iteration_s"]):
            out.append(_fig(f"ocp.external_thrust_iteration_K{k}_s", [t], "s", f"wall time per IPOPT iteration, "
                            f"default external-thrust phase NLP at K = {k}"))
        out.append(_fig("ocp.external_thrust_iteration_cost_ratio", [c["ratio"]], "x",
                        f"per-iteration cost K = {c['K'][1]} over K = {c['K'][0]}, same run (aim <= 4.5)"))
        if "cpu_ratio" in c:
            for k, t in zip(c["K"], c["cpu_per_iteration_s"]):
                out.append(_fig(f"ocp.external_thrust_iteration_K{k}_cpu_s", [t], "s", f"process CPU time per "
                                f"IPOPT iteration, default external-thrust phase NLP at K = {k}"))
            out.append(_fig("ocp.external_thrust_iteration_cost_cpu_ratio", [c["cpu_ratio"]], "x",
                            f"per-iteration CPU time K = {c['K'][1]} over K = {c['K'][0]}, same run (the "
                            f"steadier measure on a shared machine; aim <= 4.5)"))
    return out


# --------------------------------------------------------------------------- atlases
def _atlas_cli_points_per_s(toml_text: str, name: str, workers: int, repeat: int) -> tuple[list[float], int]:
    from swimoc.atlas.definition import parse_definition

    import tomllib

    n = parse_definition(tomllib.loads(toml_text)).n_points
    rates = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory(prefix="swimoc-bench-") as tmp:
            path = Path(tmp) / f"{name}.toml"
            path.write_text(toml_text)
            t = _subprocess_s(["-m", "swimoc", "atlas", "run", str(path), "--workers", str(workers), "--out",
                               str(Path(tmp) / f"{name}.nc")], 1, cwd=tmp)[0]
        rates.append(n / t)
    return rates, n


FIRST_ORDER_ATLAS = """
[atlas]
name = "bench_first_order"
swimmer = "external"
drive = "angle"
evaluators = ["first_order"]
[physics]
rho = 0.15
[gait]
family = "sinusoid"
[axes]
eps = {{ start = 0.05, stop = 5.0, num = {n_eps}, spacing = "log" }}
amplitude = {{ start = 0.05, stop = 10.5, num = 1000 }}
[run]
chunk_points = 100000
"""


def bench_atlas(quick: bool) -> list[Figure]:
    try:
        from swimoc.atlas import bench
    except ImportError as exc:
        print(f"skip atlas: {exc}", file=sys.stderr)
        return []
    rep = 1 if quick else 3
    shipped = (ROOT / "problems" / "atlases" / "external_sinusoid_eps.toml").read_text()
    rates, n = _atlas_cli_points_per_s(shipped, "external_sinusoid_eps", 2, rep)
    fo_rates, n_fo = _atlas_cli_points_per_s(FIRST_ORDER_ATLAS.format(n_eps=200 if quick else 1000),
                                             "bench_first_order", 2, rep)
    return [
        _fig("atlas.sinusoid_atlas_points_per_s", rates, "points/s", f"the shipped {n}-orbit atlas "
             "problems/atlases/external_sinusoid_eps.toml end to end through `swimoc atlas run --workers 2` "
             "(interpreter, pool start-up, orbits + first order, journal, netCDF)"),
        _fig("atlas.first_order_end_to_end_points_per_s", fo_rates, "points/s", f"a {n_fo}-point first-order "
             "sinusoid atlas end to end through `swimoc atlas run --workers 2`"),
        _fig("atlas.orbit_points_per_s", [bench.orbit_points_per_s(workers=2, n=400 if quick else 2000)],
             "points/s", "in-process run_sweep of an orbit sweep (2 workers, pool start-up included)"),
        _fig("atlas.first_order_points_per_s", [bench.first_order_points_per_s()], "points/s",
             "the vectorised first-order kernel alone (swimoc.atlas.fast), one core"),
    ]


def bench_nonlinear(quick: bool) -> list[Figure]:
    try:
        from swimoc.physics.nonlinear.bench import orbit_figures
    except ImportError as exc:
        print(f"skip nonlinear: {exc}", file=sys.stderr)
        return []
    return [v if isinstance(v, dict) else _fig(v[0], [v[1]], v[2], "nonlinear tail model: "
                                                     "swimoc.physics.nonlinear.bench.orbit_figures")
            for v in orbit_figures(quick)]


GROUPS = {"external": bench_external, "internal": bench_internal, "startup": bench_startup, "atlas": bench_atlas,
          "ocp": bench_ocp, "nonlinear": bench_nonlinear}


def _line(f: Figure) -> str:
    def fmt(v):
        return f"{v:.4g}"

    spread = f"(min {fmt(f['min'])}, max {fmt(f['max'])}, {f['repeats']} repeats)" if f["repeats"] > 1 else \
        "(1 run)"
    return f"{f['name']}: {fmt(f['median'])} {f['unit']} {spread}"


def main(argv=None) -> int:
    """Run the benchmarks and print ``name: value unit`` lines (or one JSON object with ``--json``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions and smaller sweeps (a few minutes)")
    ap.add_argument("--only", nargs="*", default=None, help=f"groups to run, among {sorted(GROUPS)}")
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout: {'figures': [...]}")
    args = ap.parse_args(argv)
    groups = args.only or list(GROUPS)
    for g in groups:
        if g not in GROUPS:
            ap.error(f"unknown group {g!r}; choose from {sorted(GROUPS)}")
    figures = []
    for g in groups:
        print(f"# group {g}", file=sys.stderr, flush=True)
        for f in GROUPS[g](args.quick):
            figures.append(f)
            if not args.json:
                print(f"# {f['help']}", flush=True)
                print(_line(f), flush=True)
    if args.json:
        print(json.dumps({"quick": bool(args.quick), "figures": figures}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
