"""Build hook: record swimoc's own git commit and dirty flag in the built package.

All metadata lives in ``pyproject.toml``; this file only adds a ``build_py``
step that writes ``swimoc/_version.py`` into the build directory (never into
the source tree), read by :mod:`swimoc.provenance` at run time.  The commit is
that of the checkout holding this ``setup.py`` -- ``"unknown"`` when it is not
the top level of a git work tree (an sdist, a copy).
"""

import os
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent


def _git(*args):
    env = {k: v for k, v in os.environ.items() if not k.startswith("GIT_")}
    env["GIT_OPTIONAL_LOCKS"] = "0"
    try:
        out = subprocess.run(["git", *args], cwd=HERE, capture_output=True, text=True, timeout=20, env=env)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def _commit():
    top = _git("rev-parse", "--show-toplevel")
    if top is None or Path(top).resolve() != HERE:
        return "unknown", "unknown"
    head = _git("rev-parse", "--verify", "HEAD")
    status = _git("status", "--porcelain", "--untracked-files=no")
    if not head or status is None:
        return "unknown", "unknown"
    return head, bool(status)


class BuildPyWithCommit(build_py):
    """``build_py`` that also writes ``swimoc/_version.py`` (commit, dirty flag) into the build."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return  # editable installs run from the source tree, read live by swimoc.provenance
        commit, dirty = _commit()
        target = Path(self.build_lib) / "swimoc" / "_version.py"
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text('"""Written by setup.py at build time (see swimoc.provenance)."""\n'
                          f"GIT_COMMIT = {commit!r}\nGIT_DIRTY = {dirty!r}\n")


setup(cmdclass={"build_py": BuildPyWithCommit})
