"""Motility atlases: resumable, parallel parameter sweeps stored as netCDF.

A sweep is defined in TOML (:mod:`swimoc.atlas.definition`), evaluated chunk
by chunk by one point function (:func:`swimoc.atlas.evaluate.evaluate_chunk`)
in local worker processes or on a Dask cluster (:mod:`swimoc.atlas.runner`),
journaled as it goes (:mod:`swimoc.atlas.journal`) and assembled into an
xarray Dataset / netCDF file (:mod:`swimoc.atlas.store`).  Figures are drawn
from the stored file (:mod:`swimoc.atlas.plot`); the command line is
``swimoc atlas run|info|plot|assemble`` (:mod:`swimoc.atlas.cli`).
"""

from swimoc.atlas.definition import SweepDefinition, load_definition, parse_definition
from swimoc.atlas.journal import DefinitionMismatch, SweepLocked
from swimoc.atlas.runner import RunOptions, RunSummary, run_sweep
from swimoc.atlas.store import assemble, definition_of, open_atlas, write_atlas

__all__ = [
    "SweepDefinition",
    "load_definition",
    "parse_definition",
    "RunOptions",
    "RunSummary",
    "run_sweep",
    "DefinitionMismatch",
    "SweepLocked",
    "assemble",
    "open_atlas",
    "write_atlas",
    "definition_of",
]
