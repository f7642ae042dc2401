"""First-order (small Machin number) theory: Stokes-area formulas and motility maps.

:mod:`swimoc.theory.external` (closed forms U0y, p1, U1x, U1y, C, T0 and the
displacement of any gait), :mod:`swimoc.theory.internal` (the internal
swimmer's M, U0, varphi0, A, B, W, V) and :mod:`swimoc.theory.stokes` (area
integrals over the domains Omega with winding numbers).  :mod:`swimoc.theory.adapters` puts both
swimmers behind one interface (``dQ``, ``dphi``, ``predict``), referenced by the swimmer registry
(``swimoc.registry.swimmer(name).theory(params)``).
"""

from swimoc.theory import adapters, external, stokes
from swimoc.theory.internal import InternalTheory

__all__ = ["adapters", "external", "stokes", "InternalTheory"]
