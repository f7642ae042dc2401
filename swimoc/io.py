"""Storage of results: ``.npz`` arrays + ``.json`` metadata (never pickle).

Every stored result carries provenance: swimoc version, git commit (if the
code runs from a git checkout), package versions, date, and whatever the
caller adds (parameters, solver stats).  Figures are redrawn from these files.
"""

from __future__ import annotations

import datetime as _dt
import json
import platform
import subprocess
from pathlib import Path
from typing import Any, Mapping

import numpy as np

__all__ = ["provenance", "save_arrays", "load_arrays", "write_json", "read_json", "to_jsonable"]


def _git_commit() -> str | None:
    """HEAD of the git checkout holding this package, else of the working directory (scripts run from
    the project root with swimoc installed non-editably), else None."""
    for where in (Path(__file__).resolve().parent, Path.cwd()):
        try:
            out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, timeout=5)
        except (OSError, subprocess.SubprocessError):
            continue
        if out.returncode == 0 and out.stdout.strip():
            return out.stdout.strip()
    return None


def provenance() -> dict[str, Any]:
    """swimoc version, git commit, Python and package versions, UTC date."""
    import casadi
    import matplotlib
    import scipy

    from swimoc import __version__

    return {
        "swimoc": __version__,
        "git_commit": _git_commit(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "casadi": casadi.__version__,
        "matplotlib": matplotlib.__version__,
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays (recursively) into JSON-serialisable Python objects."""
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None if np.isnan(obj) else ("inf" if obj > 0 else "-inf")
    return obj


def write_json(path: str | Path, data: Mapping[str, Any]) -> Path:
    """Write ``data`` as indented JSON (numpy values converted)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(to_jsonable(data), indent=2, sort_keys=False) + "\n")
    return path


def read_json(path: str | Path) -> dict[str, Any]:
    """Read a JSON file."""
    return json.loads(Path(path).read_text())


def save_arrays(path: str | Path, arrays: Mapping[str, np.ndarray], meta: Mapping[str, Any] | None = None) -> Path:
    """Save ``arrays`` to ``path`` (.npz) and ``meta`` + provenance to the sibling ``.json``.

    Returns the ``.npz`` path.
    """
    path = Path(path).with_suffix(".npz")
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **{k: np.asarray(v) for k, v in arrays.items()})
    write_json(path.with_suffix(".json"), {"provenance": provenance(), **dict(meta or {})})
    return path


def load_arrays(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Load arrays (``allow_pickle=False``) and metadata saved by :func:`save_arrays`."""
    path = Path(path).with_suffix(".npz")
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    meta_path = path.with_suffix(".json")
    meta = read_json(meta_path) if meta_path.exists() else {}
    return arrays, meta
