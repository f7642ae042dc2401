"""Storage, summary table, studies and the script framework of gait optimisations (products layer).

:func:`save_result` writes, under an output directory, through the one store
(:mod:`swimoc.products.store`):

``optimal_gait.npz`` / ``.json``
    the optimal torque on its mesh (``knots``, ``tau_knots``, ``rates``), every
    state and output on the collocation grid (``grid_*``), and the re-simulated
    optimum and the best sinusoid as :class:`swimoc.plotting.OrbitData` arrays
    (prefixes ``opt_`` and ``sine_``), plus the motility field samples
    (``map_y``, ``map_V`` and, for a swimmer with a rotation map, ``map_W``);
    the JSON carries the full :meth:`OCPResult.to_dict` and provenance;
``summary.json``
    :meth:`OCPResult.to_dict` (the same numbers, without arrays).

Figures are drawn from the ``.npz`` alone by :func:`plot_result`
(:mod:`swimoc.products.ocp_figures`).  :func:`write_table` collects
``summary.json`` files into the Markdown table ``results/ocp_table.md``;
:func:`mesh_convergence` runs a mesh study.  :func:`ocp_script` builds the
:class:`~swimoc.products.script.ProblemScript` of an optimisation script in
``problems/`` (this module was ``swimoc.ocp.report``; the optimiser sits below
the products layer and does not import it).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from swimoc.products.ocp_figures import plot_mesh_convergence, plot_result
from swimoc.products.ocp_table import PROBLEM_NAMES, TABLE_COLUMNS, table_row, write_table
from swimoc.products.script import ProblemScript, Step, StepFailed
from swimoc.products.store import provenance_block, save_arrays, write_json

__all__ = ["save_result", "plot_result", "write_table", "table_row", "run_problem", "mesh_convergence",
           "plot_mesh_convergence", "ocp_script", "OCPScriptOptions", "TABLE_COLUMNS", "PROBLEM_NAMES",
           "MAP_SAMPLES"]

#: Samples of the motility field stored with every optimum (for the map figure).
MAP_SAMPLES = 601


def _map_arrays(problem) -> dict[str, np.ndarray]:
    """The first-order fields of the problem's swimmer on its figure window (registry adapter)."""
    from swimoc.registry import swimmer

    fo = swimmer(problem.swimmer).theory(problem.params)
    y = np.linspace(-fo.field_window, fo.field_window, MAP_SAMPLES)
    return {"map_y": y, **{f"map_{k}": v for k, v in fo.fields(y).items()}}


def _decimated(data, max_samples: int = 600):
    """An :class:`OrbitData` with at most about ``max_samples`` time samples (keeps t = 0 and t = 1)."""
    from dataclasses import replace

    n = data.t.size
    step = next(k for k in range(max(1, (n - 1) // max_samples), 0, -1) if (n - 1) % k == 0)
    if step == 1:
        return data
    sl = slice(None, None, step)
    return replace(data, t=data.t[sl], angle=data.angle[sl], angle_dot=data.angle_dot[sl], phi=data.phi[sl],
                   Q=data.Q[:, sl], tail_y=data.tail_y[:, sl], torque=data.torque[sl])


def save_result(res, out_dir: str | Path, name: str) -> dict[str, Path]:
    """Write ``summary.json`` and, for a successful result, ``optimal_gait.npz/.json``.

    Parameters
    ----------
    res : OCPResult
    out_dir : path
    name : str
        Result name (recorded in both files and in the table).

    Returns
    -------
    dict
        ``{'summary': path}`` plus ``'gait'`` for a successful result.
    """
    from swimoc.plotting import OrbitData

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = res.to_dict()
    summary["name"] = name
    summary["provenance"] = provenance_block()
    paths = {"summary": write_json(out / "summary.json", summary)}
    if not res.success:
        return paths
    arrays: dict[str, np.ndarray] = {"knots": res.knots, "tau_knots": res.tau_knots, "rates": res.rates,
                                     "grid_t": res.t}
    for k, v in res.samples.items():
        arrays["grid_" + k] = np.asarray(v)
    orbit = res.resimulated.get("orbit")
    if orbit is not None:
        arrays.update(_decimated(OrbitData.from_orbit(orbit)).to_arrays("opt_"))
    if res.baseline is not None and res.baseline.orbit is not None:
        arrays.update(_decimated(OrbitData.from_orbit(res.baseline.orbit)).to_arrays("sine_"))
    arrays.update(_map_arrays(res.problem))
    meta = {"name": name, "description": f"{res.problem.swimmer} swimmer, objective {res.problem.objective}",
            "result": summary}
    paths["gait"] = save_arrays(out / "optimal_gait.npz", arrays, meta)
    return paths


def run_problem(name: str, problem, method, results_root: str | Path, start: str = "auto",
                verbose: bool = True, figures: bool = True, table_names: Iterable[str] = PROBLEM_NAMES):
    """Solve, store (``results_root/name/``), draw and update ``results_root/ocp_table.md``.

    Returns the :class:`~swimoc.ocp.result.OCPResult` (failed solves are stored
    and tabulated as failures, never as answers).
    """
    root = Path(results_root)
    res = problem.solve(method, start=start, verbose=verbose)
    save_result(res, root / name, name)
    if res.success and figures:
        plot_result(root / name)
    write_table(root, table_names)
    if verbose:
        print(f"[{name}] {res.return_status}: objective {res.objective_value:.6g}, ratio vs best sine "
              f"{res.ratio_vs_baseline:.4f}, wall {res.wall_s:.1f} s", file=sys.stderr)
    return res


def mesh_convergence(problem, intervals=(20, 30, 40, 60, 80, 120), degree: int = 3, start: str = "square2",
                     ramps=(None,), verbose: bool = True) -> list[dict]:
    """Objective of the optimum against the number of intervals, from one fixed start.

    ``ramps`` lists torque-rate settings to compare (``None`` keeps the
    problem's, which may be none; a number: that ramp; ``'off'`` removes the
    rate bound: the chattering, mesh-dependent unregularised problem).  Returns one row per (ramp, K): objective,
    re-simulated objective and error, IPOPT iterations, wall time, status.
    """
    from dataclasses import replace

    from swimoc.ocp.options import DirectCollocation, TorqueRate

    rows = []
    for ramp in ramps:
        pr = problem if ramp is None else replace(problem, torque_rate=TorqueRate(ramp=None if ramp == "off"
                                                                                    else float(ramp)))
        ramp_used = None if pr.torque_rate is None else pr.torque_rate.ramp  # None: no rate bound
        for K in intervals:
            res = pr.solve(DirectCollocation(intervals=int(K), degree=degree), start=start, refine=False)
            row = {"ramp": ramp_used, "intervals": int(K), "degree": degree, "success": res.success,
                   "return_status": res.return_status, "objective": res.objective_value,
                   "resimulated": res.resimulated.get("objective"),
                   "resim_error": res.resimulated.get("objective_error"), "iterations": res.iterations,
                   "wall_s": res.wall_s}
            rows.append(row)
            if verbose:
                print(f"[mesh] ramp={ramp_used} K={K}: {res.return_status} objective "
                      f"{res.objective_value:.6g} resim {row['resimulated']} ({res.iterations} it, "
                      f"{res.wall_s:.1f} s)", file=sys.stderr)
    return rows


# ---------------------------------------------------------------------- the optimisation scripts of problems/
@dataclass(frozen=True)
class OCPScriptOptions:
    """Options of an optimisation script (from its command line, see :func:`ocp_script`).

    Attributes
    ----------
    out : Path
        Result directory (``<results>/<name>``); the table is written beside it.
    name : str
        Result name.
    build : callable
        ``build(modes) -> GaitOCP``.
    modes : int
        Tail modes in the optimisation.
    ramp : float or None
        Actuator torque-rate limit (then ``DirectCollocation``); None: the problem's own.
    intervals, degree : int
        Collocation mesh of the rate-limited transcription.
    start : str
        Start of the solve ('auto': multi-start).
    study : bool
        False skips the script's studies (``--no-study``).
    max_pieces : int or None
        The physical problem's continuation over the pieces (``PhaseCollocation.max_pieces``,
        :mod:`swimoc.ocp.continuation`); None: the family's default method as it is.
    strokes, pieces : int or None
        The physical problem's start families (1..``strokes`` strokes) and the pieces of the search
        (``PhaseCollocation.strokes`` / ``pieces``); None: the family's default.
    """

    out: Path
    name: str
    build: Callable[[int], Any]
    modes: int
    ramp: float | None = None
    intervals: int = 40
    degree: int = 3
    start: str = "auto"
    study: bool = True
    max_pieces: int | None = None
    strokes: int | None = None
    pieces: int | None = None

    def problem(self):
        """The :class:`~swimoc.ocp.GaitOCP` of the script (with ``ramp``, the stated rate limit)."""
        from dataclasses import replace

        from swimoc.ocp.options import TorqueRate

        problem = self.build(self.modes)
        return problem if self.ramp is None else replace(problem, torque_rate=TorqueRate(ramp=self.ramp))

    def method(self, problem):
        """The transcription: DirectCollocation for a rate-limited problem, else None (the physical default),
        or with ``max_pieces`` / ``strokes`` / ``pieces`` the physical default with those changed."""
        from dataclasses import replace

        from swimoc.ocp.options import DirectCollocation

        if problem.torque_rate is None:
            changes = {k: v for k, v in (("max_pieces", self.max_pieces), ("strokes", self.strokes),
                                         ("pieces", self.pieces)) if v is not None}
            return replace(problem.physical_method(), **changes) if changes else None
        return DirectCollocation(intervals=self.intervals, degree=self.degree)


def _print_summary(res, out: Path) -> None:
    d = res.to_dict()
    rs, fo = d["resimulated"], d["first_order"]
    print(f"{out.name}: objective {res.objective_value:.6g} (best sinusoid {res.baseline.objective:.6g}, "
          f"ratio {res.ratio_vs_baseline:.4f})")
    print(f"  dQ = ({res.dQ[0]:+.6e}, {res.dQ[1]:+.6e}), dphi = {res.dphi:+.6e}, peak |tau~| = {res.torque_max:.6g}")
    def num(v, spec):
        return "n/a" if v is None else format(v, spec)
    print(f"  re-simulated objective {num(rs.get('objective'), '.6g')} (relative error "
          f"{num(rs.get('objective_error'), '.2e')}); first order {num(fo.get('objective'), '.6g')} "
          f"(ratio {num(d.get('first_order_ratio'), '.4f')}; {fo.get('status') or 'computed'})")
    print(f"  start {res.start_used}, {res.iterations} IPOPT iterations, {res.wall_s:.1f} s; results in {out}")
    for w in res.warnings:
        print(f"  WARNING: {w}")


def _solve_step(table_names: tuple[str, ...], finish=None):
    def compute(opts: OCPScriptOptions) -> Path:
        """Solve, store ``summary.json`` (+ ``optimal_gait.npz`` on success), update the table."""
        problem = opts.problem()
        res = problem.solve(opts.method(problem), start=opts.start, verbose=True)
        if finish is not None:
            res = finish(res, opts)
        paths = save_result(res, opts.out, opts.name)
        write_table(opts.out.parent, table_names)
        if not res.success:
            raise StepFailed(f"{res.return_status}: {res.message}")
        _print_summary(res, opts.out)
        return paths["gait"]

    return compute


def _optional(fn):
    """``fn(opts)`` unless the options say ``study=False`` (``--no-study``)."""
    if fn is None:
        return None

    def run(opts):
        return fn(opts) if opts.study else "skipped (--no-study)"

    run.__doc__ = fn.__doc__
    return run


def ocp_script(name: str, build: Callable[[int], Any], description: str, *, results_root: str | Path,
               studies: Sequence[Step] = (), table_names: Iterable[str] = PROBLEM_NAMES,
               finish: Callable[[Any, OCPScriptOptions], Any] | None = None,
               max_pieces: int | None = None, strokes: int | None = None,
               pieces: int | None = None) -> ProblemScript:
    """The :class:`~swimoc.products.script.ProblemScript` of an optimisation script in ``problems/``.

    Steps: ``optimum`` (solve, store, update ``<results>/ocp_table.md``; draw
    the figures from the stored ``.npz``), then the ``studies`` (their
    ``compute``/``plot`` take :class:`OCPScriptOptions`, skipped with
    ``--no-study``), then ``table`` (rewrite the table from the stored
    summaries).  Options besides ``--out/--plot-only/--only``: ``--results ROOT``
    (``--out`` is then ``ROOT/name``), ``--ramp``, ``--intervals``, ``--degree``,
    ``--modes`` (old name ``--nodes``), ``--start``, ``--no-study``, ``--max-pieces``, ``--strokes``,
    ``--pieces``.

    Parameters
    ----------
    name : str
        Result name (``<results>/<name>/``).
    build : callable
        ``build(modes) -> GaitOCP``.
    description : str
        ``--help`` text.
    results_root : path
        Default results root (the scripts pass ``<project>/results``).
    studies : sequence of Step
        Extra products (mesh studies...).
    table_names : iterable of str
        Rows of the table (default :data:`PROBLEM_NAMES`).
    finish : callable, optional
        ``finish(result, opts) -> result`` before it is stored (e.g. to attach a
        stored study's convergence table and the exact problem statement).
    max_pieces : int, optional
        Default of ``--max-pieces``: continue the physical optimum over the pieces up to this many
        (:mod:`swimoc.ocp.continuation`; 0 on the command line: no continuation).
    strokes, pieces : int, optional
        Defaults of ``--strokes`` / ``--pieces``: the physical problem's start families (1..strokes strokes)
        and the pieces of its search (None: the swimmer family's default method).

    Returns
    -------
    ProblemScript
        Run it with ``sys.exit(SCRIPT.main())``; exit status 1 on a failed solve.
    """
    from swimoc.ocp.problem import DEFAULT_NODES

    table_names = tuple(table_names)
    root = Path(results_root)

    def add_arguments(ap) -> None:
        ap.add_argument("--results", type=Path, default=None, help=f"results root (--out is then ROOT/{name})")
        ap.add_argument("--ramp", type=float, default=None,
                        help="actuator torque-rate limit (then DirectCollocation); default: the physical problem")
        ap.add_argument("--intervals", type=int, default=40, help="with --ramp: collocation intervals (default 40)")
        ap.add_argument("--degree", type=int, default=3, help="collocation degree (default 3)")
        ap.add_argument("--modes", "--nodes", dest="modes", type=int, default=DEFAULT_NODES,
                        help=f"tail modes (default {DEFAULT_NODES}; --nodes is the old name)")
        ap.add_argument("--start", default="auto", help="start (default auto: multi-start)")
        ap.add_argument("--no-study", action="store_true", help="skip the extra studies (mesh convergence etc.)")
        ap.add_argument("--max-pieces", type=int, default=max_pieces,
                        help="physical problem: continue the optimum over the pieces up to this many "
                             f"(default {max_pieces}; 0: no continuation)")
        ap.add_argument("--strokes", type=int, default=strokes,
                        help="physical problem: start families with 1..STROKES strokes "
                             f"(default {strokes if strokes is not None else 'the family default'})")
        ap.add_argument("--pieces", type=int, default=pieces,
                        help="physical problem (angle formulation): pieces of the search "
                             f"(default {pieces if pieces is not None else 'the family default'})")

    def options(args) -> OCPScriptOptions:
        out = args.results / name if args.results is not None else args.out
        return OCPScriptOptions(out=Path(out), name=name, build=build, modes=args.modes, ramp=args.ramp,
                                intervals=args.intervals, degree=args.degree, start=args.start,
                                study=not args.no_study, max_pieces=args.max_pieces or None,
                                strokes=args.strokes, pieces=args.pieces)

    steps = (Step("optimum", _solve_step(table_names, finish), lambda opts: plot_result(opts.out)),
             *(Step(s.name, _optional(s.compute), _optional(s.plot)) for s in studies),
             Step("table", None, lambda opts: write_table(opts.out.parent, table_names)))
    return ProblemScript(name=name, description=description, steps=steps, default_out=root / name,
                         options=options, add_arguments=add_arguments)
