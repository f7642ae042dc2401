"""Assembling journaled chunks into an xarray Dataset; netCDF storage.

The dataset has one dimension per sweep axis (coordinates = axis values) and
one variable per output; the fixed parameters are scalar coordinates.  Its
attributes hold the full sweep definition (canonical JSON and the TOML
source), its hash, and the provenance (:func:`swimoc.products.store.provenance_block`, plus
the xarray / netCDF4 versions).  Status variables are int8 codes with CF
``flag_values`` / ``flag_meanings`` and a human ``legend`` attribute.
"""

from __future__ import annotations

import json
import os
import uuid
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from swimoc.atlas.definition import SweepDefinition, parse_definition
from swimoc.atlas.journal import Journal, _fsync_dir
from swimoc.atlas.ncwrite import PlainAtlas, write_plain
from swimoc.atlas.point import STATUS, STATUS_CODES, point_variables, status_legend
from swimoc.registry import swimmer

__all__ = ["VARIABLES", "assemble", "assemble_plain", "AtlasArrays", "write_atlas", "open_atlas", "definition_of", "status_counts", "seed_journal"]

#: Long names and units of the dataset variables (lengths in tail lengths L).
VARIABLES: dict[str, tuple[str, str]] = {
    "dQ_x": ("net cargo displacement per period, e1 component (periodic orbit)", "L"),
    "dQ_y": ("net cargo displacement per period, e2 component (periodic orbit)", "L"),
    "dQ_abs": ("|net cargo displacement| per period (periodic orbit)", "L"),
    "dphi": ("net cargo rotation per period (periodic orbit)", "rad"),
    "torque_max": ("max |tau~| over the cycle, tau~ = torque / eps (periodic orbit)", "B/L"),
    "residual": ("residual of the periodic-orbit solver", "1"),
    "dQ_x_fo": ("first-order (small eps) displacement per period, e1 component", "L"),
    "dQ_y_fo": ("first-order (small eps) displacement per period, e2 component", "L"),
    "dQ_abs_fo": ("first-order |displacement| per period", "L"),
    "dphi_fo": ("first-order net rotation per period", "rad"),
    "ratio_dQ_x": ("dQ_x / dQ_x_fo (numerical over first order; NaN where dQ_x_fo ~ 0)", "1"),
    "ratio_dQ_abs": ("dQ_abs / dQ_abs_fo (numerical over first order)", "1"),
    "ratio_dphi": ("dphi / dphi_fo (numerical over first order; NaN where dphi_fo ~ 0)", "1"),
    "opt_objective": ("objective value of the optimal gait", "1"),
    "opt_dQ_x": ("displacement per period of the optimal gait, e1 component", "L"),
    "opt_dQ_y": ("displacement per period of the optimal gait, e2 component", "L"),
    "opt_dphi": ("rotation per period of the optimal gait", "rad"),
    "opt_torque_max": ("max |tau~| of the optimal gait", "B/L"),
    "opt_baseline": ("objective value of the best sinusoid under the same constraints", "1"),
    "gain": ("objective of the optimal gait over that of the best sinusoid (same torque bound)", "1"),
    "opt_gait": ("optimal gait (swimoc gait spec)", ""),
    "opt_return_status": ("NLP solver return status of the optimal-control solve", ""),
    "opt_start": ("start (initial guess) that won; the next point on the line tries it first", ""),
    "opt_resim_objective": ("objective of the optimal gait re-simulated by the orbit solver", "1"),
    "opt_monotone": ("1 if opt_objective >= that of the previous point on the warm-start line (smaller bound), "
                     "0 if not (opt_note says by how much), NaN on the first point", "1"),
    "gain_monotone": ("1 if gain >= that of the previous point on the warm-start line, 0 if not, NaN first", "1"),
    "opt_problem": ("the problem the optimal-control solve solved (bounds, regularisation)", ""),
    "opt_note": ("why a point is not monotone along its line (empty if it is)", ""),
    "error_estimate": ("relative error estimate of the orbit (nonlinear tail: two resolutions)", "1"),
    "max_deflection": ("max tail deflection over the tail and the cycle (periodic orbit)", "L"),
    "validity_flags": ("model-validity warnings, bitmask of swimoc.validity.FLAG_BITS (0: none; 1 deflection > "
                       "0.25 L, 2 > 0.5 L, 4 eps > 1, 8 eps > 5, 16 eps > 10, 32 rho > 1, 64 tail inside the "
                       "cargo, 128 touching tail, 256 other)", "1"),
    "wall_s": ("wall time to evaluate the point", "s"),
    "message": ("solver / validation messages of the point (empty if none)", ""),
}


#: Ratios numerical / first order are NaN where |first order| <= this times its max over the atlas
#: (first-order values that vanish by symmetry are round-off, and so would be the ratio).
RATIO_FLOOR = 1e-8


def _ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    a = np.abs(den)
    top = np.nanmax(a) if np.any(np.isfinite(a)) else 0.0
    ok = np.isfinite(a) & (a > RATIO_FLOOR * top) & (a > 0)
    out = np.full(num.shape, np.nan)
    out[ok] = num[ok] / den[ok]
    return out


def _derived(defn: SweepDefinition, v: dict[str, np.ndarray]) -> None:
    if "dQ_x" in v:
        v["dQ_abs"] = np.hypot(v["dQ_x"], v["dQ_y"])
    if "dQ_x_fo" in v:
        v["dQ_abs_fo"] = np.hypot(v["dQ_x_fo"], v["dQ_y_fo"])
    if "dQ_x" in v and "dQ_x_fo" in v:
        v["ratio_dQ_x"] = _ratio(v["dQ_x"], v["dQ_x_fo"])
        v["ratio_dQ_abs"] = _ratio(v["dQ_abs"], v["dQ_abs_fo"])
        if swimmer(defn.swimmer).turns:
            v["ratio_dphi"] = _ratio(v["dphi"], v["dphi_fo"])


def _order(defn: SweepDefinition, names: Iterable[str]) -> list[str]:
    names = list(names)
    known = [k for k in VARIABLES if k in names]
    return known + [k for k in names if k not in known]


def assemble(defn: SweepDefinition, records: Iterable[Mapping[str, Any]], *, provenance: Mapping[str, Any] | None = None):
    """Build the atlas Dataset from journaled chunk records (missing points: NaN, status ``pending``).

    Parameters
    ----------
    defn : SweepDefinition
    records : iterable of dict
        Chunk records (:func:`swimoc.atlas.evaluate.evaluate_chunk` output).
    provenance : mapping, optional
        Defaults to :func:`swimoc.products.store.provenance_block` (which names the xarray/netCDF4 versions).

    Returns
    -------
    xarray.Dataset
    """
    return assemble_plain(defn, records, provenance=provenance).to_dataset()


def _floats(values: list) -> np.ndarray:
    """A journal list of floats (None: missing) as an array with NaN."""
    try:
        return np.array(values, dtype=float)  # no None: one C conversion
    except TypeError:
        return np.array([np.nan if x is None else x for x in values], dtype=float)


class AtlasArrays:
    """The atlas's per-point arrays, filled chunk record by chunk record (missing points: pending).

    :func:`assemble_plain` fills one from the journal; the runner fills one as
    the chunks arrive (no second read of the journal, no list of all records
    in memory).

    Parameters
    ----------
    defn : SweepDefinition
    """

    def __init__(self, defn: SweepDefinition) -> None:
        self.defn = defn
        n = defn.n_points
        self.fvars, self.svars = point_variables(defn)
        self.vals = {k: np.full(n, np.nan) for k in self.fvars}
        self.strs = {k: np.full(n, "", dtype=object) for k in self.svars}
        self.strs["message"] = np.full(n, "", dtype=object)
        self.stat = {ev: np.zeros(n, dtype=np.int8) for ev in defn.evaluators}

    def add(self, rec: Mapping[str, Any]) -> None:
        """Put one chunk record (:func:`swimoc.atlas.evaluate.evaluate_chunk` output) in place."""
        idx = np.asarray(rec["indices"], dtype=np.int64)
        for k in self.fvars:
            self.vals[k][idx] = _floats(rec["values"][k])
        for k in self.svars:
            self.strs[k][idx] = np.array(rec["strings"][k], dtype=object)
        self.strs["message"][idx] = np.array(rec["message"], dtype=object)
        for ev in self.defn.evaluators:
            self.stat[ev][idx] = np.asarray(rec["status"][ev], dtype=np.int8)

    def plain(self, provenance: Mapping[str, Any] | None = None) -> PlainAtlas:
        """The :class:`~swimoc.atlas.ncwrite.PlainAtlas` of what has been added."""
        return _plain(self.defn, dict(self.vals), self.strs, self.stat, provenance)


def assemble_plain(defn: SweepDefinition, records: Iterable[Mapping[str, Any]], *,
                   provenance: Mapping[str, Any] | None = None) -> PlainAtlas:
    """:func:`assemble` as plain arrays (:class:`~swimoc.atlas.ncwrite.PlainAtlas`; no xarray import)."""
    arrays = AtlasArrays(defn)
    for rec in records:
        arrays.add(rec)
    return arrays.plain(provenance)


def _plain(defn: SweepDefinition, vals: dict, strs: dict, stat: dict, provenance) -> PlainAtlas:
    n = defn.n_points
    _derived(defn, vals)
    overall = np.full(n, STATUS_CODES["ok"], dtype=np.int8)
    assigned = np.zeros(n, dtype=bool)
    for ev in defn.evaluators:
        bad = (stat[ev] != STATUS_CODES["ok"]) & ~assigned
        overall[bad] = stat[ev][bad]
        assigned |= bad
    for ev in defn.evaluators:
        overall[stat[ev] == STATUS_CODES["pending"]] = STATUS_CODES["pending"]

    dims = defn.axis_names
    shape = defn.shape
    coords: dict[str, Any] = {}
    for a in defn.axes:
        arr = np.array(a.values, dtype=object if a.is_string else float)
        coords[a.name] = ((a.name,), arr, _coord_attrs(a.name))
    for k, v in defn.fixed_parameters().items():
        coords[k] = ((), np.array(v, dtype=object if isinstance(v, str) else float), _coord_attrs(k))
    data_vars: dict[str, Any] = {}
    for k in _order(defn, list(vals) + list(strs)):
        arr = vals[k] if k in vals else strs[k]
        long_name, units = VARIABLES.get(k, (k, ""))
        attrs = {"long_name": long_name}
        if units:
            attrs["units"] = units
        data_vars[k] = (dims, arr.reshape(shape), attrs)
    flag_attrs = {"flag_values": np.arange(len(STATUS), dtype=np.int8), "flag_meanings": " ".join(STATUS),
                  "legend": status_legend()}
    data_vars["status"] = (dims, overall.reshape(shape), {
        "long_name": "point status (first failing evaluator, pending if any evaluator is pending)", **flag_attrs})
    for ev in defn.evaluators:
        data_vars[f"status_{ev}"] = (dims, stat[ev].reshape(shape),
                                     {"long_name": f"status of evaluator {ev}", **flag_attrs})
    return PlainAtlas(coords=coords, data_vars=data_vars, attrs=_attrs(defn, overall, provenance))


def _coord_attrs(name: str) -> dict[str, str]:
    table = {
        "rho": ("cargo radius / tail length a/L", "1"),
        "eps": ("Machin number xi_perp omega L^4 / B", "1"),
        "rf_over_L": ("tail slenderness r_f / L", "1"),
        "amplitude": ("gait amplitude", "rad"),
        "offset": ("gait offset (mean angle of the sinusoid)", "rad"),
        "phase": ("gait phase", "rad"),
        "modulation": ("velocity modulation strength m in sin(2 pi t + m cos 2 pi t)", "1"),
        "tau_max": ("torque bound on |tau~|", "B/L"),
        "objective": ("optimal-control objective", ""),
        "model": ("tail model of the periodic orbit (linear: the paper's; nonlinear: geometrically exact)", ""),
    }
    ln, units = table.get(name, (name, ""))
    out = {"long_name": ln}
    if units:
        out["units"] = units
    return out


def _attrs(defn: SweepDefinition, overall: np.ndarray, provenance: Mapping[str, Any] | None) -> dict[str, Any]:
    if provenance is None:
        provenance = _provenance()
    pending = int(np.sum(overall == STATUS_CODES["pending"]))
    ok = int(np.sum(overall == STATUS_CODES["ok"]))
    attrs: dict[str, Any] = {
        "title": defn.name,
        "description": defn.description,
        "Conventions": "CF-1.8",
        "swimmer": defn.swimmer,
        "drive": defn.drive,
        "gait_family": defn.gait.family,
        "evaluators": " ".join(defn.evaluators),
        "definition_hash": defn.hash,
        "definition_json": defn.to_json(),
        "definition_toml": defn.source,
        "points_total": int(defn.n_points),
        "points_done": int(defn.n_points - pending),
        "points_ok": ok,
        "points_failed": int(defn.n_points - pending - ok),
        "points_pending": pending,
        "status_legend": status_legend(),
    }
    for k, v in provenance.items():
        attrs[f"provenance_{k}"] = "" if v is None else str(v)
    return attrs


def _provenance() -> dict[str, Any]:
    """The one provenance block of the store (:func:`swimoc.products.store.provenance_block`)."""
    from swimoc.products.store import provenance_block

    return provenance_block()


def _to_netcdf4(ds, path: Path, encoding: dict) -> None:
    """``ds.to_netcdf(path, engine='netcdf4', encoding=encoding)`` through a store with netCDF4's own lock.

    ``to_netcdf`` asks dask which scheduler is active to pick its write lock,
    which imports ``dask.distributed`` (about 0.4 s) whenever dask is installed;
    the atlas is in memory, so the plain netCDF4 lock is the one it would use.
    """
    from xarray.backends.netCDF4_ import NETCDF4_PYTHON_LOCK, NetCDF4DataStore

    store = NetCDF4DataStore.open(str(path), mode="w", format="NETCDF4", lock=NETCDF4_PYTHON_LOCK)
    try:
        ds.dump_to_store(store, encoding=encoding)
    finally:
        store.close()


def write_atlas(ds, path: str | Path) -> Path:
    """Write the atlas dataset to netCDF (engine netcdf4, zlib) atomically.

    ``ds`` is an ``xarray.Dataset`` or a :class:`~swimoc.atlas.ncwrite.PlainAtlas`
    (written with netCDF4 directly, the same file).  The file is written to a
    temporary name in the same directory, fsync'ed and renamed, so readers never
    see a partial file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    plain = isinstance(ds, PlainAtlas)
    enc = {}
    for k, v in ({} if plain else ds.data_vars).items():
        if v.dtype.kind == "f":
            enc[k] = {"zlib": True, "complevel": 4, "_FillValue": np.nan}
        elif v.dtype.kind in "iu":
            enc[k] = {"zlib": True, "complevel": 4}
    try:
        if plain:
            write_plain(ds, tmp)
        else:
            _to_netcdf4(ds, tmp, enc)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    _fsync_dir(path.parent)
    _write_sidecar(ds, path)
    return path


def _write_sidecar(ds, path: Path) -> None:
    """The JSON side-car of the atlas (definition, counts and the same provenance block as the attributes)."""
    from swimoc.products.store import write_sidecar

    a = ds.attrs
    var_attrs = ({k: v[2] for k, v in ds.data_vars.items()} if isinstance(ds, PlainAtlas)
                 else {k: v.attrs for k, v in ds.data_vars.items()})
    prov = {k[len("provenance_"):]: v for k, v in a.items() if k.startswith("provenance_")}
    meta = {"provenance": prov or _provenance(), "kind": "swimoc atlas", "data": path.name,
            "definition_hash": a.get("definition_hash"),
            "definition": json.loads(a["definition_json"]) if "definition_json" in a else None,
            "points": {k[len("points_"):]: int(v) for k, v in a.items() if k.startswith("points_")},
            "variables": {k: {"long_name": v.get("long_name", k), "units": v.get("units", "")}
                          for k, v in var_attrs.items()}}
    write_sidecar(path, meta)


def open_atlas(path: str | Path):
    """Load a stored atlas into memory (the file is closed again).

    Raises
    ------
    ValueError
        If ``path`` is missing or is not a swimoc atlas.
    """
    import xarray as xr

    path = Path(path)
    if not path.exists():
        raise ValueError(f"no atlas at {path}")
    try:
        ds = xr.load_dataset(path, engine="netcdf4")
    except (OSError, ValueError) as e:
        raise ValueError(f"{path} is not a readable netCDF file: {e}") from None
    if "definition_json" not in ds.attrs:
        raise ValueError(f"{path} is not a swimoc atlas (no definition_json attribute)")
    return ds


def definition_of(ds) -> SweepDefinition:
    """The :class:`SweepDefinition` stored in an atlas dataset's attributes."""
    return parse_definition(json.loads(ds.attrs["definition_json"]), source=ds.attrs.get("definition_toml", ""))


def status_counts(ds) -> dict[str, int]:
    """Number of points per status name (overall ``status`` variable)."""
    codes = np.asarray(ds["status"].values).ravel()
    return {name: int(np.sum(codes == c)) for c, name in enumerate(STATUS)}


def seed_journal(defn: SweepDefinition, ds, journal: Journal, run_id: str = "imported") -> int:
    """Import the finished chunks of a stored (partial) atlas into an empty journal.

    Used when an output exists without its journal: every chunk all of whose
    points are finished in ``ds`` becomes a journal record, so they are not
    recomputed.  Returns the number of chunks imported.
    """
    fvars, svars = point_variables(defn)
    flat = {k: np.asarray(ds[k].values).ravel() for k in list(fvars) + list(svars) + ["message"] if k in ds}
    stat = {ev: np.asarray(ds[f"status_{ev}"].values).ravel() for ev in defn.evaluators}
    done = journal.done_chunks()
    count = 0
    for cid, chunk in enumerate(defn.chunks()):
        if cid in done:
            continue
        idx = np.asarray(chunk)
        if any(np.any(stat[ev][idx] == STATUS_CODES["pending"]) for ev in defn.evaluators):
            continue
        rec = {
            "chunk": cid,
            "indices": [int(i) for i in idx],
            "values": {k: [None if not np.isfinite(x) else float(x) for x in flat[k][idx]] for k in fvars},
            "strings": {k: [str(x) for x in flat[k][idx]] for k in svars},
            "status": {ev: [int(x) for x in stat[ev][idx]] for ev in defn.evaluators},
            "message": [str(x) for x in flat["message"][idx]],
            "wall_s": 0.0,
        }
        journal.write(rec, defn.hash, run_id)
        count += 1
    return count
