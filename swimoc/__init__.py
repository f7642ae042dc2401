"""swimoc: optimal control of elastic flagellar microswimmers on CasADi.

Physics: Cicconofri & DeSimone, "Motion planning and motility maps for
flagellar microswimmers" (``shared/paper/motility-maps.tex``).
"""

from swimoc.params import Params

__version__ = "0.1.0"

__all__ = ["Params", "__version__"]
