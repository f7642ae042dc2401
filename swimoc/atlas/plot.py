"""Figures from a stored atlas (kept import path): they are drawn by :mod:`swimoc.plotting.atlas`."""

from swimoc.plotting.atlas import default_figures, figure_filename, plot_default, plot_figure

__all__ = ["plot_figure", "plot_default", "default_figures", "figure_filename"]
