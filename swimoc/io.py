"""Storage of results (kept import path): the one store is :mod:`swimoc.products.store`.

``.npz`` arrays + ``.json`` side-car with one provenance block
(:func:`swimoc.provenance.provenance`), never pickle; figures are redrawn
from these files.
"""

from swimoc.products.store import load_arrays, read_json, save_arrays, to_jsonable, write_json
from swimoc.provenance import provenance

__all__ = ["provenance", "save_arrays", "load_arrays", "write_json", "read_json", "to_jsonable"]
