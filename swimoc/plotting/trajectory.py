"""Cargo trajectories in the plane and time series of the actuation, phi and Q.

Several periods are rebuilt from one periodic orbit (paper, eq. ``delta_n``;
see :mod:`swimoc.plotting.data`): the external swimmer translates by ``dQ``
every period, the internal one also turns by ``dphi``, so its cycle-start
points lie on a circle (:meth:`OrbitData.circle`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.patches import Circle

from swimoc.plotting.data import as_orbit_data
from swimoc.plotting.style import DEFAULT_STYLE, LABELS, PlotStyle
from swimoc.registry import swimmer

__all__ = ["TrajectoryArtists", "TimeSeriesArtists", "plot_trajectory", "plot_time_series"]


@dataclass(frozen=True, eq=False)
class TrajectoryArtists:
    """``line`` (the path of Q), ``starts`` (cycle-start markers or None), ``circle`` (patch or None),
    ``points`` the plotted path (2, m) and ``cycle_starts`` (cycles + 1, 2)."""

    line: Any
    starts: Any
    circle: Any
    points: np.ndarray
    cycle_starts: np.ndarray


@dataclass(frozen=True, eq=False)
class TimeSeriesArtists:
    """Lines drawn by :func:`plot_time_series`: ``Q`` (Qx, Qy), ``phi`` (or None), ``actuation``."""

    Q: tuple
    phi: Any
    actuation: Any


def plot_trajectory(ax, orbit: Any, cycles: int = 10, *, color: str | None = None, label: str | None = None,
                    show_starts: bool | None = None, show_circle: bool | None = None, start_every: int | None = None,
                    equal: bool = True, fit_circle: bool = False, style: PlotStyle = DEFAULT_STYLE,
                    lw: float | None = None) -> TrajectoryArtists:
    """Draw the cargo centre ``Q(t)`` in the lab frame over ``cycles`` periods.

    Parameters
    ----------
    ax : matplotlib Axes
    orbit : OrbitResult or OrbitData
        One period of the periodic regime (``Q(0) = 0``).
    cycles : int
        Number of periods drawn.
    color, label : str, optional
        Line colour and legend label.
    show_starts : bool, optional
        Mark the cycle-start points ``Q_n`` (default: True).
    show_circle : bool, optional
        Draw the circle through the ``Q_n`` (default: when the swimmer turns,
        ``dphi != 0``, and the radius is below ten times the distance travelled).
    fit_circle : bool
        Let the view include the whole circle (default: the view fits the path).
    start_every : int, optional
        Mark every k-th start point only (default: about 20 markers).
    equal : bool
        Equal aspect ratio (lengths in tail lengths ``L``).
    lw : float, optional
        Line width.

    Returns
    -------
    TrajectoryArtists
    """
    data = as_orbit_data(orbit)
    col = color or style.colors[0]
    _, _, _, Q = data.over_cycles(cycles)
    starts = data.cycle_starts(cycles)
    (line,) = ax.plot(Q[0], Q[1], color=col, lw=lw or style.line_width * 0.8, label=label, zorder=3)
    st = None
    if show_starts is None or show_starts:
        k = start_every or max(1, int(np.ceil(len(starts) / 20)))
        st = ax.plot(starts[::k, 0], starts[::k, 1], "o", ms=3.0, color=col, mec="k", mew=0.4, zorder=4)[0]
    circ = None
    geom = data.circle()
    if geom is not None:
        centre, radius = geom
        travelled = max(float(np.linalg.norm(data.dQ)) * max(int(cycles), 1), 1e-300)
        if show_circle is None:
            show_circle = radius < 10.0 * travelled  # a circle far larger than the path says nothing
        if show_circle:
            circ = Circle(tuple(centre), radius, fill=False, ls=":", lw=1.0, ec=col, alpha=0.9, zorder=2)
            if fit_circle:
                ax.add_patch(circ)
            else:
                ax.add_artist(circ)  # drawn, but the view stays on the path
    ax.set_xlabel(LABELS["x"])
    ax.set_ylabel(LABELS["y"])
    if equal:
        ax.set_aspect("equal", adjustable="datalim")
    return TrajectoryArtists(line=line, starts=st, circle=circ, points=Q, cycle_starts=starts)


def plot_time_series(axes: Sequence[Any], orbit: Any, cycles: int = 3, *, color: str | None = None,
                     label: str | None = None, linestyle: str = "-", style: PlotStyle = DEFAULT_STYLE,
                     components: bool = True) -> TimeSeriesArtists:
    """Paper layout of Figs. 2a/5a: ``Q`` on top, [``phi`` in the middle,] the actuation at the bottom.

    Parameters
    ----------
    axes : sequence of Axes, top to bottom
        External swimmer: ``(ax_Q, ax_phi)``.  Internal swimmer:
        ``(ax_Q, ax_phi, ax_alpha)``.
    orbit : OrbitResult or OrbitData
    cycles : int
        Number of periods drawn.
    color, label, linestyle :
        Style of this orbit's lines (``Q.e1`` solid, ``Q.e2`` dashed when
        ``linestyle='-'``).
    components : bool
        Label the two Q components in the legend.

    Returns
    -------
    TimeSeriesArtists
    """
    data = as_orbit_data(orbit)
    separate_phi = swimmer(data.kind).hinged  # the cargo angle phi is not the actuated angle
    need = 3 if separate_phi else 2
    axes = list(axes)
    if len(axes) != need:
        raise ValueError(f"{data.kind} swimmer: give {need} axes (top to bottom: Q, "
                         f"{'phi, alpha' if need == 3 else 'phi'}), got {len(axes)}")
    col = color or style.colors[0]
    t, angle, phi, Q = data.over_cycles(cycles)
    ax_q = axes[0]
    ls2 = "--" if linestyle == "-" else ":"
    suffix = f" ({label})" if label else ""
    lq1 = ax_q.plot(t, Q[0], color=col, ls=linestyle, label=(r"$\mathbf{Q}\cdot\mathbf{e}_1$" + suffix)
                    if components else label)[0]
    lq2 = ax_q.plot(t, Q[1], color=col, ls=ls2, lw=style.line_width * 0.8,
                    label=(r"$\mathbf{Q}\cdot\mathbf{e}_2$" + suffix) if components else None)[0]
    ax_q.set_ylabel(LABELS["Q"])
    lphi = None
    if separate_phi:
        lphi = axes[1].plot(t, phi, color=col, ls=linestyle, label=label)[0]
        axes[1].set_ylabel(LABELS["phi"])
    lact = axes[-1].plot(t, angle, color=col, ls=linestyle, label=label)[0]
    axes[-1].set_ylabel(LABELS[data.actuation])
    axes[-1].set_xlabel(LABELS["t"])
    for ax in axes:
        ax.set_xlim(t[0], t[-1])
        ax.axhline(0.0, color="0.7", lw=0.6, zorder=0)
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    return TimeSeriesArtists(Q=(lq1, lq2), phi=lphi, actuation=lact)
