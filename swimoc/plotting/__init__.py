"""Headless (Agg) plots of swimoc results: motility maps, trajectories, snapshots.

Built on matplotlib's object API (:class:`matplotlib.figure.Figure`), never
``pyplot``: nothing is shown, no global backend is switched.  Every function
accepts a live :class:`swimoc.solvers.OrbitResult` or the storable
:class:`~swimoc.plotting.data.OrbitData`, so figures can be redrawn from an
``.npz`` alone.

Modules: :mod:`~swimoc.plotting.motility` (motility maps with the domains
Omega), :mod:`~swimoc.plotting.trajectory` (paths of Q, time series),
:mod:`~swimoc.plotting.snapshots` (the swimmer at instants of a period),
:mod:`~swimoc.plotting.data` (plain-array orbit data),
:mod:`~swimoc.plotting.atlas` (figures of stored atlases; imported on use,
it needs xarray) and :mod:`~swimoc.plotting.style` (sizes, colours, saving).
"""

from swimoc.plotting.data import OrbitData, as_orbit_data
from swimoc.plotting.motility import OmegaCurve, draw_omega, field_from_samples, motility_map, omega_curve
from swimoc.plotting.snapshots import plot_snapshots, swimmer_outline
from swimoc.plotting.style import DEFAULT_STYLE, PlotStyle, new_figure, panel_label, savefig, style_context
from swimoc.plotting.trajectory import plot_time_series, plot_trajectory

__all__ = [
    "OrbitData", "as_orbit_data", "motility_map", "draw_omega", "OmegaCurve", "omega_curve", "field_from_samples",
    "plot_trajectory", "plot_time_series", "plot_snapshots", "swimmer_outline", "PlotStyle", "DEFAULT_STYLE",
    "new_figure", "savefig", "panel_label", "style_context",
]
