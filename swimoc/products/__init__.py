"""The products layer, above the solvers: one store, one script framework (figures: :mod:`swimoc.plotting`).

* :mod:`swimoc.products.store` -- every stored result: ``.npz`` (or netCDF)
  with a JSON side-car carrying one provenance block (never pickle);
* :mod:`swimoc.products.script` -- the framework of the ``problems/``
  scripts: :class:`Step` (compute -> store, plot from the store) and
  :class:`ProblemScript` (shared command line, log, exit status);
* :mod:`swimoc.products.ocp_report` (with :mod:`~swimoc.products.ocp_figures`
  and :mod:`~swimoc.products.ocp_table`) -- storing, drawing and tabulating
  gait optima, mesh studies, and ``ocp_script`` (the optimisation scripts'
  :class:`ProblemScript`); :mod:`swimoc.products.ocp_cli` -- ``swimoc optimize``.

Layers: physics and solvers below, ``swimoc.ocp`` and ``swimoc.atlas``
beside, :mod:`swimoc.plotting` draws what this layer stored.
"""

from swimoc.products.script import (ProblemScript, Step, StepFailed, figure_parser, options_to_dict, run_figures,
                                    selected_figures, stderr_logger, stored_text_report)
from swimoc.products.store import (load_arrays, provenance_block, read_json, read_sidecar, save_arrays, to_jsonable,
                                   write_json, write_sidecar)

__all__ = ["ProblemScript", "Step", "StepFailed", "figure_parser", "options_to_dict", "run_figures",
           "selected_figures", "stderr_logger", "stored_text_report", "load_arrays", "provenance_block", "read_json", "read_sidecar",
           "save_arrays", "to_jsonable", "write_json", "write_sidecar"]
