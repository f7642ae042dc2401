"""Sphinx extension: read swimoc's plain-text docstrings as reST without false alarms.

swimoc's docstrings write absolute values the way one writes them in plain text, ``|tau~| <= tau_max``;
in reST ``|tau~|`` is a substitution reference, and an undefined one is an error.  This hook escapes
such bars (outside inline literals and literal blocks), lengthens section underlines that are
shorter than their titles, and indents a flush-left paragraph after a ``::`` line (a plain-text
equation block) so that it reads as the literal block it is meant to be, before the docstring is parsed, so that the build can run with warnings as
errors and still flag real markup mistakes.
"""

from __future__ import annotations

import re

_BARS = re.compile(r"(?<![\\|`])\|(?=[^\s|])([^|`\n]*?[^\s|\\])\|(?![|`_])")


def escape_bars(line: str) -> str:
    """Escape ``|x|`` pairs outside ````literal```` spans of one line (table rows are left alone)."""
    s = line.strip()
    if (s.startswith("|") and s.endswith("|") and s.count("|") > 2) or s.startswith(("+-", "+=")):
        return line
    parts = line.split("``")
    for i in range(0, len(parts), 2):  # even parts are outside inline literals
        parts[i] = _BARS.sub(r"\\|\1\\|", parts[i])
    return "``".join(parts)


_UNDERLINE = re.compile(r"^(\s*)([-=~^\"'`#*+])\2{2,}\s*$")


def fix_underlines(lines: list[str]) -> None:
    """Lengthen section underlines shorter than their title (in place)."""
    for i in range(1, len(lines)):
        m = _UNDERLINE.match(lines[i])
        title = lines[i - 1].rstrip()
        if m and title.strip() and not _UNDERLINE.match(title) and len(lines[i].rstrip()) < len(title):
            lines[i] = m.group(1) + m.group(2) * (len(title) - len(m.group(1)))


def indent_flush_literals(lines: list[str]) -> None:
    """Indent a flush-left paragraph that follows a ``::`` line (plain-text equation blocks), in place."""
    i = 0
    while i < len(lines) - 2:
        if lines[i].rstrip().endswith("::") and not lines[i + 1].strip():
            base = len(lines[i]) - len(lines[i].lstrip())
            j = i + 2
            first = lines[j] if j < len(lines) else ""
            if first.strip() and len(first) - len(first.lstrip()) <= base:
                while j < len(lines) and lines[j].strip():
                    lines[j] = " " * (base + 4) + lines[j]
                    j += 1
            i = j
        else:
            i += 1


def _process(app, what, name, obj, options, lines) -> None:
    fix_underlines(lines)
    indent_flush_literals(lines)
    in_literal = False
    for i, ln in enumerate(lines):
        if in_literal:
            if ln.strip() and not ln.startswith((" ", "\t")):
                in_literal = False
            else:
                continue
        lines[i] = escape_bars(ln)
        if ln.rstrip().endswith("::"):
            in_literal = True


def setup(app):
    """Register the docstring hook (before numpydoc's)."""
    app.connect("autodoc-process-docstring", _process, priority=400)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
