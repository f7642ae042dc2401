"""The one store of swimoc: arrays in ``.npz`` (or netCDF) with a JSON side-car carrying one provenance block.

Every product that swimoc writes -- a periodic orbit, an optimal gait, a paper
figure's data, an atlas -- goes through this module:

* :func:`save_arrays` / :func:`load_arrays`: ``name.npz`` (never pickled;
  loaded with ``allow_pickle=False``) and ``name.json`` beside it;
* :func:`write_sidecar` / :func:`read_sidecar`: the JSON side-car of any data
  file (e.g. an atlas's ``.nc``);
* :func:`write_json` / :func:`read_json`: a JSON document on its own.

Each JSON file carries exactly one ``provenance`` block, made by
:func:`provenance_block` (:func:`swimoc.provenance.provenance`: swimoc version,
the package's own commit and dirty flag or ``"unknown"``, library versions,
date); a document that already holds one keeps it.  Figures are redrawn from
these files only.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping

import numpy as np

__all__ = ["provenance_block", "to_jsonable", "write_json", "read_json", "save_arrays", "load_arrays",
           "sidecar_path", "write_sidecar", "read_sidecar"]


def provenance_block(**extra: Any) -> dict[str, Any]:
    """The provenance block of every stored product (plus ``extra`` entries, e.g. a writer's library version)."""
    from swimoc.provenance import provenance

    return {**provenance(), **extra}


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays (recursively) into JSON-serialisable Python objects.

    Non-finite floats become ``None`` (NaN) or the strings ``"inf"``/``"-inf"``.
    """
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
    """Write ``data`` as indented JSON (numpy values converted); returns the path.

    Unless ``data`` has its own ``provenance`` entry or ``with_provenance`` is
    False, the block of :func:`provenance_block` is put first, so every JSON
    file swimoc writes says which swimoc wrote it.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if with_provenance and "provenance" not in data:
        data = {"provenance": provenance_block(), **dict(data)}
    path.write_text(json.dumps(to_jsonable(data), indent=2, sort_keys=False) + "\n")
    return path


def read_json(path: str | Path) -> dict[str, Any]:
    """Read a JSON file."""
    return json.loads(Path(path).read_text())


def save_arrays(path: str | Path, arrays: Mapping[str, np.ndarray], meta: Mapping[str, Any] | None = None) -> Path:
    """Save ``arrays`` to ``path`` (.npz, compressed) and ``meta`` + provenance to the sibling ``.json``.

    Returns the ``.npz`` path.  Object arrays are refused (ValueError naming the
    array): they could only be pickled.
    """
    path = Path(path).with_suffix(".npz")
    arrs = {k: np.asarray(v) for k, v in arrays.items()}
    for k, v in arrs.items():
        if v.dtype.hasobject:
            raise ValueError(f"array {k!r} has dtype object, which only pickle could store; store numbers or "
                             "strings (or put it in the JSON metadata)")
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = dict(meta or {})
    if "provenance" not in meta:  # before writing: overwriting a tracked file must not make the tree look dirty
        meta = {"provenance": provenance_block(), **meta}
    np.savez_compressed(path, **arrs)
    write_sidecar(path, meta)
    return path


def load_arrays(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Load arrays (``allow_pickle=False``) and the side-car metadata saved by :func:`save_arrays`."""
    path = Path(path).with_suffix(".npz")
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    return arrays, read_sidecar(path)


def sidecar_path(data_path: str | Path) -> Path:
    """The JSON side-car of a data file: same name, suffix ``.json``."""
    return Path(data_path).with_suffix(".json")


def write_sidecar(data_path: str | Path, meta: Mapping[str, Any]) -> Path:
    """Write the JSON side-car (``meta`` + one provenance block) of ``data_path``; returns its path."""
    return write_json(sidecar_path(data_path), dict(meta))


def read_sidecar(data_path: str | Path) -> dict[str, Any]:
    """The side-car metadata of ``data_path`` (empty if there is none)."""
    p = sidecar_path(data_path)
    return read_json(p) if p.exists() else {}
