"""``swimoc atlas run | info | plot | assemble``: motility atlases from the command line.

Wired into the main CLI by :func:`add_atlas_parser` / :func:`run_atlas`; it
also runs on its own (``python -m swimoc.atlas ...`` or
``python -m swimoc.atlas.cli ...``).

Exit status: 0 done (failed points are results, recorded with their status),
2 bad input or a definition mismatch, 1 another run holds the sweep, 130
interrupted (the finished chunks are kept; rerun the same command to resume).
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path
from typing import Sequence

__all__ = ["add_atlas_parser", "run_atlas", "build_parser", "main", "default_output", "info_text"]


def default_output(defn) -> Path:
    """Default output of a sweep: ``results/atlases/<name>.nc`` (relative to the working directory)."""
    return Path("results") / "atlases" / f"{defn.name}.nc"


def _workers(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"workers must be a non-negative integer, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"workers must be a non-negative integer, got {text!r}")
    return v


def _nonneg_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}") from None
    if not v >= 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return v


def _sel(text: str) -> tuple[str, str]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"--sel must be AXIS=VALUE, got {text!r}")
    k, v = text.split("=", 1)
    return k.strip(), v.strip()


def add_atlas_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``atlas`` command (with ``run``, ``info``, ``plot``, ``assemble``) to ``subparsers``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``parser.add_subparsers()``.

    Returns
    -------
    argparse.ArgumentParser
        The ``atlas`` parser (its ``func`` default is :func:`run_atlas`).
    """
    p = subparsers.add_parser("atlas", help="motility atlases: resumable parallel parameter sweeps (netCDF)",
                              description="Run, inspect and plot motility atlases (parameter sweeps stored as "
                                          "netCDF). Sweeps are defined in TOML (see problems/atlases/).")
    sub = p.add_subparsers(dest="atlas_command", required=True)

    r = sub.add_parser("run", help="run or resume a sweep", description=(
        "Run the sweep FILE.toml, or resume it: finished chunks are journaled next to the output and never "
        "recomputed; a changed definition is refused."))
    r.add_argument("file", help="sweep definition (.toml)")
    from swimoc.cli_common import add_swimmer_file_arg

    add_swimmer_file_arg(r)
    r.add_argument("--workers", type=_workers, default=None,
                   help="local worker processes (default: all cores; 0: in this process)")
    r.add_argument("--dask-scheduler", dest="scheduler", default=None, metavar="ADDR",
                   help="run on an existing Dask distributed cluster (e.g. tcp://127.0.0.1:8786)")
    r.add_argument("--out", default=None, help="output .nc (default results/atlases/<name>.nc)")
    r.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    r.add_argument("--keep-journal", action="store_true", help="keep the journal after a complete run")
    r.add_argument("--verbose-log", action="store_true", help="log one line per point (default: failures only)")
    r.add_argument("--force", action="store_true",
                   help="run even if the estimated memory / time / disk use is above the limits (refused otherwise)")
    r.add_argument("--throttle", type=_nonneg_float, default=0.0, metavar="SECONDS",
                   help=argparse.SUPPRESS)  # testing aid: sleep after each chunk

    i = sub.add_parser("info", help="axes, variables, points done / failed / left",
                       description="Describe a stored atlas (or the sweep of a .toml file, with its journal).")
    i.add_argument("path", help="atlas .nc, or a sweep .toml")
    i.add_argument("--out", default=None, help="with a .toml: its output .nc (default results/atlases/<name>.nc)")
    i.add_argument("--json", action="store_true", help="print one JSON object")

    pl = sub.add_parser("plot", help="figures from a stored atlas (no recomputation)",
                        description="Heat maps with contours of any variable over any two axes, direction "
                                    "switches (numerical vs first-order zeros), optimal/sinusoid gain maps. "
                                    "Without --var/--kind: the definition's [plot] figures or an automatic set.")
    pl.add_argument("path", help="atlas .nc")
    pl.add_argument("--kind", choices=("heatmap", "switch", "gain", "lines"), default=None)
    pl.add_argument("--var", default=None, help="variable to plot")
    pl.add_argument("--fo-var", default=None, help="first-order variable to overlay (dashed contours / lines)")
    pl.add_argument("--x", default=None, help="horizontal axis")
    pl.add_argument("--y", default=None, help="vertical axis (heat maps) or line family (lines)")
    pl.add_argument("--sel", type=_sel, action="append", default=[], metavar="AXIS=VALUE",
                    help="fix another axis at its nearest value (repeatable)")
    pl.add_argument("--levels", type=int, default=10, help="contour levels (default 10)")
    pl.add_argument("--out", default=None, help="output directory (default: next to the atlas)")
    pl.add_argument("--dpi", type=int, default=150)

    a = sub.add_parser("assemble", help="write the netCDF from the journal now (partial atlas)")
    a.add_argument("path", help="atlas .nc whose journal to assemble")
    p.set_defaults(func=run_atlas)
    return p


def build_parser() -> argparse.ArgumentParser:
    """A stand-alone parser (``python -m swimoc.atlas``): ``swimoc-atlas atlas run|info|plot|assemble``."""
    from swimoc.cli_common import ArgumentParser

    parser = ArgumentParser(prog="swimoc", description="swimoc motility atlases")
    sub = parser.add_subparsers(dest="command", required=True)
    add_atlas_parser(sub)
    return parser


def _sigterm_to_interrupt(signum, frame):  # pragma: no cover - signal handler
    raise KeyboardInterrupt


def _cmd_run(args) -> int:
    from swimoc.atlas.definition import load_definition
    from swimoc.atlas.runner import RunOptions, run_sweep

    defn = load_definition(args.file) if args.swimmer_file is None else _with_swimmer(args.file, args.swimmer_file)
    out = Path(args.out) if args.out else default_output(defn)
    opts = RunOptions(workers=args.workers, scheduler=args.scheduler, progress=args.progress,
                      keep_journal=args.keep_journal, verbose_log=args.verbose_log, throttle=args.throttle,
                      force=args.force)
    old = None
    try:
        old = signal.signal(signal.SIGTERM, _sigterm_to_interrupt)
    except ValueError:  # not the main thread
        pass
    try:
        s = run_sweep(defn, out, opts)
    finally:
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    state = "interrupted" if s.interrupted else ("complete" if s.complete else "partial")
    print(f"{defn.name}: {state}; {s.points - s.points_pending}/{s.points} points done "
          f"({s.points_failed} not ok), {s.chunks_computed} chunks computed now, {s.chunks_before} already "
          f"done; {s.wall_s:.1f} s on {s.backend} -> {s.out}", file=sys.stderr)
    if s.interrupted:
        print("rerun the same command to resume", file=sys.stderr)
        return 130
    return 0


def _with_swimmer(file: str, swimmer_file: str):
    """The definition ``file`` with the ``[swimmer]`` table of ``swimmer_file`` (``--swimmer``), source kept."""
    import tomllib

    from swimoc.atlas.budget import MAX_DEFINITION_BYTES
    from swimoc.atlas.definition import parse_definition

    texts = []
    for f in (file, swimmer_file):
        try:
            if Path(f).stat().st_size > MAX_DEFINITION_BYTES:
                raise ValueError(f"{f}: above {MAX_DEFINITION_BYTES:,} bytes")
            texts.append(Path(f).read_text())
        except OSError as e:
            raise ValueError(f"cannot read {str(f)!r}: {e.strerror}") from None
    try:
        data, sw = tomllib.loads(texts[0]), tomllib.loads(texts[1])
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{file} or {swimmer_file}: invalid TOML: {e}") from None
    if "swimmer" in data:
        raise ValueError(f"{file} has a [swimmer] table already; drop it or --swimmer")
    data["swimmer"] = table = sw.get("swimmer", sw)
    source = (texts[0].rstrip() + f"\n\n# from --swimmer {swimmer_file}\n[swimmer]\n"
              + "".join(f"{k} = {json.dumps(v)}\n" for k, v in table.items()))
    return parse_definition(data, source=source)


def _resolve(path: str, out: str | None = None):
    """(dataset, definition, nc path, journal state) for an .nc or a .toml."""
    from swimoc.atlas.definition import load_definition
    from swimoc.atlas.journal import Journal
    from swimoc.atlas.store import assemble, definition_of, open_atlas

    p = Path(path)
    if p.suffix == ".toml":
        defn = load_definition(p)
        nc = Path(out) if out else default_output(defn)
    else:
        nc = p
        defn = None
    journal = Journal(nc)
    if nc.exists():
        ds = open_atlas(nc)
        if defn is None:
            defn = definition_of(ds)
        elif ds.attrs.get("definition_hash") != defn.hash:
            raise ValueError(f"{nc} holds a different sweep definition than {p}")
    else:
        ds = None
    state = "none"
    if journal.exists():
        stored = journal.stored_definition()
        if defn is None:
            from swimoc.atlas.definition import parse_definition

            defn = parse_definition(stored["definition"], source=stored.get("source", ""))
        if stored.get("hash") == defn.hash:
            n_j = len(journal.done_chunks())
            state = f"{n_j} of {len(defn.chunks())} chunks journaled"
            ds = assemble(defn, journal.records(defn.hash))
        else:
            state = "journal of a different definition (refused by run)"
    if ds is None:
        if defn is None:
            raise ValueError(f"no atlas at {nc} (and no journal {journal.dir})")
        from swimoc.atlas.budget import Limits, check, default_limits

        # describing an unstarted sweep allocates its arrays: the memory limit applies
        check(defn, None, limits=Limits(memory=default_limits().memory, time=float("inf"), disk=float("inf")))
        ds = assemble(defn, [])
        state = "not started"
    return ds, defn, nc, state


def info_text(ds, defn, nc: Path, journal_state: str) -> tuple[str, dict]:
    """Human-readable description of an atlas and the same as a JSON-ready dict."""
    import numpy as np

    from swimoc.atlas.store import status_counts

    counts = status_counts(ds)
    total = int(defn.n_points)
    pending = counts.get("pending", 0)
    ok = counts.get("ok", 0)
    failed = total - pending - ok
    axes = []
    for a in defn.axes:
        if a.is_string:
            rng = ", ".join(a.values)
        else:
            rng = f"{min(a.values):.6g} .. {max(a.values):.6g}"
        axes.append({"name": a.name, "size": a.size, "range": rng})
    variables = [k for k in ds.data_vars]
    d = {
        "path": str(nc), "name": defn.name, "description": defn.description, "swimmer": defn.swimmer,
        "drive": defn.drive, "gait_family": defn.gait.family, "evaluators": list(defn.evaluators),
        "axes": axes, "fixed": defn.fixed_parameters(), "variables": variables,
        "points": {"total": total, "done": total - pending, "ok": ok, "failed": failed, "left": pending},
        "status_counts": {k: v for k, v in counts.items() if v}, "chunks": len(defn.chunks()),
        "hash": defn.hash, "journal": journal_state,
        "provenance": {k[len("provenance_"):]: v for k, v in ds.attrs.items() if k.startswith("provenance_")},
    }
    gaits = "optimised gaits" if defn.gait.family == "none" else f"{defn.gait.family} gaits"
    lines = [f"{defn.name}: {defn.swimmer} swimmer, {defn.drive} drive, {gaits}; evaluators "
             f"{', '.join(defn.evaluators)}", f"  file: {nc}" + ("" if nc.exists() else " (not written yet)")]
    if defn.description:
        lines.append(f"  {defn.description}")
    lines.append("  axes:")
    for a in axes:
        lines.append(f"    {a['name']:<12} {a['size']:>6} values  {a['range']}")
    fixed = ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in d["fixed"].items())
    lines.append(f"  fixed: {fixed}")
    r = defn.resolution
    if "optimal" in defn.evaluators:
        o = defn.ocp
        warm = (f"neighbour's winning start passed on along {o.warm_start_axis}" if o.warm_start == "start"
                else f"no warm start (lines along {o.warm_start_axis})")
        lines.append(f"  optimal control: DirectCollocation(intervals={o.intervals}, degree={o.degree}), start "
                     f"{o.start!r}, {warm}; nodes={r.nodes}; {d['chunks']} lines")
    if {"orbit", "first_order"} & set(defn.evaluators):
        lines.append(f"  resolution: nodes={r.nodes} n_time={r.n_time} intervals={r.intervals} degree={r.degree}; "
                     f"{d['chunks']} chunks of <= {defn.run.chunk_points} points")
    lines.append(f"  variables: {', '.join(variables)}")
    lines.append(f"  points: {total} total, {total - pending} done ({ok} ok, {failed} failed), {pending} left")
    for k, v in d["status_counts"].items():
        if k not in ("ok", "pending"):
            lines.append(f"    {k}: {v}")
    lines.append(f"  journal: {journal_state}")
    lines.append(f"  definition hash: {defn.hash}")
    prov = d["provenance"]
    if prov:
        lines.append(f"  written {prov.get('date', '?')} by swimoc {prov.get('swimoc', '?')} "
                     f"(commit {str(prov.get('git_commit') or '?')[:12]})")
    if "wall_s" in ds and np.any(np.isfinite(ds["wall_s"].values)):
        w = ds["wall_s"].values
        lines.append(f"  compute: {np.nansum(w):.1f} s in total, {1e3 * np.nanmedian(w):.2f} ms median per point")
    return "\n".join(lines), d


def _cmd_info(args) -> int:
    from swimoc.io import to_jsonable

    ds, defn, nc, state = _resolve(args.path, args.out)
    text, d = info_text(ds, defn, nc, state)
    if args.json:
        print(json.dumps(to_jsonable(d)))
    else:
        print(text)
    return 0


def _cmd_plot(args) -> int:
    from swimoc.atlas.definition import FigureSpec
    from swimoc.atlas.plot import figure_filename, plot_default, plot_figure
    from swimoc.atlas.store import definition_of, open_atlas

    nc = Path(args.path)
    ds = open_atlas(nc)
    defn = definition_of(ds)
    out_dir = Path(args.out) if args.out else nc.parent
    sel = tuple(_sel_value(ds, k, v) for k, v in args.sel)
    if args.kind is None and args.var is None and args.x is None and args.y is None:
        paths = plot_default(ds, defn, out_dir, nc.stem, dpi=args.dpi)
        if not paths:
            raise ValueError(f"{nc}: nothing to plot (no axis with more than one value)")
    else:
        kind = args.kind or "heatmap"
        spec = FigureSpec(kind=kind, var=args.var, x=args.x, y=args.y, sel=sel, levels=args.levels,
                          fo_var=args.fo_var)
        name = figure_filename(nc.stem, spec)
        paths = [plot_figure(ds, spec, out_dir / name, dpi=args.dpi)]
    for p in paths:
        print(p)
    return 0


def _sel_value(ds, k: str, v: str):
    if k not in ds.dims:
        raise ValueError(f"--sel {k}=...: {k!r} is not an axis (axes: {', '.join(ds.dims)})")
    if ds[k].dtype.kind in "OUS":
        return (k, v)
    try:
        return (k, float(v))
    except ValueError:
        raise ValueError(f"--sel {k}={v}: value must be a number") from None


def _cmd_assemble(args) -> int:
    from swimoc.atlas.definition import parse_definition
    from swimoc.atlas.journal import Journal
    from swimoc.atlas.runner import assemble_output

    nc = Path(args.path)
    j = Journal(nc)
    if not j.exists():
        raise ValueError(f"no journal {j.dir} to assemble")
    stored = j.stored_definition()
    defn = parse_definition(stored["definition"], source=stored.get("source", ""))
    ds = assemble_output(defn, nc, j)
    print(f"{nc}: {ds.attrs['points_done']}/{ds.attrs['points_total']} points", file=sys.stderr)
    return 0


def run_atlas(args) -> int:
    """Run the ``atlas`` sub-command in ``args`` (from :func:`add_atlas_parser`); returns the exit status.

    Errors are reported on stderr as one line: bad input and definition
    mismatches give status 2, a sweep locked by another run status 1.
    """
    from swimoc.atlas.journal import SweepLocked
    from swimoc.cli_common import one_line, report_error

    cmd = {"run": _cmd_run, "info": _cmd_info, "plot": _cmd_plot, "assemble": _cmd_assemble}[args.atlas_command]
    try:
        return int(cmd(args) or 0)
    except SweepLocked as exc:
        print(f"swimoc: error: {one_line(exc)}", file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - one line per error (swimoc.cli.report_error)
        return report_error(exc)
    except KeyboardInterrupt as exc:
        return report_error(exc)


def main(argv: Sequence[str] | None = None) -> int:
    """Stand-alone entry point: ``python -m swimoc.atlas.cli run FILE.toml ...``.

    Accepts both ``run FILE`` and ``atlas run FILE``.
    """
    from swimoc.cli_common import report_error

    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] != "atlas":
        argv = ["atlas"] + argv
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else 0
    except Exception as exc:  # noqa: BLE001 - usage errors: one line, exit 2
        return report_error(exc)
    return run_atlas(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
