"""Figures from a stored atlas (no recomputation; pyplot-free Figures on an Agg canvas, no backend switched).

Kinds:

``heatmap``
    Any variable over any two axes: colour map with labelled contour lines;
    points whose status is not ``ok`` are drawn grey (and counted in the
    legend).  ``fo_var`` overlays the contours of a first-order variable
    (dashed) on those of the numerical one (solid).
``switch``
    Direction switches: ``dQ_x`` (coloured per unit ``eps`` if ``eps`` is an
    axis) with its numerical zero lines (solid) and the first-order zero
    lines of ``dQ_x_fo`` (dashed; for sinusoids the zeros of ``A J1(A)``), and
    a panel of ``dQ_x`` against the x axis for a few values of the y axis.
``gain``
    ``gain`` (optimal over best sinusoid) over two axes, values written in
    the cells of coarse grids, the ``gain = 1`` contour marked.
``lines``
    A variable against one axis, one line per value of a second axis
    (optionally with the first-order counterpart dashed).

Other axes are fixed with ``sel`` (nearest value); unspecified ones take
their first value (named in the title).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from swimoc.atlas.point import STATUS, STATUS_CODES
from swimoc.atlas.schema import FigureSpec, SweepDefinition
from swimoc.plotting.style import DEFAULT_STYLE, new_figure, style_context
from swimoc.registry import swimmer

__all__ = ["plot_figure", "plot_default", "default_figures", "figure_filename"]

_SIGNED_CMAP = "RdBu_r"
_POS_CMAP = "viridis"


def _colors(n: int) -> np.ndarray:
    """``n`` colours of viridis (its bright end left out)."""
    from matplotlib import colormaps

    return colormaps["viridis"](np.linspace(0.0, 0.85, n))


def _label(ds, name: str) -> str:
    v = ds[name] if name in ds.variables else None
    if v is None:
        return name
    units = v.attrs.get("units", "")
    sym = {"amplitude": "amplitude A", "offset": "offset", "eps": "Machin number eps", "rho": "rho = a/L",
           "modulation": "modulation m", "tau_max": "torque bound tau_max", "phase": "phase"}.get(name, name)
    return f"{sym} [{units}]" if units and units != "1" else sym


def _is_log(values: np.ndarray) -> bool:
    v = np.asarray(values, dtype=float)
    if v.size < 3 or np.any(v <= 0):
        return False
    r = v[1:] / v[:-1]
    return bool(np.allclose(r, r[0], rtol=1e-6) and abs(r[0] - 1) > 1e-9 and not np.allclose(np.diff(v), v[1] - v[0]))


def _select(ds, names: Sequence[str], keep: Sequence[str], sel: Mapping[str, Any] | None):
    """Reduce ``ds[names]`` to the dims ``keep``; returns (dataset, note on fixed axes)."""
    sel = dict(sel or {})
    for k in sel:
        if k not in ds.dims:
            raise ValueError(f"sel: {k!r} is not an axis of the atlas (axes: {', '.join(ds.dims)})")
    for k in keep:
        if k not in ds.dims:
            raise ValueError(f"{k!r} is not an axis of the atlas (axes: {', '.join(ds.dims)})")
    sub = ds[list(names) + ["status"]]
    notes = []
    for d in list(ds.dims):
        if d in keep:
            continue
        if d in sel:
            coord = ds[d]
            if coord.dtype.kind in "OUS":
                sub = sub.sel({d: sel[d]})
            else:
                sub = sub.sel({d: float(sel[d])}, method="nearest")
        else:
            sub = sub.isel({d: 0})
        val = sub[d].values.item()
        notes.append(f"{d}={val:.4g}" if isinstance(val, float) else f"{d}={val}")
    for k, v in ds.coords.items():
        if v.ndim == 0 and k not in keep:
            val = v.values.item()
            notes.append(f"{k}={val:.4g}" if isinstance(val, float) else f"{k}={val}")
    return sub, ", ".join(notes)


def _limits(z: np.ndarray, var: str) -> tuple[float, float, bool]:
    f = z[np.isfinite(z)]
    if f.size == 0:
        return -1.0, 1.0, True
    robust = var.startswith("ratio") or var == "residual"
    lo, hi = (np.percentile(f, [2, 98]) if robust else (f.min(), f.max()))
    signed = bool(lo < 0 < hi)
    if signed:
        m = float(np.percentile(np.abs(f), 98 if robust else 100))
        return -m, m, True
    if lo == hi:
        hi = lo + (abs(lo) or 1.0) * 1e-6
    return float(lo), float(hi), False


def _status_overlay(ax, sub, x: str, y: str, xs, ys) -> list:
    st = sub["status"].transpose(y, x).values
    handles = []
    bad = st != STATUS_CODES["ok"]
    if np.any(bad):
        from matplotlib.colors import ListedColormap
        from matplotlib.patches import Patch

        codes = sorted(set(int(c) for c in np.unique(st[bad])))
        # by code: pending, ok (unused), invalid_input, solver_failed, not_converged, nonfinite, error
        shades = ["0.95", "1.0", "0.86", "0.35", "0.55", "0.45", "0.2"]
        masked = np.ma.masked_where(~bad, st.astype(float))
        cmap = ListedColormap([shades[c % len(shades)] for c in range(len(STATUS))])
        ax.pcolormesh(xs, ys, masked, cmap=cmap, vmin=-0.5, vmax=len(STATUS) - 0.5, shading="nearest",
                      rasterized=True)
        for c in codes:
            handles.append(Patch(facecolor=shades[c % len(shades)], edgecolor="0.4",
                                 label=f"{STATUS[c]} ({int(np.sum(st == c))})"))
    return handles


def _nan_background(ax, z: np.ndarray, st: np.ndarray) -> list:
    """Hatch the axes background, so that NaN cells of computed points are visible; legend handle if any."""
    ax.patch.set_facecolor("white")
    ax.patch.set_hatch("////")
    ax.patch.set_edgecolor("0.75")
    nan_ok = np.isnan(z) & (st == STATUS_CODES["ok"])
    if np.any(nan_ok):
        from matplotlib.patches import Patch

        return [Patch(facecolor="white", edgecolor="0.6", hatch="////", label=f"no value ({int(nan_ok.sum())})")]
    return []


def _contours(ax, xs, ys, z, levels, signed: bool, lo: float, hi: float, style: str = "solid", color="k",
              label_fmt: str = "%.2g"):
    f = z[np.isfinite(z)]
    if f.size < 4 or np.ptp(f) == 0 or len(xs) < 2 or len(ys) < 2:
        return None
    from matplotlib.ticker import MaxNLocator

    lv = MaxNLocator(nbins=int(levels) + 1, symmetric=signed).tick_values(lo, hi)
    lv = lv[(lv > lo) & (lv < hi)]
    if signed:
        lv = lv[np.abs(lv) > 1e-12 * max(abs(lo), abs(hi))]
    zz = np.ma.masked_invalid(z)
    cs = ax.contour(xs, ys, zz, levels=lv, colors=color, linewidths=0.6, linestyles=style)
    if style == "solid":
        ax.clabel(cs, fmt=label_fmt, fontsize=7, inline=True)
    if signed:
        ax.contour(xs, ys, zz, levels=[0.0], colors=color, linewidths=1.6, linestyles=style)
    return cs


def _axes_setup(ax, ds, x: str, y: str) -> None:
    ax.set_xlabel(_label(ds, x))
    ax.set_ylabel(_label(ds, y))
    if _is_log(ds[x].values):
        ax.set_xscale("log")
    if _is_log(ds[y].values):
        ax.set_yscale("log")


def _variables(ds, var: str, fo_var: str | None = None) -> list[str]:
    """``[var]`` (+ ``fo_var``), each checked to be a variable of the atlas (ValueError naming it)."""
    names = [var] + ([fo_var] if fo_var else [])
    for n in names:
        if n not in ds:
            raise ValueError(f"variable {n!r} is not in the atlas (variables: {', '.join(ds.data_vars)})")
    return names


def _heatmap(fig, ds, spec: FigureSpec, title: str) -> None:
    var, x, y = spec.var, spec.x, spec.y
    names = _variables(ds, var, spec.fo_var)
    sub, note = _select(ds, names, (x, y), dict(spec.sel))
    xs, ys = ds[x].values, ds[y].values
    z = sub[var].transpose(y, x).values.astype(float)
    ax = fig.add_subplot(111)
    ln = ds[var].attrs.get("long_name", var)
    units = ds[var].attrs.get("units", "")
    if var.startswith("ratio"):
        # numerical / first order: centred on 1, clipped to [0, 2] (< 0: first order has the wrong sign)
        pm = ax.pcolormesh(xs, ys, np.ma.masked_invalid(z), cmap=spec.cmap or "PuOr_r", vmin=0.0, vmax=2.0,
                           shading="nearest", rasterized=True)
        cb = fig.colorbar(pm, ax=ax, extend="both")
        cb.set_label(f"{var} (clipped to [0, 2]; 1 = first order exact)")
        zz = np.ma.masked_invalid(np.where((z > -0.5) & (z < 2.5), z, np.nan))  # no contours across the poles
        if len(xs) > 1 and len(ys) > 1 and np.any(np.isfinite(z)):
            cs = ax.contour(xs, ys, zz, levels=[0.5, 0.8, 0.9, 1.1, 1.25, 2.0], colors="k", linewidths=0.6)
            ax.clabel(cs, fmt="%.2g", fontsize=7, inline=True)
        ln += "\ncontours 0.5, 0.8, 0.9, 1.1, 1.25, 2"
        signed, lo, hi = False, 0.0, 2.0
    else:
        lo, hi, signed = _limits(z, var)
        cmap = spec.cmap or (_SIGNED_CMAP if signed else _POS_CMAP)
        pm = ax.pcolormesh(xs, ys, np.ma.masked_invalid(z), cmap=cmap, vmin=lo, vmax=hi, shading="nearest",
                           rasterized=True)
        cb = fig.colorbar(pm, ax=ax)
        cb.set_label(f"{var} [{units}]" if units and units != "1" else var)
        _contours(ax, xs, ys, z, spec.levels, signed, lo, hi)
    handles = _status_overlay(ax, sub, x, y, xs, ys)
    handles += _nan_background(ax, z, sub["status"].transpose(y, x).values)
    if spec.fo_var:
        from matplotlib.lines import Line2D

        zf = sub[spec.fo_var].transpose(y, x).values.astype(float)
        _contours(ax, xs, ys, zf, spec.levels, signed, lo, hi, style="dashed", color="tab:orange")
        handles = [Line2D([], [], color="k", lw=1, label=f"{var} (numerical)"),
                   Line2D([], [], color="tab:orange", lw=1, ls="--", label=f"{spec.fo_var} (first order)")] + handles
    if handles:
        ax.legend(handles=handles, loc="best", fontsize=7, framealpha=0.85)
    _axes_setup(ax, ds, x, y)
    ax.set_title(spec.title or f"{title}\n{ln}" + (f"\n({note})" if note else ""), fontsize=9)


def _switch(fig, ds, spec: FigureSpec, title: str) -> None:
    from matplotlib.lines import Line2D

    var = spec.var or "dQ_x"
    fo = spec.fo_var or (f"{var}_fo" if f"{var}_fo" in ds else None)
    x, y = spec.x, spec.y
    names = _variables(ds, var, fo)
    sub, note = _select(ds, names, (x, y), dict(spec.sel))
    xs, ys = ds[x].values, ds[y].values
    z = sub[var].transpose(y, x).values.astype(float)
    per_eps = y == "eps" or x == "eps"
    if per_eps:
        e = sub["eps"].broadcast_like(sub[var]).transpose(y, x).values.astype(float)
        zc = z / e
        clabel = f"{var} / eps [L]"
    else:
        zc = z
        clabel = f"{var} [L]"
    ax = fig.add_subplot(1, 2, 1)
    lo, hi, _ = _limits(zc, var)
    m = max(abs(lo), abs(hi))
    pm = ax.pcolormesh(xs, ys, np.ma.masked_invalid(zc), cmap=spec.cmap or _SIGNED_CMAP, vmin=-m, vmax=m,
                       shading="nearest", rasterized=True)
    cb = fig.colorbar(pm, ax=ax, pad=0.02)
    cb.set_label(clabel)
    handles = [Line2D([], [], color="k", lw=1.8, label="numerical zero (direction switch)")]
    zz = np.ma.masked_invalid(z)
    if np.nanmin(z) < 0 < np.nanmax(z):
        ax.contour(xs, ys, zz, levels=[0.0], colors="k", linewidths=1.8)
    if fo:
        zf = sub[fo].transpose(y, x).values.astype(float)
        if np.nanmin(zf) < 0 < np.nanmax(zf):
            ax.contour(xs, ys, np.ma.masked_invalid(zf), levels=[0.0], colors="gold", linewidths=1.6,
                       linestyles="dashed")
        handles.append(Line2D([], [], color="gold", lw=1.6, ls="--", label="first-order zero"))
    handles += _status_overlay(ax, sub, x, y, xs, ys)
    handles += _nan_background(ax, z, sub["status"].transpose(y, x).values)
    ax.legend(handles=handles, loc="lower left", fontsize=7, framealpha=0.85)
    _axes_setup(ax, ds, x, y)
    ax.set_title("sign of the displacement along e1", fontsize=9)

    ax2 = fig.add_subplot(1, 2, 2)
    n_lines = min(5, len(ys))
    picks = np.unique(np.linspace(0, len(ys) - 1, n_lines).round().astype(int))
    colors = _colors(len(picks))
    zline = zc  # per unit eps if eps is an axis: the first-order curves then coincide
    zfline = None
    if fo:
        zfline = zf / e if per_eps else zf
    fo_same = zfline is not None and per_eps and y == "eps" and np.allclose(
        zfline, zfline[:1], rtol=1e-9, atol=1e-12 * np.nanmax(np.abs(zfline)), equal_nan=True)
    for c, j in zip(colors, picks):
        yv = ys[j]
        lab = f"{y}={yv:.3g}" if isinstance(yv, (float, np.floating)) else f"{y}={yv}"
        ax2.plot(xs, zline[j], color=c, lw=1.4, label=f"{lab} numerical")
        if zfline is not None and not fo_same:
            ax2.plot(xs, zfline[j], color=c, lw=1.0, ls="--", label=f"{lab} first order")
    if fo_same:
        ax2.plot(xs, zfline[0], color="k", lw=1.2, ls="--", label="first order (every eps)")
    ax2.axhline(0.0, color="0.5", lw=0.6)
    if _is_log(xs):
        ax2.set_xscale("log")
    ax2.set_xlabel(_label(ds, x))
    ax2.set_ylabel(clabel)
    ax2.legend(fontsize=6, ncol=1, loc="best", framealpha=0.85)
    ax2.set_title("numerical (solid) vs first order (dashed)", fontsize=9)
    fig.suptitle(spec.title or f"{title}: direction switches of {var}" + (f" ({note})" if note else ""), fontsize=10)


def _gain(fig, ds, spec: FigureSpec, title: str) -> None:
    """Gain map on a categorical grid (equal cells, ticks = axis values): optimal-control grids are coarse."""
    var = spec.var or "gain"
    x, y = spec.x, spec.y
    sub, note = _select(ds, _variables(ds, var), (x, y), dict(spec.sel))
    xv, yv = ds[x].values, ds[y].values
    xs, ys = np.arange(len(xv)), np.arange(len(yv))
    z = sub[var].transpose(y, x).values.astype(float)
    ax = fig.add_subplot(111)
    f = z[np.isfinite(z)]
    lo, hi = (float(f.min()), float(f.max())) if f.size else (0.0, 1.0)
    lo, hi = min(lo, 1.0), max(hi, 1.0 + 1e-9)
    from matplotlib.colors import LogNorm, Normalize

    log = lo > 0 and hi / lo > 5
    norm = LogNorm(vmin=lo, vmax=hi) if log else Normalize(vmin=lo, vmax=hi)
    pm = ax.pcolormesh(xs, ys, np.ma.masked_invalid(z), cmap=spec.cmap or "magma", norm=norm,
                       shading="nearest", rasterized=True)
    cb = fig.colorbar(pm, ax=ax)
    cb.set_label(f"{var} (optimal / best sinusoid)" + (", log scale" if log else ""))
    if len(xs) * len(ys) <= 400:
        for j in range(len(ys)):
            for i in range(len(xs)):
                if np.isfinite(z[j, i]):
                    ax.text(xs[i], ys[j], f"{z[j, i]:.2f}", ha="center", va="center", fontsize=8,
                            color="w" if norm(z[j, i]) < 0.6 else "k")
    if f.size > 3 and lo < 1.0 < hi and len(xs) > 1 and len(ys) > 1:
        ax.contour(xs, ys, np.ma.masked_invalid(z), levels=[1.0], colors="c", linewidths=1.5)
    handles = _status_overlay(ax, sub, x, y, xs, ys)
    handles += _nan_background(ax, z, sub["status"].transpose(y, x).values)
    if handles:
        ax.legend(handles=handles, loc="upper left", fontsize=7)

    def fmt(v):
        return f"{v:.3g}" if isinstance(v, (float, np.floating)) else str(v)

    ax.set_xticks(xs, [fmt(v) for v in xv])
    ax.set_yticks(ys, [fmt(v) for v in yv])
    ax.set_xlabel(_label(ds, x))
    ax.set_ylabel(_label(ds, y))
    ax.set_title(spec.title or f"{title}: gain of the optimal gait over the best sinusoid"
                 + (f"\n({note})" if note else ""), fontsize=9)


def _lines(fig, ds, spec: FigureSpec, title: str) -> None:
    var, x, y = spec.var, spec.x, spec.y
    names = _variables(ds, var, spec.fo_var)
    keep = (x,) if y is None else (x, y)
    sub, note = _select(ds, names, keep, dict(spec.sel))
    ax = fig.add_subplot(111)
    xs = ds[x].values
    if y is None:
        series = [(None, sub[var].values, sub[spec.fo_var].values if spec.fo_var else None)]
    else:
        ys = ds[y].values
        picks = np.unique(np.linspace(0, len(ys) - 1, min(6, len(ys))).round().astype(int))
        series = [(ys[j], sub[var].isel({y: j}).values,
                   sub[spec.fo_var].isel({y: j}).values if spec.fo_var else None) for j in picks]
    colors = _colors(len(series))
    for c, (yv, zv, fv) in zip(colors, series):
        lab = "" if yv is None else (f"{y}={yv:.3g}" if isinstance(yv, (float, np.floating)) else f"{y}={yv}")
        ax.plot(xs, zv, color=c, lw=1.4, marker="o" if len(xs) < 30 else None, ms=3, label=lab or var)
        if fv is not None:
            ax.plot(xs, fv, color=c, lw=1.0, ls="--", label=(lab + " first order").strip())
    ax.axhline(0.0, color="0.5", lw=0.6)
    if _is_log(xs):
        ax.set_xscale("log")
    ax.set_xlabel(_label(ds, x))
    units = ds[var].attrs.get("units", "")
    ax.set_ylabel(f"{var} [{units}]" if units and units != "1" else var)
    n_entries = len(series) * (2 if spec.fo_var else 1)
    ax.legend(fontsize=7, ncol=2 if n_entries > 6 else 1, loc="best", framealpha=0.85)
    ax.set_title(spec.title or f"{title}: {ds[var].attrs.get('long_name', var)}" + (f"\n({note})" if note else ""),
                 fontsize=9)


def figure_filename(stem: str, spec: FigureSpec) -> str:
    """``<stem>_<kind>_<var>_<x>_<y>.png`` (``<var>`` left out when it equals ``<kind>``)."""
    var = spec.var or ("gain" if spec.kind == "gain" else "dQ_x")
    parts = [stem, spec.kind, "" if var == spec.kind else var, spec.x or "", spec.y or ""]
    return "_".join(p for p in parts if p) + ".png"


def plot_figure(ds, spec: FigureSpec, path: str | Path, *, dpi: int = 150) -> Path:
    """Draw one figure of a stored atlas and save it as PNG.

    Parameters
    ----------
    ds : xarray.Dataset
        A stored atlas (:func:`swimoc.atlas.store.open_atlas`).
    spec : FigureSpec
        Kind, variable, axes (``x``, ``y``), fixed other axes (``sel``), ...
    path : str or Path
        Output PNG.
    dpi : int

    Returns
    -------
    Path
    """
    if spec.kind not in ("heatmap", "switch", "gain", "lines"):
        raise ValueError(f"kind must be heatmap, switch, gain or lines, got {spec.kind!r}")
    dims = [d for d in ds.dims]
    x = spec.x or (dims[-1] if dims else None)
    y = spec.y
    if spec.kind != "lines" and y is None:
        others = [d for d in dims if d != x and ds.sizes[d] > 1] or [d for d in dims if d != x]
        if not others:
            raise ValueError("a 2-D figure needs two axes; the atlas has only "
                             f"{', '.join(dims) or 'none'} (use kind 'lines')")
        y = others[0]
    if x is None:
        raise ValueError("the atlas has no axes to plot against")
    if x == y:
        raise ValueError(f"x and y must be different axes, both are {x!r}")
    spec = FigureSpec(kind=spec.kind, var=spec.var or ("gain" if spec.kind == "gain" else None), x=x, y=y,
                      sel=spec.sel, title=spec.title, levels=spec.levels, cmap=spec.cmap, fo_var=spec.fo_var)
    if spec.kind in ("heatmap", "lines") and spec.var is None:
        raise ValueError(f"kind {spec.kind!r} needs a variable (--var); variables: {', '.join(ds.data_vars)}")
    title = ds.attrs.get("title", "atlas")
    wide = spec.kind == "switch"
    with style_context(DEFAULT_STYLE):
        fig = new_figure(*((12.5, 5.0) if wide else (7.2, 5.4)), layout=None)
        try:
            {"heatmap": _heatmap, "switch": _switch, "gain": _gain, "lines": _lines}[spec.kind](fig, ds, spec, title)
            fig.tight_layout()
            path = Path(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            fig.savefig(path, dpi=dpi, format="png")
        finally:
            fig.clear()
    return path


def default_figures(defn: SweepDefinition, ds) -> list[FigureSpec]:
    """The figures declared in the definition's ``[plot]``, or a sensible automatic set."""
    if defn.figures:
        return list(defn.figures)
    turns = swimmer(defn.swimmer).turns  # rotation per cycle is the primary output
    dims = [d for d in ds.dims if ds.sizes[d] > 1]
    gait_axes = [d for d in dims if d in defn.gait.parameters]
    if not dims:
        return []
    x = gait_axes[0] if gait_axes else dims[0]
    rest = [d for d in dims if d != x]
    if not rest:
        var = "dphi" if turns and "dphi" in ds else ("dQ_x" if "dQ_x" in ds else
                                                                          ("gain" if "gain" in ds else "dQ_x_fo"))
        fo = f"{var}_fo" if f"{var}_fo" in ds else None
        return [FigureSpec(kind="lines", var=var, x=x, fo_var=fo)]
    y = rest[0]
    figs = []
    if "gain" in ds:
        figs.append(FigureSpec(kind="gain", var="gain", x=x, y=y))
    main = (["dphi", "dQ_x", "dQ_y"] if turns else ["dQ_x", "dQ_y", "dQ_abs"])
    for v in main:
        if v in ds:
            figs.append(FigureSpec(kind="heatmap", var=v, x=x, y=y, fo_var=f"{v}_fo" if f"{v}_fo" in ds else None))
        elif f"{v}_fo" in ds:
            figs.append(FigureSpec(kind="heatmap", var=f"{v}_fo", x=x, y=y))
    if "dQ_x" in ds and "dQ_x_fo" in ds and not turns:  # direction switches of a non-turning swimmer
        figs.append(FigureSpec(kind="switch", var="dQ_x", x=x, y=y, fo_var="dQ_x_fo"))
    return figs


def plot_default(ds, defn: SweepDefinition, out_dir: str | Path, stem: str, *, dpi: int = 150) -> list[Path]:
    """Draw :func:`default_figures` into ``out_dir``; returns the PNG paths."""
    out_dir = Path(out_dir)
    paths = []
    for spec in default_figures(defn, ds):
        paths.append(plot_figure(ds, spec, out_dir / figure_filename(stem, spec), dpi=dpi))
    return paths
