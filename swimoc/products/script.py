"""The one framework of the scripts in ``problems/``: simulate -> store -> plot, one step per product.

A script declares its products as :class:`Step` s (a ``compute`` that solves
and stores ``.npz`` + ``.json`` through :mod:`swimoc.products.store`, and a
``plot`` that draws from the stored files only) and hands them to a
:class:`ProblemScript`, which supplies the shared command line
(``--out``, ``--plot-only``, ``--no-plot``, ``--only``, plus the script's own options), the
progress log on stderr, the timing of every step and the exit status::

    from swimoc.products import ProblemScript, Step

    def compute_thrust(opts):        # simulate -> store; returns the stored path
        ...
        return save_arrays(opts.out / "thrust.npz", arrays, meta)

    def plot_thrust(opts):           # stored files -> figure; returns the PNG path
        arrays, meta = load_arrays(opts.out / "thrust.npz")
        ...

    SCRIPT = ProblemScript(
        name="external_thrust", description=__doc__.splitlines()[0],
        steps=(Step("thrust", compute_thrust, plot_thrust),),
        default_out=ROOT / "results" / "external_thrust",
        add_arguments=lambda ap: ap.add_argument("--intervals", type=int, default=40),
        options=lambda args: Options(out=args.out, intervals=args.intervals))

    if __name__ == "__main__":
        sys.exit(SCRIPT.main())

``options`` turns the parsed arguments into the script's (frozen) options
object handed to every step; without it the ``argparse.Namespace`` itself is
passed.  ``report(opts)``, if given, returns a short summary printed on stdout
after a successful run (read from the stored files).  A step whose computation fails raises :class:`StepFailed` (exit
status 1, its message on stderr, later steps skipped); bad input raises
``ValueError`` (exit status 2, one line).  ``--plot-only`` redraws every
selected figure from the stored files, ``--no-plot`` computes and stores
without drawing; ``--only a,b`` runs a subset.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

__all__ = ["Step", "StepFailed", "ProblemScript", "stderr_logger", "options_to_dict", "run_figures",
           "figure_parser", "selected_figures", "stored_text_report"]


def stderr_logger(prefix: str) -> Callable[[str], None]:
    """A progress logger writing ``[prefix] message`` lines to stderr."""

    def log(msg: str) -> None:
        """Progress line to stderr."""
        print(f"[{prefix}] {msg}", file=sys.stderr, flush=True)

    return log


def options_to_dict(opts: Any, root: Path) -> dict:
    """JSON-ready dict of a frozen options dataclass; its ``out`` path relative to ``root`` when inside it."""
    d = asdict(opts)
    if "out" in d:
        out = Path(d["out"]).resolve()
        d["out"] = str(out.relative_to(root)) if out.is_relative_to(root) else str(out)
    return d


def run_figures(figures: Iterable[str], compute: Mapping[str, Callable[[Any], Any]],
                plot: Mapping[str, Callable[[Any], Any]], opts: Any, *, plot_only: bool,
                log: Callable[[str], None], no_plot: bool = False) -> None:
    """For each figure: ``compute[f](opts)`` (unless ``plot_only``), then ``plot[f](opts)`` (unless ``no_plot``),
    timing both."""
    if plot_only and no_plot:
        raise ValueError("--plot-only and --no-plot exclude each other")
    for f in figures:
        if not plot_only and compute.get(f) is not None:
            t0 = time.perf_counter()
            path = compute[f](opts)
            log(f"{f}: computed -> {path} ({time.perf_counter() - t0:.2f} s)")
        if plot.get(f) is not None and not no_plot:
            t0 = time.perf_counter()
            png = plot[f](opts)
            log(f"{f}: drawn -> {png} ({time.perf_counter() - t0:.2f} s)")


def figure_parser(description: str, figures: tuple[str, ...], default_out: Path) -> argparse.ArgumentParser:
    """An argument parser with the options every figure script shares: --out, --plot-only, --no-plot, --only."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--out", type=Path, default=default_out, help=f"output directory (default {default_out})")
    ap.add_argument("--plot-only", action="store_true", help="redraw the PNGs from the stored .npz files")
    ap.add_argument("--no-plot", action="store_true", help="compute and store only, draw nothing")
    ap.add_argument("--only", default=",".join(figures), help=f"comma-separated subset of {','.join(figures)}")
    return ap


def selected_figures(ap: argparse.ArgumentParser, args: argparse.Namespace, figures: tuple[str, ...]) -> tuple:
    """The figures named by ``--only`` (an argparse error for unknown ones)."""
    figs = tuple(f.strip() for f in args.only.split(",") if f.strip())
    bad = [f for f in figs if f not in figures]
    if bad:
        ap.error(f"unknown figure(s) {bad}; choose from {figures}")
    return figs


def stored_text_report(filename: str) -> Callable[[Any], str]:
    """A :class:`ProblemScript` ``report``: the stored text file ``filename`` under ``opts.out``.

    Parameters
    ----------
    filename : str
        File name relative to the script's ``--out`` folder (e.g. a Markdown table).

    Returns
    -------
    callable
        ``report(opts) -> str``: the file's text, or ``''`` when it has not been written yet.
    """

    def report(opts) -> str:
        path = Path(opts.out) / filename
        return path.read_text() if path.exists() else ""

    return report


class StepFailed(RuntimeError):
    """A step's computation failed (a solver reported failure): exit status 1, no answer stored as one."""


@dataclass(frozen=True)
class Step:
    """One product of a script.

    Parameters
    ----------
    name : str
        Name used by ``--only`` and in the log.
    compute : callable, optional
        ``compute(opts)``: simulate and store; returns what it stored (a path,
        for the log).  None for plot-only steps.
    plot : callable, optional
        ``plot(opts)``: draw from the stored files only; returns the figure
        path(s).  None for steps without a figure (tables, studies).
    """

    name: str
    compute: Callable[[Any], Any] | None = None
    plot: Callable[[Any], Any] | None = None


@dataclass(frozen=True)
class ProblemScript:
    """A ``problems/`` script: its steps and its command line (see the module docstring).

    Parameters
    ----------
    name : str
        Prefix of the progress log (``[name] ...`` on stderr).
    description : str
        ``--help`` text (the first line of the script's docstring).
    steps : tuple of Step
        The products, in the order they run.
    default_out : Path
        Default of ``--out``.
    options : callable, optional
        ``options(args) -> opts`` handed to every step (default: the parsed
        ``argparse.Namespace``).
    add_arguments : callable, optional
        ``add_arguments(parser)`` adds the script's own options.
    report : callable, optional
        ``report(opts) -> str``: summary printed on stdout after a successful run.
    """

    name: str
    description: str
    steps: tuple[Step, ...]
    default_out: Path
    options: Callable[[argparse.Namespace], Any] | None = None
    add_arguments: Callable[[argparse.ArgumentParser], Any] | None = None
    report: Callable[[Any], str] | None = None

    def __post_init__(self) -> None:
        names = [s.name for s in self.steps]
        if not names or len(set(names)) != len(names):
            raise ValueError(f"steps must be non-empty with distinct names, got {names}")

    @property
    def step_names(self) -> tuple[str, ...]:
        """Names of the steps."""
        return tuple(s.name for s in self.steps)

    def parser(self) -> argparse.ArgumentParser:
        """The script's argument parser (shared options + the script's own)."""
        ap = figure_parser(self.description, self.step_names, Path(self.default_out))
        if self.add_arguments is not None:
            self.add_arguments(ap)
        return ap

    def run(self, opts: Any, only: Sequence[str] | None = None, *, plot_only: bool = False,
            log: Callable[[str], None] | None = None, no_plot: bool = False) -> None:
        """Run the selected steps (all by default): compute (unless ``plot_only``), then plot (unless ``no_plot``)."""
        steps = {s.name: s for s in self.steps}
        run_figures(tuple(only) if only is not None else self.step_names,
                    {n: s.compute for n, s in steps.items()}, {n: s.plot for n, s in steps.items()}, opts,
                    plot_only=plot_only, log=log or stderr_logger(self.name), no_plot=no_plot)

    def main(self, argv: Sequence[str] | None = None) -> int:
        """Parse ``argv``, run, and return the exit status (0 done, 1 a step failed, 2 bad input)."""
        ap = self.parser()
        args = ap.parse_args(argv)
        only = selected_figures(ap, args, self.step_names)
        log = stderr_logger(self.name)
        try:
            opts = self.options(args) if self.options is not None else args
            self.run(opts, only, plot_only=args.plot_only, log=log, no_plot=args.no_plot)
            if self.report is not None:
                text = self.report(opts)
                if text:
                    print(text)
        except StepFailed as exc:
            print(f"{self.name}: failed: {exc}", file=sys.stderr)
            return 1
        except ValueError as exc:
            print(f"{self.name}: error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}",
                  file=sys.stderr)
            return 2
        return 0
