"""Snapshots of the swimmer (cargo circle + elastic tail) at instants of one period.

Geometry (paper, Section 2): the cargo is a disc of radius ``rho`` centred at
``Q``; the tail is attached at ``Q + rho e_phi`` and its points are
``R(x) = Q + rho e_phi + x e_theta + y(x) e_theta_perp``, ``theta = phi``
(external swimmer) or ``theta = phi + alpha`` (internal swimmer), with
``e_a = (cos a, sin a)``, ``e_a_perp = (-sin a, cos a)``.

Two translating (non-rotating) frames, as in the paper's figures:

``'cargo'``       origin at the cargo centre Q (Fig. 2c, 3c);
``'attachment'``  origin at the cargo-tail contact point ``Q + rho e_phi`` (Fig. 5c, 6c).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.patches import Circle

from swimoc.plotting.data import as_orbit_data
from swimoc.plotting.style import DEFAULT_STYLE, LABELS, PlotStyle
from swimoc.registry import swimmer

__all__ = ["SnapshotArtists", "plot_snapshots", "swimmer_outline", "FRAMES", "LAYOUTS"]

FRAMES = ("cargo", "attachment")
LAYOUTS = ("row", "overlay", "grid")


@dataclass(frozen=True, eq=False)
class SnapshotArtists:
    """``cargos`` (Circle patches), ``tails`` (Line2D), ``axes_lines`` (dotted tail axes),
    ``times`` of the snapshots and their ``offsets`` (n, 2) in the panel."""

    cargos: tuple
    tails: tuple
    axes_lines: tuple
    times: np.ndarray
    offsets: np.ndarray


def swimmer_outline(data: Any, index: int, frame: str = "cargo", bend_scale: float = 1.0
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cargo centre (2,), tail points (2, nx) and tail-axis end points (2, 2) at sample ``index``.

    ``frame`` is ``'cargo'`` or ``'attachment'`` (see the module docstring);
    ``bend_scale`` multiplies the deflection ``y`` (1 = true shape).
    """
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")
    d = as_orbit_data(data)
    phi, theta = d.phi[index], d.theta[index]
    e_phi = np.array([np.cos(phi), np.sin(phi)])
    e_th = np.array([np.cos(theta), np.sin(theta)])
    e_thp = np.array([-np.sin(theta), np.cos(theta)])
    attach = d.rho * e_phi
    origin = np.zeros(2) if frame == "cargo" else attach
    x, y = d.tail_x, bend_scale * d.tail_y[:, index]
    tail = (attach - origin)[:, None] + np.outer(e_th, x) + np.outer(e_thp, y)
    axis = (attach - origin)[:, None] + np.outer(e_th, [0.0, x[-1]])
    return -origin, tail, axis


def plot_snapshots(ax, orbit: Any, n: int = 8, frame: str | None = None, *, layout: str = "row",
                   ncols: int | None = None, spacing: float | None = None, bend_scale: float = 1.0,
                   times: np.ndarray | None = None, cmap: str = "viridis", label_times: bool = True,
                   show_axis: bool = True, style: PlotStyle = DEFAULT_STYLE) -> SnapshotArtists:
    """Draw the swimmer at ``n`` instants of one period.

    Parameters
    ----------
    ax : matplotlib Axes
    orbit : OrbitResult or OrbitData
    n : int
        Number of snapshots, at ``t = j / n`` (the nearest samples), unless
        ``times`` is given.
    frame : {'cargo', 'attachment'}, optional
        Translating frame; default 'cargo' for the external swimmer (Fig. 2c)
        and 'attachment' for the internal one (Fig. 5c).
    layout : {'row', 'overlay', 'grid'}
        Side by side in one row, all on top of each other (coloured by time),
        or on a grid of ``ncols`` columns.
    spacing : float, optional
        Distance between neighbouring snapshots (default: from their extent).
    bend_scale : float
        Exaggeration of the tail deflection (1 = true shape; the factor is
        written on the panel when != 1).
    cmap : str
        Colour map over the period.
    label_times : bool
        Write ``t = ...`` under each snapshot (row/grid layouts).
    show_axis : bool
        Dotted straight reference axis ``e_theta`` of the tail.

    Returns
    -------
    SnapshotArtists
    """
    d = as_orbit_data(orbit)
    frame = frame or ("attachment" if swimmer(d.kind).hinged else "cargo")
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")
    if layout not in LAYOUTS:
        raise ValueError(f"layout must be one of {LAYOUTS}, got {layout!r}")
    if times is None:
        if int(n) != n or n < 1:
            raise ValueError(f"n must be a positive integer, got {n!r}")
        times = np.arange(int(n)) / int(n)
    times = np.asarray(times, dtype=float).ravel()
    idx = [int(np.argmin(np.abs(d.t - (tt - np.floor(tt))))) for tt in times]
    shapes = [swimmer_outline(d, i, frame, bend_scale) for i in idx]
    allpts = np.hstack([np.hstack([s[1], s[0][:, None] + d.rho, s[0][:, None] - d.rho]) for s in shapes])
    lo, hi = allpts.min(axis=1), allpts.max(axis=1)
    k = len(idx)
    if layout == "overlay":
        offsets = np.zeros((k, 2))
    else:
        cols = k if layout == "row" else int(ncols or int(np.ceil(np.sqrt(k))))
        dx = spacing or 1.15 * (hi[0] - lo[0])
        dy = spacing or 1.25 * (hi[1] - lo[1])
        offsets = np.array([[(j % cols) * dx, -(j // cols) * dy] for j in range(k)])
    colours = colormaps[cmap](np.linspace(0.0, 0.85, max(k, 2)))[:k]
    cargos, tails, axl = [], [], []
    for j, ((centre, tail, axis), off) in enumerate(zip(shapes, offsets)):
        col = colours[j]
        c = Circle(tuple(centre + off), d.rho, fc=(*col[:3], 0.25), ec=col, lw=1.2, zorder=3)
        ax.add_patch(c)
        cargos.append(c)
        if show_axis:
            axl.append(ax.plot(axis[0] + off[0], axis[1] + off[1], ":", color="0.55", lw=0.8, zorder=2)[0])
        tails.append(ax.plot(tail[0] + off[0], tail[1] + off[1], color=col, lw=style.line_width * 1.2,
                             solid_capstyle="round", zorder=4)[0])
        if label_times and layout != "overlay":
            ax.text(off[0] + 0.5 * (lo[0] + hi[0]), off[1] + lo[1] - 0.06 * (hi[1] - lo[1]),
                    f"$t={times[j]:.3g}$", ha="center", va="top", fontsize=style.font_size - 1)
    ax.plot(offsets[:, 0], offsets[:, 1], "+", color="k", ms=6, mew=1.0, zorder=5)  # frame origins
    w, h = hi - lo
    pad = 0.06 * max(w, h)
    bottom = 0.22 * h if (label_times and layout != "overlay") else pad
    ax.set_xlim(lo[0] + offsets[:, 0].min() - pad, hi[0] + offsets[:, 0].max() + pad)
    ax.set_ylim(lo[1] + offsets[:, 1].min() - bottom, hi[1] + offsets[:, 1].max() + pad)
    ax.set_aspect("equal", adjustable="box")
    what = "cargo centre" if frame == "cargo" else "cargo-tail contact point"
    note = f"frame translating with the {what}"
    if bend_scale != 1.0:
        note += f"; deflection $y$ scaled $\\times{bend_scale:g}$"
    ax.set_title(note, fontsize=style.font_size - 0.5, loc="left")
    if layout == "overlay":
        ax.set_xlabel(LABELS["x"])
        ax.set_ylabel(LABELS["y"])
    else:
        ax.set_xticks([])
        ax.set_yticks([])
        for s in ax.spines.values():
            s.set_visible(False)
    return SnapshotArtists(cargos=tuple(cargos), tails=tuple(tails), axes_lines=tuple(axl), times=times,
                           offsets=offsets)
