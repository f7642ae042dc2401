"""Sphinx configuration of the swimoc documentation (build: python -m sphinx -W -b html docs docs/_build/html)."""

from __future__ import annotations

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))  # the gallery extension (docs/_ext/swimoc_gallery.py)
if not any((Path(p) / "swimoc" / "__init__.py").exists() for p in sys.path if p):
    sys.path.insert(0, str(ROOT))  # building from a checkout without installing swimoc

import types  # noqa: E402

import swimoc  # noqa: E402

# ``python -m`` entry points run the CLI when imported; the API scan must not execute them.
for _name in ("swimoc.__main__", "swimoc.atlas.__main__"):
    sys.modules.setdefault(_name, types.ModuleType(_name, "entry point of python -m (not imported by the docs)"))

project = "swimoc"
author = "swimoc developers"
copyright = "swimoc developers"
release = swimoc.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.intersphinx",
    "numpydoc",
    "myst_nb",
    "swimoc_gallery",
    "swimoc_docstrings",
    "swimoc_cli",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "**.ipynb_checkpoints", "jupyter_execute", "cli_commands.rst"]
templates_path = ["_templates"]
root_doc = "index"

# API pages from the docstrings (numpydoc); one page per module, generated at build time
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# notebooks: rendered from their stored outputs (the test suite executes them)
nb_execution_mode = "off"
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3

intersphinx_mapping: dict = {}
html_theme = "alabaster"
html_title = f"swimoc {release}"
html_static_path: list[str] = []
html_theme_options = {"description": "Optimal control of elastic flagellar microswimmers", "page_width": "1100px",
                      "sidebar_width": "230px"}
nitpicky = False
