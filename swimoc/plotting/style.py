"""Consistent look of swimoc figures; headless (Agg) figure creation and saving.

swimoc never uses ``matplotlib.pyplot``: figures are built with the object API
(:class:`matplotlib.figure.Figure`, which renders through the Agg canvas), so
plotting works on machines without a display and never touches the user's
pyplot state or backend.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["PlotStyle", "DEFAULT_STYLE", "style_context", "new_figure", "savefig", "panel_label", "LABELS"]


@dataclass(frozen=True)
class PlotStyle:
    """Sizes and colours shared by all swimoc figures.

    ``positive`` / ``negative`` shade the parts of Omega with winding number
    +1 / -1 (alpha ``omega_alpha``); ``cmap`` is the diverging colour map of
    scalar motility fields; ``colors`` is the cycle used for several gaits.
    """

    font_size: float = 9.0
    title_size: float = 10.0
    dpi: int = 150
    line_width: float = 1.4
    positive: str = "#1b9e77"
    negative: str = "#d95f02"
    omega_alpha: float = 0.40
    cmap: str = "RdBu_r"
    cmap_alpha: float = 0.55
    quiver_color: str = "0.15"
    colors: tuple[str, ...] = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")

    def rc(self) -> dict:
        """matplotlib rcParams for this style."""
        return {
            "font.size": self.font_size,
            "axes.titlesize": self.title_size,
            "axes.labelsize": self.font_size,
            "xtick.labelsize": self.font_size - 1,
            "ytick.labelsize": self.font_size - 1,
            "legend.fontsize": self.font_size - 1,
            "lines.linewidth": self.line_width,
            "figure.dpi": 100,
            "savefig.dpi": self.dpi,
            "mathtext.fontset": "dejavusans",
            "axes.grid": False,
        }


#: The default style.
DEFAULT_STYLE = PlotStyle()

#: Axis labels (mathtext) used throughout.
LABELS = {
    "t": r"time $t$ (periods)",
    "phi": r"$\phi$ (rad)",
    "alpha": r"$\alpha$ (rad)",
    "phidot": r"$\psi=\dot\phi$ (rad/period)",
    "alphadot": r"$\psi=\dot\alpha$ (rad/period)",
    "Qx": r"$\mathbf{Q}\cdot\mathbf{e}_1$",
    "Qy": r"$\mathbf{Q}\cdot\mathbf{e}_2$",
    "Q": r"$\mathbf{Q}$ ($L$)",
    "x": r"$\mathbf{e}_1$ ($L$)",
    "y": r"$\mathbf{e}_2$ ($L$)",
}


@contextlib.contextmanager
def style_context(style: PlotStyle = DEFAULT_STYLE) -> Iterator[PlotStyle]:
    """Context manager applying ``style.rc()`` (fonts are fixed when artists are created)."""
    with matplotlib.rc_context(style.rc()):
        yield style


def new_figure(width: float, height: float, *, layout: str | None = "constrained") -> Figure:
    """A pyplot-free :class:`~matplotlib.figure.Figure` of ``width`` x ``height`` inches (Agg canvas)."""
    fig = Figure(figsize=(width, height), layout=layout)
    FigureCanvasAgg(fig)
    return fig


def savefig(fig: Figure, path: str | Path, *, dpi: int | None = None, close: bool = True) -> Path:
    """Write ``fig`` as PNG to ``path`` (parents created; dpi default 150) and release it.

    With ``close=True`` (default) the figure is cleared afterwards so its
    artists can be garbage-collected (pyplot is never involved).
    """
    path = Path(path).with_suffix(".png")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi or DEFAULT_STYLE.dpi, format="png")
    if close:
        fig.clear()
    return path


def panel_label(ax, text: str, *, x: float = -0.02, y: float = 1.02) -> None:
    """Bold panel letter such as ``(a)`` above the top-left corner of ``ax``."""
    ax.text(x, y, text, transform=ax.transAxes, fontweight="bold", ha="right", va="bottom")
