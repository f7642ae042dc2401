"""Provenance of every output file: which swimoc (commit, dirty flag) and which libraries wrote it.

The commit is that of the swimoc *package*, never of the directory the user
runs from:

* running from a source tree (``PYTHONPATH=<checkout>`` or an editable
  install): the package directory must be ``<git top level>/swimoc`` of a
  checkout holding ``pyproject.toml``; its ``HEAD`` and ``git status`` are read
  (``commit_source = "source tree"``);
* installed (``pip install .``): ``setup.py``'s ``build_py`` hook records the
  commit and dirty flag of the checkout it was built from in
  ``swimoc/_version.py`` inside the wheel (``commit_source = "recorded at
  build"``);
* otherwise (an sdist built outside git, a copied tree, no ``git``) the
  commit and the dirty flag are the string ``"unknown"``.

A git repository that merely *contains* the installed package (a virtual
environment inside some project) is not taken for swimoc's: its top level
must be the package's own parent directory.

The lookup runs once per process (``git`` is not asked again for every file).
"""

from __future__ import annotations

import datetime as _dt
import functools
import os
import platform
import subprocess
from pathlib import Path
from typing import Any

__all__ = ["provenance", "package_commit", "source_tree_commit", "UNKNOWN"]

#: The explicit value of a commit or dirty flag that cannot be determined.
UNKNOWN = "unknown"

_PACKAGE_DIR = Path(__file__).resolve().parent


def _git(args: list[str], cwd: Path) -> str | None:
    """``git args`` in ``cwd`` (ignoring GIT_DIR & co. of the caller's environment); stdout or None."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("GIT_")}
    env["GIT_OPTIONAL_LOCKS"] = "0"  # never write the index while the user works in the tree
    try:
        out = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, timeout=10, env=env)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def source_tree_commit(package_dir: str | Path = _PACKAGE_DIR) -> tuple[str, bool] | None:
    """``(HEAD commit, dirty)`` of the swimoc checkout whose ``swimoc/`` is ``package_dir``, else None.

    Parameters
    ----------
    package_dir : path
        The package directory (default: this installed/imported package).

    Returns
    -------
    tuple or None
        None unless ``package_dir`` is exactly ``<top level>/swimoc`` of a git
        work tree with a ``pyproject.toml`` (so an unrelated repository around
        an installed copy is never used).  ``dirty`` is True if tracked files
        differ from ``HEAD`` (untracked files are ignored).
    """
    package_dir = Path(package_dir).resolve()
    top = _git(["rev-parse", "--show-toplevel"], package_dir)
    if top is None:
        return None
    top_dir = Path(top.strip()).resolve()
    if top_dir / "swimoc" != package_dir or not (top_dir / "pyproject.toml").is_file():
        return None
    head = _git(["rev-parse", "--verify", "HEAD"], top_dir)
    status = _git(["status", "--porcelain", "--untracked-files=no"], top_dir)
    if head is None or status is None:
        return None
    return head.strip(), bool(status.strip())


def _recorded() -> tuple[str, Any] | None:
    """``(commit, dirty)`` written into ``swimoc/_version.py`` by the build hook, if present."""
    try:
        from swimoc import _version  # type: ignore[attr-defined]
    except ImportError:
        return None
    commit = getattr(_version, "GIT_COMMIT", None) or UNKNOWN
    dirty = getattr(_version, "GIT_DIRTY", None)
    return str(commit), (UNKNOWN if dirty is None else dirty)


@functools.lru_cache(maxsize=1)
def package_commit() -> dict[str, Any]:
    """The package's own commit: ``{"git_commit", "git_dirty", "commit_source"}``.

    ``git_commit`` is a 40-hex string or ``"unknown"``; ``git_dirty`` True,
    False or ``"unknown"``; ``commit_source`` one of ``"source tree"``,
    ``"recorded at build"``, ``"unknown"``.  Cached for the process.
    """
    live = source_tree_commit()
    if live is not None:
        return {"git_commit": live[0], "git_dirty": live[1], "commit_source": "source tree"}
    rec = _recorded()
    if rec is not None and rec[0] != UNKNOWN:
        return {"git_commit": rec[0], "git_dirty": rec[1], "commit_source": "recorded at build"}
    return {"git_commit": UNKNOWN, "git_dirty": UNKNOWN, "commit_source": UNKNOWN}


def _versions() -> dict[str, str]:
    # installed distributions' versions, read from their metadata: importing xarray or matplotlib
    # just to ask would cost a simulate call most of its start-up time
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for mod in ("numpy", "scipy", "casadi", "matplotlib", "xarray", "netCDF4"):
        try:
            out[mod] = str(version(mod))
        except (PackageNotFoundError, ValueError):  # an optional library missing
            out[mod] = UNKNOWN
    return out


def provenance() -> dict[str, Any]:
    """The provenance block every swimoc output file carries.

    Returns
    -------
    dict
        ``swimoc`` (version), ``git_commit``, ``git_dirty``, ``commit_source``
        (see :func:`package_commit`), ``python``, the versions of ``numpy``,
        ``scipy``, ``casadi``, ``matplotlib``, ``xarray``, ``netCDF4``, and
        ``date`` (UTC, ISO 8601).  All values are strings or booleans, so the
        block fits JSON and netCDF attributes alike.
    """
    from swimoc import __version__

    return {
        "swimoc": __version__,
        **package_commit(),
        "python": platform.python_version(),
        **_versions(),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
