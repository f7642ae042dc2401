"""Storage of results: ``.npz`` arrays + ``.json`` metadata (never pickle).

Every stored result carries provenance (:func:`swimoc.provenance.provenance`:
swimoc version, the package's own git commit and dirty flag or ``"unknown"``,
package versions, date) and whatever the caller adds (parameters, solver
stats).  Figures are redrawn from these files.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from swimoc.provenance import provenance

__all__ = ["provenance", "save_arrays", "load_arrays", "write_json", "read_json", "to_jsonable"]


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


def write_json(path: str | Path, data: Mapping[str, Any], *, with_provenance: bool = True) -> Path:
    """Write ``data`` as indented JSON (numpy values converted).

    Unless ``data`` has its own ``provenance`` entry or ``with_provenance`` is
    False, the block of :func:`swimoc.provenance.provenance` is added first, so
    every JSON file swimoc writes says which swimoc wrote it.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if with_provenance and "provenance" not in data:
        data = {"provenance": provenance(), **dict(data)}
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
    prov = provenance()  # before writing: overwriting a tracked file must not make the tree look dirty
    np.savez_compressed(path, **{k: np.asarray(v) for k, v in arrays.items()})
    write_json(path.with_suffix(".json"), {"provenance": prov, **dict(meta or {})})
    return path


def load_arrays(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Load arrays (``allow_pickle=False``) and metadata saved by :func:`save_arrays`."""
    path = Path(path).with_suffix(".npz")
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    meta_path = path.with_suffix(".json")
    meta = read_json(meta_path) if meta_path.exists() else {}
    return arrays, meta
