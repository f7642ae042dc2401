"""Helpers shared by every ``swimoc`` subcommand: the one error format, ``--swimmer FILE.toml``.

Both :mod:`swimoc.cli` (which mounts the subcommands) and the subcommands'
modules (:mod:`swimoc.atlas.cli`, :mod:`swimoc.products.ocp_cli`, ...) import these, so
they live below all of them (no import circle ``swimoc.cli <-> atlas.cli``).
Every name is re-exported by :mod:`swimoc.cli`.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["CLIError", "one_line", "ArgumentParser", "add_swimmer_file_arg", "swimmer_from_args", "report_error"]


class CLIError(Exception):
    """Bad command-line input (exit status 2)."""


def one_line(message: object) -> str:
    """``message`` as one line (newlines and runs of blanks collapsed), for ``swimoc: error: ...``."""
    text = " ".join(str(message).split())
    return text or "unknown error"


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` whose usage errors raise :class:`CLIError` instead of printing usage.

    Sub-parsers inherit the class, so every usage error of every subcommand ends
    as the single line ``swimoc: error: <message>`` (exit status 2) printed by
    :func:`main`.
    """

    def error(self, message: str):  # noqa: D102 - argparse hook
        raise CLIError(message)


def add_swimmer_file_arg(p: argparse.ArgumentParser) -> None:
    """Add ``--swimmer FILE.toml`` (a dimensional ``[swimmer]`` table, :mod:`swimoc.units`) to a subcommand."""
    p.add_argument("--swimmer", dest="swimmer_file", metavar="FILE.toml", default=None,
                   help="physical swimmer description ([swimmer] table: tail_length = \"20 um\", ...); fixes "
                        "rho, eps, r_f/L and the Cox constants, and adds a 'dimensional' block to the output")


def swimmer_from_args(args):
    """The :class:`~swimoc.units.DimensionalSwimmer` of ``--swimmer`` (None without it)."""
    path = getattr(args, "swimmer_file", None)
    if path is None:
        return None
    from swimoc.units import DimensionalSwimmer

    return DimensionalSwimmer.from_toml(path)


def report_error(exc: BaseException) -> int:
    """Print the one-line message for ``exc`` on stderr and return its exit status.

    Usage and input errors (:class:`CLIError`, ``ValueError``, ``OSError``, ...)
    give ``swimoc: error: <message>`` and 2; solver failures (``SolverError``)
    ``swimoc: solver failed: <message>`` and 1; an interrupt 130; anything else
    is an internal error, ``swimoc: error: internal error (<type>): <message>``
    and 1 (set ``SWIMOC_DEBUG=1`` to get the traceback instead).
    """
    import os

    from swimoc.solvers.result import SolverError

    if isinstance(exc, KeyboardInterrupt):
        print("swimoc: error: interrupted", file=sys.stderr)
        return 130
    if isinstance(exc, SolverError):
        print(f"swimoc: solver failed: {one_line(exc)}", file=sys.stderr)
        return 1
    if isinstance(exc, (CLIError, ValueError, OSError, KeyError, OverflowError)):
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"swimoc: error: {one_line(msg)}", file=sys.stderr)
        return 2
    if os.environ.get("SWIMOC_DEBUG"):
        raise exc
    print(f"swimoc: error: internal error ({type(exc).__name__}): {one_line(exc)}", file=sys.stderr)
    return 1
