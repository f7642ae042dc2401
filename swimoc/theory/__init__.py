"""First-order (small Machin number) theory: Stokes-area formulas and motility maps.

:mod:`swimoc.theory.external` (closed forms U0y, p1, U1x, U1y, C, T0 and the
displacement of any gait), :mod:`swimoc.theory.internal` (the internal
swimmer's M, U0, varphi0, A, B, W, V) and :mod:`swimoc.theory.stokes` (area
integrals over the domains Omega with winding numbers).  :mod:`swimoc.theory.adapters` puts both
swimmers behind one interface (``dQ``, ``dphi``, ``predict``), referenced by the swimmer registry
(``swimoc.registry.swimmer(name).theory(params)``).
"""

import importlib

__all__ = ["adapters", "external", "stokes", "InternalTheory"]

#: public name -> module (the submodules are imported on first access: ``swimoc simulate external`` needs
#: only the external closed forms)
_LAZY = {"adapters": "swimoc.theory.adapters", "external": "swimoc.theory.external",
         "stokes": "swimoc.theory.stokes", "internal": "swimoc.theory.internal",
         "InternalTheory": "swimoc.theory.internal"}


def __getattr__(name: str):
    """Import a submodule (or ``InternalTheory``) on first access."""
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'swimoc.theory' has no attribute {name!r}")
    m = importlib.import_module(mod)
    value = m if mod.endswith("." + name) else getattr(m, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
