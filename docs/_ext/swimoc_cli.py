"""Sphinx extension: the command-line reference, generated from ``swimoc.cli.build_parser()``.

Every (sub)command's ``--help`` text is written verbatim (a literal block under its own heading) to
``docs/cli_commands.rst`` when the build starts, so the reference is always the parser's own and no
help string is parsed as reST.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path


def _subcommands(parser: argparse.ArgumentParser):
    for action in parser._actions:  # argparse keeps subparsers as an action
        if isinstance(action, argparse._SubParsersAction):
            yield from action.choices.items()


def _walk(parser: argparse.ArgumentParser, path: tuple[str, ...]):
    yield path, parser
    for name, sub in _subcommands(parser):
        yield from _walk(sub, path + (name,))


def cli_reference(prog: str = "swimoc") -> str:
    """reST text: one section per command, its help as a literal block."""
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        from swimoc.cli import build_parser

        lines = []
        for path, p in _walk(build_parser(), (prog,)):
            title = " ".join(path)
            mark = "-" if len(path) <= 2 else "~"
            lines += [title, mark * len(title), "", "::", ""]
            lines += [("   " + ln).rstrip() for ln in p.format_help().splitlines()]
            lines += [""]
        return "\n".join(lines) + "\n"
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old


def _on_builder_inited(app) -> None:
    out = Path(app.srcdir) / "cli_commands.rst"
    text = cli_reference()
    if not out.exists() or out.read_text() != text:
        out.write_text(text)


def setup(app):
    """Register the CLI-reference generator."""
    app.connect("builder-inited", _on_builder_inited)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
