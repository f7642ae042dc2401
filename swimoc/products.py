"""Helpers shared by the scripts in ``problems/``: logging, options metadata, compute-then-plot runs.

The scripts follow simulate -> store -> plot: each figure has a ``compute``
step that stores ``.npz`` + ``.json`` and a ``plot`` step that draws from the
stored files only (``--plot-only`` skips the first).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

__all__ = ["stderr_logger", "options_to_dict", "run_figures", "figure_parser", "selected_figures"]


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
                log: Callable[[str], None]) -> None:
    """For each figure: ``compute[f](opts)`` (unless ``plot_only``), then ``plot[f](opts)``, timing both."""
    for f in figures:
        if not plot_only:
            t0 = time.perf_counter()
            path = compute[f](opts)
            log(f"{f}: computed -> {path} ({time.perf_counter() - t0:.2f} s)")
        t0 = time.perf_counter()
        png = plot[f](opts)
        log(f"{f}: drawn -> {png} ({time.perf_counter() - t0:.2f} s)")


def figure_parser(description: str, figures: tuple[str, ...], default_out: Path) -> argparse.ArgumentParser:
    """An argument parser with the options every figure script shares: --out, --plot-only, --only."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--out", type=Path, default=default_out, help=f"output directory (default {default_out})")
    ap.add_argument("--plot-only", action="store_true", help="redraw the PNGs from the stored .npz files")
    ap.add_argument("--only", default=",".join(figures), help=f"comma-separated subset of {','.join(figures)}")
    return ap


def selected_figures(ap: argparse.ArgumentParser, args: argparse.Namespace, figures: tuple[str, ...]) -> tuple:
    """The figures named by ``--only`` (an argparse error for unknown ones)."""
    figs = tuple(f.strip() for f in args.only.split(",") if f.strip())
    bad = [f for f in figs if f not in figures]
    if bad:
        ap.error(f"unknown figure(s) {bad}; choose from {figures}")
    return figs
