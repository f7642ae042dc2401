"""Figures of planned and executed schedules (from stored arrays; pyplot-free Agg figures of swimoc.plotting)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from swimoc.plotting.style import new_figure, savefig

__all__ = ["plot_plan", "plot_fan"]


def _axes(ncols: int, width: float = 11.0, height: float = 4.6, ratios=None):
    """A pyplot-free figure (:func:`swimoc.plotting.style.new_figure`, tight layout) with ``ncols`` axes in a row."""
    fig = new_figure(width, height, layout="tight")
    axes = fig.subplots(1, ncols, gridspec_kw={"width_ratios": ratios} if ratios else {})
    return fig, np.atleast_1d(axes)


def _scene(ax, obstacles, target, rho, tol=None):
    from matplotlib.patches import Circle

    for o in obstacles:
        ax.add_patch(Circle((o[0], o[1]), o[2], color="0.55", alpha=0.6, lw=0))
        ax.add_patch(Circle((o[0], o[1]), o[2] + rho, fill=False, ls=":", color="0.4", lw=0.8))
    ax.plot([0], [0], "ko", ms=4)
    ax.plot([target[0]], [target[1]], "r*", ms=12, zorder=5, label="target")
    if len(target) > 2 and target[2] is not None and np.isfinite(target[2]):
        ax.annotate("", xy=(target[0] + 0.4 * np.cos(target[2]), target[1] + 0.4 * np.sin(target[2])),
                    xytext=(target[0], target[1]), arrowprops={"arrowstyle": "->", "color": "r"})
    if tol:
        ax.add_patch(Circle((target[0], target[1]), tol, fill=False, color="r", lw=0.8))
    ax.set_aspect("equal")
    ax.set_xlabel("x / L")
    ax.set_ylabel("y / L")


def plot_plan(arrays: dict, meta: dict, png, cargo_every: int | None = None) -> Path:
    """Planned (cycle map) vs simulated (full model) path, obstacles, cargo at intervals; gaits vs cycle.

    ``arrays``: ``predicted`` (cycles+1, 3), ``simulated`` (m, 3) samples, ``simulated_cycles``
    (cycles+1, 3), ``gait`` (cycles, d); ``meta``: ``target``, ``obstacles``, ``rho``, ``gait_names``.
    """
    from matplotlib.patches import Circle

    fig, (ax, axg) = _axes(2, ratios=[1.6, 1])
    pred, sim, simc = arrays["predicted"], arrays["simulated"], arrays["simulated_cycles"]
    rho = float(meta["rho"])
    tgt = [meta["target"]["x"], meta["target"]["y"], meta["target"].get("phi")]
    tgt = [t if t is not None else np.nan for t in tgt]
    _scene(ax, meta.get("obstacles_xyr", []), tgt, rho)
    ax.plot(pred[:, 0], pred[:, 1], "-", color="C0", lw=2.5, alpha=0.5, label="planned (cycle map)")
    ax.plot(sim[:, 0], sim[:, 1], "-", color="C1", lw=0.6, label="simulated (full model)")
    n = len(simc) - 1
    every = cargo_every or max(n // 12, 1)
    for k in range(0, n + 1, every):
        x, y, ph = simc[k]
        ax.add_patch(Circle((x, y), rho, fill=False, color="k", lw=0.7))
        ax.plot([x, x + 1.0 * np.cos(ph)], [y, y + 1.0 * np.sin(ph)], "-", color="0.5", lw=0.4)  # body axis
    ax.legend(loc="best", fontsize=7)
    err = meta.get("pose_error", {})
    ax.set_title(f"{meta.get('label', '')}: {n} cycles, final error {err.get('position', np.nan):.2g} L"
                 + (f", {err['heading']:.2g} rad" if err.get("heading") is not None else ""), fontsize=9)
    g = arrays["gait"]
    cyc = np.arange(len(g))
    for i, name in enumerate(meta.get("gait_names", [])):
        axg.plot(cyc, g[:, i], lw=1.2, label=name)
    axg.set_xlabel("cycle")
    axg.set_ylabel("gait parameter")
    axg.legend(fontsize=7)
    axg.set_title("gait per cycle", fontsize=9)
    return savefig(fig, png, dpi=130)


def plot_fan(closed_paths, open_paths, predicted, meta: dict, png) -> Path:
    """Closed-loop paths over seeds (fan) against the open-loop plan under the same noise."""
    fig, (ax,) = _axes(1, width=7.5, height=5.0)
    tgt = [meta["target"]["x"], meta["target"]["y"], np.nan]
    _scene(ax, meta.get("obstacles_xyr", []), tgt, float(meta["rho"]), tol=meta.get("tol"))
    for i, p in enumerate(open_paths):
        ax.plot(p[:, 0], p[:, 1], "-", color="C3", lw=0.5, alpha=0.6, label="open loop" if i == 0 else None)
    for i, p in enumerate(closed_paths):
        ax.plot(p[:, 0], p[:, 1], "-", color="C0", lw=0.6, alpha=0.7, label="closed loop" if i == 0 else None)
        ax.plot(p[-1, 0], p[-1, 1], ".", color="C0", ms=3)
    ax.plot(predicted[:, 0], predicted[:, 1], "k--", lw=1, label="plan")
    ax.legend(fontsize=7, loc="best")
    ax.set_title(meta.get("title", ""), fontsize=9)
    return savefig(fig, png, dpi=130)
