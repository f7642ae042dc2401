"""Derived gaits ``scale * base(t - shift) + offset`` (:class:`Transformed`, defined with :class:`Gait`).

Kept as an import path; the class lives in :mod:`swimoc.gaits.base`, beside the
gait algebra (``-g``, ``g.scaled``, ``g.shifted``, ``g.plus``) that builds it.
"""

from swimoc.gaits.base import Transformed

__all__ = ["Transformed"]
