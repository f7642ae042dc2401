"""Paper Figures 5 and 6: the internally actuated swimmer (rho = 0.2, eps = 0.7).

Physics
-------
The elastic tail is hinged to the cargo and a motor prescribes the joint angle
``alpha(t)`` between the cargo axis ``e_phi`` and the tail axis ``e_theta``
(``theta = phi + alpha``, ``|alpha| <= pi/2``; at ``|alpha| = pi/2`` the
tail touches the cargo).  The cargo orientation ``phi``
is free: at first order in the Machin number ``eps`` the rotation and the
displacement per period are area integrals over the domain Omega enclosed by
the curve ``t -> (alphadot(t), alpha(t))`` (paper, eqs. ``Dphi``, ``Dq_int``)::

    Delta phi  = eps int_Omega W(alpha) dpsi dalpha,
    Delta_0 Q  = eps int_Omega V(alpha) dpsi dalpha,

with ``W`` odd in ``alpha`` (positive for ``alpha < 0``) and ``V . e1 < 0``.
Successive periods compose a rotation by ``Delta phi`` and a translation, so
the cycle-start points lie on a circle (eq. ``delta_n``).

Questions (paper, Section 4.2)
------------------------------
* Fig. 5: a sinusoid ``alpha = A sin(2 pi t)`` has Omega symmetric about the
  psi axis: no net rotation, straight head-first swimming.  As in the paper
  ``A = pi/2``: at the turning points the tail touches the cargo (the closed
  bound ``|alpha| <= pi/2``, the paper's own limit case).  The model behaves
  there: the orbit converges in the number of intervals (32..192 agree to 6
  digits), the deflected tail stays outside the cargo sphere (it bends away
  from it) and the first order agrees within 0.4 %.  The result carries the
  validity note "the tail touches the cargo" (contact forces are not modelled).
* Fig. 6: a velocity-modulated gait ``alpha = A sin(2 pi t + m cos 2 pi t)``
  (``A = 1.4``, alphadot much larger for ``alpha < 0``) puts more of Omega
  where ``W > 0``: the swimmer turns counter-clockwise every period and swims
  along a circle.  The path is drawn over enough periods (about a quarter
  turn) to see it curve, with the circle through the period starts.

Numerics: periodic Radau collocation + Newton on the Legendre-Galerkin tail
model (no transient); first order from :class:`swimoc.theory.internal.InternalTheory`.
If that module is unavailable the W/V maps are replaced by the bare Omega.
Stored as ``results/paper/fig5.npz/.json`` and ``fig6.npz/.json``, drawn from the
arrays alone into ``fig5.png``, ``fig6.png``.

Run (from the project root; about 10 s)::

    python problems/paper_figures_internal.py              # compute + plot
    python problems/paper_figures_internal.py --plot-only  # redraw from results/paper/*.npz

Expect: Fig. 5 ``Delta phi ~ 0``, ``Delta_0 Q ~ (-0.00655, +0.00043)`` (first order
``(-0.00652, 0)``; the small e2 part scales like eps^2, a second-order effect); Fig. 6
``Delta phi ~ +9e-4`` rad per period (counter-clockwise; first order about
0.6 of it at this large eps), circle radius ~ 7.6 tail lengths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D

from swimoc import InternalSwimmer, Params, Sinusoid, periodic_orbit, velocity_modulated
from swimoc.products import ProblemScript, Step, options_to_dict, stderr_logger
from swimoc.io import load_arrays, save_arrays
from swimoc.validity import indicators, orbit_warnings
from swimoc.plotting import (OrbitData, field_from_samples, motility_map, new_figure, panel_label, plot_snapshots,
                             plot_time_series, plot_trajectory, savefig, style_context)
from swimoc.plotting.layout import map_window, stacked_axes
from swimoc.plotting.style import DEFAULT_STYLE, LABELS

try:  # first-order theory (optional: the maps are drawn only if it is available)
    from swimoc.theory.internal import InternalTheory
except ImportError:  # pragma: no cover - depends on the sibling module
    InternalTheory = None

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ("fig5", "fig6")
MAP_SAMPLES = 801
ALPHA_EDGE = 0.5 * math.pi  # the closed range: the touching tail included


@dataclass(frozen=True)
class InternalFigureOptions:
    """Settings of the internal-swimmer figures."""

    out: Path = ROOT / "results" / "paper"
    rho: float = 0.2
    eps: float = 0.7
    nodes: int = 10
    intervals: int = 128
    degree: int = 3
    amplitude: float = 1.4  # Fig. 6
    fig5_amplitude: float = 0.5 * math.pi  # the paper's (pi/2) sin 2 pi t, touching the cargo at the turns
    modulation: float = 0.7
    cycles_series: int = 3
    cycles_path: int = 10
    cycles_curve: int = 0  # 0: about a quarter turn
    snapshots: int = 8

    def params(self) -> Params:
        """Model parameters."""
        return Params.paper(rho=self.rho, eps=self.eps)

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return options_to_dict(self, ROOT)


log = stderr_logger("paper_figures_internal")


# ----------------------------------------------------------------------------- compute
def _compute(opts: InternalFigureOptions, figure: str, gait, description: str, amplitude: float, note: str,
             extra: dict[str, np.ndarray] | None = None) -> Path:
    p = opts.params()
    model = InternalSwimmer(p, drive="angle", modes=opts.nodes)
    orbit = periodic_orbit(model, gait, method="collocation", intervals=opts.intervals, degree=opts.degree)
    data = OrbitData.from_orbit(orbit)
    arrays = {"params": np.array([p.eps, p.rho, p.gamma, p.eta, p.eta_rot]),
              "amplitude": np.array(amplitude), **data.to_arrays("gait_"), **(extra or {})}
    meta = {"figure": figure, "description": description, "options": opts.to_dict(), "params": p.to_dict(),
            "model": model.describe(), "gait": gait.to_dict(), "gait_spec": gait.spec(),
            "solver": orbit.summary(), "note": note, "warnings": orbit_warnings(orbit),
            "validity": indicators(orbit).to_dict()}
    if InternalTheory is not None:
        th = InternalTheory(p)
        y = np.linspace(-ALPHA_EDGE, ALPHA_EDGE, MAP_SAMPLES)
        dq1, dphi1 = th.dQ_first_order(gait), th.dphi_first_order(gait)
        arrays.update({"map_y": y, "map_W": th.W(y), "map_V": th.V(y), "dQ_first": dq1, "dphi_first": np.array(dphi1)})
        meta["first_order"] = {"dQ": [float(v) for v in dq1], "dphi": float(dphi1)}
    else:
        meta["first_order"] = None
        log("swimoc.theory.internal not available: maps without W and V")
    circ = data.circle()
    meta["circle"] = None if circ is None else {"centre": circ[0].tolist(), "radius": circ[1]}
    log(f"{figure}: dQ = {orbit.dQ}, dphi = {orbit.dphi:.4g} ({orbit.wall_s:.2f} s); first order "
        f"{meta['first_order']}")
    return save_arrays(opts.out / f"{figure}.npz", arrays, meta)


def compute_fig5(opts: InternalFigureOptions) -> Path:
    """Sinusoid alpha = A sin(2 pi t)."""
    a = opts.fig5_amplitude
    note = ("the paper's amplitude pi/2: the tail touches the cargo at |alpha| = pi/2 (closed bound, accepted for "
            "prescribed angles)" if abs(a - 0.5 * math.pi) < 1e-12 else f"alpha amplitude {a:g}")
    return _compute(opts, "fig5", Sinusoid(a), "internal swimmer, sinusoid alpha = A sin(2 pi t)", a, note)


def compute_fig6(opts: InternalFigureOptions) -> Path:
    """Velocity-modulated alpha = A sin(2 pi t + m cos 2 pi t), fast for alpha < 0."""
    gait = velocity_modulated(opts.amplitude, opts.modulation, 0.0)
    return _compute(opts, "fig6", gait, "internal swimmer, velocity-modulated alpha, fast for alpha < 0",
                    opts.amplitude, f"alpha amplitude {opts.amplitude:g} < pi/2",
                    extra={"modulation": np.array(opts.modulation)})


# ----------------------------------------------------------------------------- plot
def _fmt_vec(v: np.ndarray) -> str:
    return f"({v[0]:+.5f}, {v[1]:+.5f})"


def _fmt_angle(v: float) -> str:
    return f"{v:+.3g}" if abs(v) >= 1e-10 else "0 (below 1e-10)"


def _curve_cycles(d: OrbitData, opts: InternalFigureOptions) -> int:
    if opts.cycles_curve:
        return int(opts.cycles_curve)
    if abs(d.dphi) < 1e-9:
        return 200
    return int(min(20000, max(50, 100 * round(0.5 * math.pi / abs(d.dphi) / 100))))


def _figure(arrays: dict, title: str, label: str, opts: InternalFigureOptions, curved: bool):
    style = DEFAULT_STYLE
    d = OrbitData.from_arrays(arrays, "gait_")
    eps, rho = arrays["params"][0], arrays["params"][1]
    fig = new_figure(14.0, 8.8)
    fig.get_layout_engine().set(wspace=0.05, hspace=0.06)
    gs = fig.add_gridspec(2, 3, height_ratios=[1.55, 1.0], width_ratios=[1.0, 1.0, 1.0])
    col = style.colors[0]
    # (a) time series
    axes = stacked_axes(fig, gs[0, 0], 3)
    plot_time_series(axes, d, cycles=opts.cycles_series, color=col, components=False)
    axes[0].legend(handles=[Line2D([], [], color=col, label=LABELS["Qx"]),
                            Line2D([], [], color=col, ls="--", label=LABELS["Qy"])], loc="best",
                   framealpha=0.9, fontsize=style.font_size - 1.5)
    axes[0].set_title(label, loc="left")
    panel_label(axes[0], "(a)")
    # (b) motility maps
    curve = (*d.curve(), label)
    psi_r, _ = map_window([curve[:2]], pad=0.15)
    y_r = (-0.5 * math.pi, 0.5 * math.pi)
    ax_w = fig.add_subplot(gs[0, 1])
    ax_v = fig.add_subplot(gs[0, 2])
    if "map_W" in arrays:
        motility_map(ax_w, field_from_samples(arrays["map_y"], arrays["map_W"]), psi_range=psi_r, y_range=y_r,
                     curves=[curve], ylabel="alpha", field_label=r"$W(\alpha)$", legend_loc="upper right")
        ax_w.set_title(r"rotation map $W$: $\Delta\phi=\epsilon\int_\Omega W$", loc="left")
        motility_map(ax_v, field_from_samples(arrays["map_y"], arrays["map_V"]), psi_range=psi_r, y_range=y_r,
                     curves=[curve], ylabel="alpha", component="e2", n=(13, 13), legend=False)
        ax_v.set_title(r"translation map $\mathbf{V}$ (arrows): $\Delta_0\mathbf{Q}=\epsilon\int_\Omega\mathbf{V}$",
                       loc="left")
        fo = (rf"first order: $\epsilon\int_\Omega W$ = {_fmt_angle(float(arrays['dphi_first']))} rad," + "\n"
              + rf"    $\epsilon\int_\Omega\mathbf{{V}}$ = {_fmt_vec(arrays['dQ_first'])}")
    else:
        for ax in (ax_w, ax_v):
            motility_map(ax, None, psi_range=psi_r, y_range=y_r, curves=[curve], ylabel="alpha")
            ax.text(0.5, 0.02, "W, V not drawn: swimoc.theory.internal unavailable", transform=ax.transAxes,
                    ha="center", fontsize=style.font_size - 1)
        fo = "first order: not available"
    panel_label(ax_w, "(b)")
    # (c) snapshots
    ax_s = fig.add_subplot(gs[1, 0:2])
    plot_snapshots(ax_s, d, n=opts.snapshots, frame="attachment", layout="grid", ncols=4)
    ax_s.set_title("snapshots over one period, frame translating with the cargo-tail contact point (+); "
                   "dotted: straight tail axis", loc="left", fontsize=style.font_size)
    panel_label(ax_s, "(c)", y=0.98)
    # (d) path
    ax_p = fig.add_subplot(gs[1, 2])
    cycles = _curve_cycles(d, opts) if curved else opts.cycles_path
    art = plot_trajectory(ax_p, d, cycles=cycles, color=col, lw=0.5 if curved else None,
                          start_every=max(1, cycles // 12), show_circle=True if curved else None, fit_circle=curved)
    text = (rf"numerical: $\Delta\phi$ = {_fmt_angle(d.dphi)} rad," + "\n" + rf"    $\Delta_0\mathbf{{Q}}$ = {_fmt_vec(d.dQ)}"
            + "\n" + fo)
    if art.circle is not None:
        centre, radius = d.circle()
        ax_p.plot(*centre, "x", color=col, ms=5)
        text += "\n" + r"circle through the period starts:" + "\n" + rf"    radius {radius:.2f} $L$, centre $\times$"
        ax_p.annotate("", xy=art.cycle_starts[-1], xytext=art.cycle_starts[-2] if cycles > 1 else (0, 0),
                      arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.2})
        ins = ax_p.inset_axes([0.58, 0.5, 0.4, 0.4])
        plot_trajectory(ins, d, cycles=opts.cycles_path, color=col, lw=0.8, show_circle=False)
        ins.set_title(f"first {opts.cycles_path} periods", fontsize=style.font_size - 2, pad=2)
        ins.set_xlabel("")
        ins.set_ylabel("")
        ins.tick_params(labelsize=style.font_size - 3, length=2)
    ax_p.set_title(rf"$\mathbf{{Q}}(t)$ over {cycles} periods" + (", circle dotted" if curved else ""),
                   loc="left")
    panel_label(ax_p, "(d)")
    leg = ax_p.legend(handles=[Line2D([], [], ls="none", label=text)], loc="upper center",
                      bbox_to_anchor=(0.5, -0.14), handlelength=0, handletextpad=0, fontsize=style.font_size - 1,
                      framealpha=0.9)
    for txt in leg.get_texts():
        txt.set_multialignment("left")
    fig.suptitle(rf"{title} — internally actuated swimmer, $\rho={rho:g}$, $\epsilon={eps:g}$",
                 fontsize=style.title_size + 1)
    return fig


def plot_fig5(opts: InternalFigureOptions) -> Path:
    """Draw fig5.png from fig5.npz."""
    arrays, _ = load_arrays(opts.out / "fig5.npz")
    a = float(arrays["amplitude"])
    with style_context():
        label = (r"$\alpha=\frac{\pi}{2}\,\sin 2\pi t$ (tail touches the cargo at $|\alpha|=\pi/2$)"
                 if abs(a - 0.5 * math.pi) < 1e-12 else rf"$\alpha={a:g}\,\sin 2\pi t$")
        fig = _figure(arrays, "Fig. 5: sinusoidal actuation", label, opts, curved=False)
        return savefig(fig, opts.out / "fig5.png")


def plot_fig6(opts: InternalFigureOptions) -> Path:
    """Draw fig6.png from fig6.npz."""
    arrays, _ = load_arrays(opts.out / "fig6.npz")
    a, m = float(arrays["amplitude"]), float(arrays["modulation"])
    with style_context():
        fig = _figure(arrays, "Fig. 6: velocity-modulated actuation, fast for $\\alpha<0$",
                      rf"$\alpha={a:g}\,\sin(2\pi t+{m:g}\cos 2\pi t)$", opts, curved=True)
        return savefig(fig, opts.out / "fig6.png")


COMPUTE = {"fig5": compute_fig5, "fig6": compute_fig6}
PLOT = {"fig5": plot_fig5, "fig6": plot_fig6}


def summary(opts: InternalFigureOptions) -> str:
    """Short human summary from the stored results."""
    lines = []
    for f in FIGURES:
        path = opts.out / f"{f}.npz"
        if not path.exists():
            continue
        a, meta = load_arrays(path)
        line = f"{f}: dphi {float(a['gait_dphi']):+.4g} rad/period, dQ {_fmt_vec(a['gait_dQ'])}"
        if "dphi_first" in a:
            line += f" | first order dphi {float(a['dphi_first']):+.4g}, dQ {_fmt_vec(a['dQ_first'])}"
        if meta.get("circle") and abs(float(a["gait_dphi"])) > 1e-10:  # no circle for a round-off rotation
            line += f" | circle radius {meta['circle']['radius']:.3f}"
        lines.append(line)
    return "\n".join(lines)


def _add_arguments(ap) -> None:
    d = InternalFigureOptions()
    ap.add_argument("--nodes", "--modes", dest="nodes", type=int, default=d.nodes, help="tail modes")
    ap.add_argument("--intervals", type=int, default=d.intervals, help="collocation intervals per period")
    ap.add_argument("--amplitude", type=float, default=d.amplitude, help="alpha amplitude of Fig. 6 (<= pi/2)")
    ap.add_argument("--fig5-amplitude", type=float, default=d.fig5_amplitude,
                    help="alpha amplitude of Fig. 5 (default pi/2, the paper's; <= pi/2)")
    ap.add_argument("--modulation", type=float, default=d.modulation, help="velocity modulation m of Fig. 6")
    ap.add_argument("--cycles-curve", type=int, default=d.cycles_curve,
                    help="periods of the Fig. 6 path (0: about a quarter turn)")


def _options(a) -> InternalFigureOptions:
    return InternalFigureOptions(out=a.out, nodes=a.nodes, intervals=a.intervals, amplitude=a.amplitude,
                                 fig5_amplitude=a.fig5_amplitude, modulation=a.modulation,
                                 cycles_curve=a.cycles_curve)


#: The script: one step per figure (compute -> store, plot from the store), the summary on stdout.
SCRIPT = ProblemScript(name="paper_figures_internal", description=__doc__.split("\n")[0],
                       steps=tuple(Step(f, COMPUTE[f], PLOT[f]) for f in FIGURES),
                       default_out=InternalFigureOptions().out, options=_options, add_arguments=_add_arguments,
                       report=summary)


def main(argv: list[str] | None = None) -> int:
    """Compute (unless --plot-only) and draw the selected figures; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    raise SystemExit(main())
