"""Small layout helpers shared by the figure scripts (stacked panels, map windows)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["stacked_axes", "map_window"]


def stacked_axes(fig, spec: Any, n: int, *, height_ratios: Sequence[float] | None = None,
                 hspace: float = 0.06) -> list:
    """``n`` axes stacked vertically in the subplot spec ``spec`` (top to bottom), sharing x."""
    if int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    sub = spec.subgridspec(int(n), 1, height_ratios=height_ratios, hspace=hspace)
    axes = [fig.add_subplot(sub[0])]
    for i in range(1, int(n)):
        axes.append(fig.add_subplot(sub[i], sharex=axes[0]))
    return axes


def map_window(curves: Sequence[tuple[np.ndarray, np.ndarray]], *, pad: float = 0.25,
               y_min: float = 0.0, y_max: float | None = None) -> tuple[tuple[float, float], tuple[float, float]]:
    """Symmetric ``(psi_range, y_range)`` enclosing the curves ``(psi, y)`` with a relative margin ``pad``.

    The half-height is at least ``y_min`` and at most ``y_max`` (e.g. just below
    pi/2 for the internal swimmer's alpha).
    """
    if not curves:
        raise ValueError("map_window needs at least one curve")
    ps = max(float(np.max(np.abs(c[0]))) for c in curves)
    ys = max(float(np.max(np.abs(c[1]))) for c in curves)
    hp = (1.0 + pad) * ps or 1.0
    hy = max((1.0 + pad) * ys, y_min) or 1.0
    if y_max is not None:
        hy = min(hy, y_max)
    return (-hp, hp), (-hy, hy)
