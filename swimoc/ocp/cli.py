"""Deprecated home of ``swimoc optimize``: the command now lives in :mod:`swimoc.products.ocp_cli`.

The command stores and draws its results (products layer), so it moved above
the optimiser; :mod:`swimoc.ocp` imports neither :mod:`swimoc.products` nor
:mod:`swimoc.plotting`.  For one release the old names still resolve here:
:func:`reference_torque` (from :mod:`swimoc.registry`) directly, and
``add_optimize_parser``, ``run_optimize``, ``DEFAULTS`` lazily from
:mod:`swimoc.products.ocp_cli` with a ``DeprecationWarning``.
"""

from __future__ import annotations

from swimoc.registry import reference_torque

__all__ = ["reference_torque"]

_MOVED = ("add_optimize_parser", "run_optimize", "DEFAULTS", "defaults")


def __getattr__(name: str):
    """Forward the moved names to :mod:`swimoc.products.ocp_cli` (deprecated)."""
    if name in _MOVED:
        import importlib
        import warnings

        warnings.warn(f"swimoc.ocp.cli.{name} moved to swimoc.products.ocp_cli.{name}", DeprecationWarning,
                      stacklevel=2)
        return getattr(importlib.import_module("swimoc.products.ocp_cli"), name)
    raise AttributeError(f"module 'swimoc.ocp.cli' has no attribute {name!r}")
