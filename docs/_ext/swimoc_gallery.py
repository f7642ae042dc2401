"""Sphinx extension: a gallery page per ``problems/*.py`` script, drawn from the stored results.

Nothing is executed: each page shows the script's docstring (physics, question, how to run, what to
expect), the figures it stored under ``results/`` (the directories its docstring names) and its
source.  The atlas definitions ``problems/atlases/*.toml`` get one page with their stored figures.
Pages are written to ``docs/gallery/`` when the build starts (``builder-inited``).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: Scripts that only orchestrate others (no figures of their own).
SKIP = {"regenerate_all.py"}
MAX_FIGURES = 8


def _title(doc: str, fallback: str) -> str:
    first = doc.strip().splitlines()[0].strip() if doc.strip() else fallback
    return first.rstrip(".")


def _result_dirs(doc: str, source: str) -> list[Path]:
    names = re.findall(r"results/([A-Za-z0-9_]+)", doc + "\n" + source)
    out = []
    for n in dict.fromkeys(names):
        d = ROOT / "results" / n
        if d.is_dir():
            out.append(d)
    return out


def _figures(dirs: list[Path]) -> list[Path]:
    figs: list[Path] = []
    for d in dirs:
        figs += sorted(d.glob("*.png"))
    return figs[:MAX_FIGURES]


def _rst_literal(text: str) -> str:
    return "\n".join(("   " + ln) if ln.strip() else "" for ln in text.strip("\n").splitlines())


def _script_page(script: Path, out: Path) -> tuple[str, str, Path | None]:
    source = script.read_text()
    doc = ast.get_docstring(ast.parse(source)) or ""
    title = _title(doc, script.stem)
    figs = _figures(_result_dirs(doc, source))
    rel = lambda p: Path("..") / ".." / p.relative_to(ROOT)  # noqa: E731 - from docs/gallery/
    lines = [title, "=" * len(title), "", f"``problems/{script.name}``", "", "::", "", _rst_literal(doc), ""]
    if figs:
        lines += ["Stored results", "--------------", ""]
        for f in figs:
            lines += [f".. figure:: {rel(f).as_posix()}", "   :width: 90%", "", f"   ``{f.relative_to(ROOT)}``", ""]
    lines += ["Source", "------", "", f".. literalinclude:: {rel(script).as_posix()}", "   :language: python", ""]
    out.write_text("\n".join(lines))
    return title, script.stem, figs[0] if figs else None


def _atlas_page(out: Path) -> tuple[str, str, Path | None] | None:
    defs = sorted((ROOT / "problems" / "atlases").glob("*.toml"))
    if not defs:
        return None
    title = "Motility atlases"
    rel = lambda p: Path("..") / ".." / p.relative_to(ROOT)  # noqa: E731
    lines = [title, "=" * len(title), "",
             "Parameter sweeps defined in TOML (``swimoc atlas run problems/atlases/<name>.toml``), stored as netCDF "
             "under ``results/atlases/`` and drawn by ``swimoc atlas plot``.", ""]
    first = None
    for d in defs:
        head = d.stem
        lines += [head, "-" * len(head), "", f".. literalinclude:: {rel(d).as_posix()}", "   :language: toml", ""]
        for f in sorted((ROOT / "results" / "atlases").glob(f"{d.stem}_*.png"))[:4]:
            first = first or f
            lines += [f".. figure:: {rel(f).as_posix()}", "   :width: 80%", "", f"   ``{f.relative_to(ROOT)}``", ""]
    out.write_text("\n".join(lines))
    return title, "atlases", first


def write_gallery(gallery: Path) -> list[tuple[str, str, Path | None]]:
    """Write one page per problem script (and the atlases) plus ``index.rst``; return (title, page, thumb)."""
    gallery.mkdir(parents=True, exist_ok=True)
    entries = []
    for script in sorted((ROOT / "problems").glob("*.py")):
        if script.name in SKIP:
            continue
        entries.append(_script_page(script, gallery / f"{script.stem}.rst"))
    at = _atlas_page(gallery / "atlases.rst")
    if at:
        entries.append(at)
    lines = ["Gallery", "=======", "",
             "Worked problems from ``problems/``: each page shows the script's own description, the figures it "
             "stored under ``results/`` (nothing is re-run to build these pages; ``python problems/<name>.py`` "
             "regenerates them, ``--plot-only`` redraws them from the stored ``.npz`` files) and its source.", ""]
    for title, page, thumb in entries:
        if thumb is not None:
            lines += [f".. image:: {(Path('..') / '..' / thumb.relative_to(ROOT)).as_posix()}", "   :width: 220px",
                      f"   :target: {page}.html", f"   :alt: {title}", ""]
        lines += [f":doc:`{page}` -- {title}", ""]
    lines += [".. toctree::", "   :hidden:", ""] + [f"   {page}" for _, page, _ in entries] + [""]
    (gallery / "index.rst").write_text("\n".join(lines))
    return entries


def _on_builder_inited(app) -> None:
    write_gallery(Path(app.srcdir) / "gallery")


def setup(app):
    """Register the gallery generator."""
    app.connect("builder-inited", _on_builder_inited)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
