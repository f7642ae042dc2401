"""An assembled atlas as plain arrays, written to netCDF with netCDF4 directly (the run path).

:func:`swimoc.atlas.store.assemble` returns an xarray Dataset.  ``swimoc atlas
run`` only needs the file, and xarray with the optional array back-ends it
probes on every new Variable (pandas, dask.array, pint) costs about a second
to import, which is most of a small atlas's run.  :class:`PlainAtlas` holds
the same variables as numpy arrays (:func:`swimoc.atlas.store.assemble_plain`
builds it, :meth:`PlainAtlas.to_dataset` turns it into the Dataset), and
:func:`write_plain` writes it with the layout xarray gives the Dataset
(``to_netcdf(engine='netcdf4')`` with :func:`swimoc.atlas.store.write_atlas`'s
encoding): NaN ``_FillValue`` on float variables, zlib level 4 with shuffle on
the data variables, variable-length strings, and a ``coordinates`` attribute
naming the scalar coordinates.  ``xarray.load_dataset`` of the file is
identical to the Dataset (``tests/test_speed.py`` checks it).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["PlainAtlas", "write_plain"]

#: Compression of the data variables (as :func:`swimoc.atlas.store.write_atlas`).
COMPRESSION = {"zlib": True, "complevel": 4, "shuffle": True}


@dataclass(frozen=True)
class PlainAtlas:
    """The variables of an atlas dataset as numpy arrays.

    Attributes
    ----------
    coords, data_vars : dict
        name -> ``(dims, array, attrs)``; arrays of floats, int8 codes or
        Python strings (object dtype); coordinates named like a dimension are
        the axis values, the others are scalars (the fixed parameters).
    attrs : dict
        Global attributes (str, int or numpy values).
    """

    coords: dict
    data_vars: dict
    attrs: dict

    def to_dataset(self):
        """The same atlas as an ``xarray.Dataset``."""
        import xarray as xr

        coords = {k: xr.Variable(d, a, attrs=dict(at)) for k, (d, a, at) in self.coords.items()}
        data = {k: xr.Variable(d, a, attrs=dict(at)) for k, (d, a, at) in self.data_vars.items()}
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update(self.attrs)
        return ds


def _create(nc, name: str, dims: tuple, arr: np.ndarray, attrs: dict[str, Any], compress: bool,
            coordinates: str | None):
    kind = arr.dtype.kind
    if kind == "O":  # variable-length strings, no fill value (as xarray encodes object str arrays)
        v = nc.createVariable(name, str, dims)
        if arr.ndim:
            if any(arr.ravel().tolist()):  # unwritten elements read back as '': all-empty needs no write
                v[...] = np.asarray(arr, dtype=object)
        else:
            v[...] = np.array(str(arr[()]), dtype=object)
    elif kind == "f":
        opts = COMPRESSION if compress else {}
        v = nc.createVariable(name, arr.dtype, dims, fill_value=np.nan, **opts)
        v[...] = arr
    elif kind in "iu":
        opts = COMPRESSION if compress else {}
        v = nc.createVariable(name, arr.dtype, dims, **opts)
        v[...] = arr
    else:
        raise TypeError(f"{name}: cannot write dtype {arr.dtype}")
    a = dict(attrs)
    if coordinates:
        a["coordinates"] = coordinates
    if a:
        v.setncatts(a)
    return v


def write_plain(atlas: PlainAtlas, path: str | Path) -> None:
    """Write ``atlas`` to the netCDF-4 file ``path`` (not atomic; see :func:`swimoc.atlas.store.write_atlas`).

    Parameters
    ----------
    atlas : PlainAtlas
    path : str or Path
    """
    import netCDF4

    sizes: dict[str, int] = {}
    for d, a, _ in list(atlas.data_vars.values()) + list(atlas.coords.values()):
        for name, n in zip(d, np.shape(a)):
            if sizes.setdefault(name, int(n)) != int(n):
                raise ValueError(f"dimension {name!r} has two sizes ({sizes[name]}, {n})")
    with netCDF4.Dataset(str(path), mode="w", format="NETCDF4") as nc:
        for name, n in sizes.items():
            nc.createDimension(name, n)
        non_dim = [k for k, (d, _, _) in atlas.coords.items() if tuple(d) != (k,)]
        for name, (dims, arr, attrs) in atlas.data_vars.items():
            arr = np.asarray(arr)
            cs = " ".join(sorted(str(k) for k in non_dim if set(atlas.coords[k][0]) <= set(dims)))
            _create(nc, name, tuple(dims), arr, attrs, compress=True, coordinates=cs or None)
        for name, (dims, arr, attrs) in atlas.coords.items():
            _create(nc, name, tuple(dims), np.asarray(arr), attrs, compress=False, coordinates=None)
        nc.setncatts(dict(atlas.attrs))
