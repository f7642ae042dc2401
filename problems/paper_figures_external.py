"""Paper Figures 2, 3 and 4: the externally actuated swimmer (rho = 0.15, eps = 0.4).

Physics
-------
A spherical cargo of radius ``rho`` (in tail lengths) with an elastic tail clamped
to it; the orientation ``phi(t)`` of the cargo is prescribed (an external field
turns it).  At first order in the Machin number ``eps`` the displacement per
period is an area integral over the domain Omega enclosed by the gait curve
``t -> (phidot(t), phi(t))`` (paper, eq. ``Dq``)::

    Delta Q = eps int_Omega V dpsi dphi + O(eps^2),    V = C e_phi,  C < 0,

and for ``phi = A sin(2 pi t)``: ``Delta Q . e1 = eps C (2 pi)^2 A J1(A)`` (eq. ``Horiz``).

Questions (paper, Section 3.2)
------------------------------
* Fig. 2: does the sinusoid ``phi = sin(2 pi t)`` move the swimmer head-first
  (``-e1``), as ``V . e1 < 0`` inside Omega says?
* Fig. 3: does a velocity-modulated gait of the same amplitude (slow for
  ``phi > 0``, fast for ``phi < 0``; :func:`swimoc.gaits.velocity_modulated`)
  move it laterally to ``+e2``, and its mirror ``-phi`` to ``-e2``?
* Fig. 4: the horizontal displacement against the amplitude ``A`` switches
  sign near the zeros of ``J1`` -- how close are the numerical switches?

Each figure is computed by the periodic-orbit solver (spectral harmonic
balance of the Legendre-Galerkin tail model, no transient), stored under
``results/paper/figN.npz`` (arrays) + ``figN.json`` (parameters,
discretisation, solver statistics, provenance), then drawn from the stored
arrays alone into ``figN.png``.  Fig. 4 also writes ``fig4_table.csv``.

Run (from the project root; a few seconds)::

    python problems/paper_figures_external.py              # compute + plot
    python problems/paper_figures_external.py --plot-only  # redraw from results/paper/*.npz
    python problems/paper_figures_external.py --only fig4 --amplitudes 200

Expect: Fig. 2 ``Delta Q ~ (-0.027, 0)`` per period (first order -0.028);
Fig. 3 ``Delta Q . e2 > 0`` for the modulated gait and ``< 0`` for its mirror;
Fig. 4 numerical switches at A ~ 3.90, 7.13, 10.34 against the J1 zeros
3.83, 7.02, 10.17 (the first-order curve is within a few per cent elsewhere).
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from scipy.optimize import brentq

from swimoc import ExternalSwimmer, Params, Sinusoid, periodic_orbit, velocity_modulated
from swimoc.products import ProblemScript, Step, options_to_dict, stderr_logger
from swimoc.io import load_arrays, save_arrays
from swimoc.plotting import (OmegaCurve, OrbitData, field_from_samples, motility_map, new_figure, panel_label, plot_snapshots,
                             plot_time_series, plot_trajectory, savefig, style_context)
from swimoc.plotting.layout import map_window, stacked_axes
from swimoc.plotting.style import DEFAULT_STYLE, LABELS
from swimoc.theory.external import C, dQ_first_order, dQx_sinusoid, direction_switch_amplitudes, velocity_field

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ("fig2", "fig3", "fig4")
MAP_SAMPLES = 801


@dataclass(frozen=True)
class ExternalFigureOptions:
    """Settings of the external-swimmer figures (defaults: the paper's)."""

    out: Path = ROOT / "results" / "paper"
    rho: float = 0.15
    eps: float = 0.4
    nodes: int = 10
    n_time: int = 256
    amplitude: float = 1.0
    modulation: float = 0.6
    n_amplitudes: int = 150
    a_max: float = 12.0
    a_minus: float = 3.0
    a_plus: float = 4.6
    cycles_series: int = 3
    cycles_path: int = 10
    cycles_inset: int = 4
    snapshots: int = 8

    def params(self) -> Params:
        """Model parameters."""
        return Params.paper(rho=self.rho, eps=self.eps)

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return options_to_dict(self, ROOT)


log = stderr_logger("paper_figures_external")


# ----------------------------------------------------------------------------- compute
def _common_arrays(p: Params, y_half: float) -> dict[str, np.ndarray]:
    y = np.linspace(-y_half, y_half, MAP_SAMPLES)
    return {"params": np.array([p.eps, p.rho, p.gamma, p.eta, p.eta_rot]), "C": np.array(C(p)),
            "map_y": y, "map_V": velocity_field(p, y)}


def _orbit_meta(orbit, gait, first_order) -> dict:
    return {"gait": gait.to_dict(), "gait_spec": gait.spec(), "solver": orbit.summary(),
            "dQ_first_order": [float(v) for v in first_order]}


def _base_meta(opts: ExternalFigureOptions, p: Params, model, figure: str, description: str) -> dict:
    return {"figure": figure, "description": description, "options": opts.to_dict(), "params": p.to_dict(),
            "model": model.describe(), "C": C(p)}


def compute_fig2(opts: ExternalFigureOptions) -> Path:
    """Sinusoid phi = A sin(2 pi t): one periodic orbit, stored as fig2.npz/.json."""
    p = opts.params()
    model = ExternalSwimmer(p, drive="angle", modes=opts.nodes)
    gait = Sinusoid(opts.amplitude)
    orbit = periodic_orbit(model, gait, n_time=opts.n_time)
    fo = dQ_first_order(p, gait)
    arrays = {**_common_arrays(p, 3.5), **OrbitData.from_orbit(orbit).to_arrays("sine_"),
              "sine_dQ_first": fo}
    meta = _base_meta(opts, p, model, "fig2", "external swimmer, sinusoid phi = A sin(2 pi t)")
    meta["orbits"] = {"sine": _orbit_meta(orbit, gait, fo)}
    log(f"fig2: dQ = {orbit.dQ}, first order {fo}")
    return save_arrays(opts.out / "fig2.npz", arrays, meta)


def compute_fig3(opts: ExternalFigureOptions) -> Path:
    """Velocity-modulated gait and its mirror -phi: two orbits, stored as fig3.npz/.json."""
    p = opts.params()
    model = ExternalSwimmer(p, drive="angle", modes=opts.nodes)
    gaits = {"vm": velocity_modulated(opts.amplitude, opts.modulation), "mirror": -velocity_modulated(
        opts.amplitude, opts.modulation)}
    arrays = {**_common_arrays(p, 3.5), "modulation": np.array(opts.modulation)}
    meta = _base_meta(opts, p, model, "fig3", "external swimmer, velocity-modulated gait "
                      "A sin(2 pi t + m cos 2 pi t) and its mirror")
    meta["orbits"] = {}
    for name, gait in gaits.items():
        orbit = periodic_orbit(model, gait, n_time=opts.n_time)
        fo = dQ_first_order(p, gait)
        arrays.update(OrbitData.from_orbit(orbit).to_arrays(name + "_"))
        arrays[name + "_dQ_first"] = fo
        meta["orbits"][name] = _orbit_meta(orbit, gait, fo)
        log(f"fig3 {name}: dQ = {orbit.dQ}, first order {fo}")
    up, down = meta["orbits"]["vm"]["solver"]["dQ"][1], meta["orbits"]["mirror"]["solver"]["dQ"][1]
    meta["lateral_check"] = {"vm_moves_to_plus_e2": bool(up > 0), "mirror_moves_to_minus_e2": bool(down < 0)}
    if not (up > 0 > down):
        log(f"WARNING: lateral directions not as in the paper (vm {up:+.3g}, mirror {down:+.3g})")
    return save_arrays(opts.out / "fig3.npz", arrays, meta)


def compute_fig4(opts: ExternalFigureOptions) -> Path:
    """Amplitude sweep of the sinusoid: dQ.e1(A) numerical vs first order, switch amplitudes, insets."""
    p = opts.params()
    model = ExternalSwimmer(p, drive="angle", modes=opts.nodes)

    def dqx(a: float) -> float:
        """Numerical Delta Q . e1 for the sinusoid of amplitude a."""
        return float(periodic_orbit(model, Sinusoid(a), n_time=opts.n_time).dQ[0])

    A = np.linspace(opts.a_max / opts.n_amplitudes, opts.a_max, opts.n_amplitudes)
    t0 = time.perf_counter()
    orbits = [periodic_orbit(model, Sinusoid(a), n_time=opts.n_time) for a in A]
    num = np.array([o.dQ for o in orbits])
    sweep_s = time.perf_counter() - t0
    first = np.asarray(dQx_sinusoid(p, A))
    # numerical direction switches: sign changes of the sweep, refined by Brent's method
    idx = np.nonzero(np.sign(num[:-1, 0]) * np.sign(num[1:, 0]) < 0)[0]
    switches = np.array([brentq(dqx, A[i], A[i + 1], xtol=1e-10) for i in idx])
    zeros = direction_switch_amplitudes(max(1, int(np.sum(direction_switch_amplitudes(8) < opts.a_max))))
    zeros = zeros[zeros <= opts.a_max]
    arrays = {**_common_arrays(p, opts.a_max + 0.5), "A": A, "dQ_num": num, "dQx_first": first,
              "switch_num": switches, "switch_first": zeros}
    insets = {}
    for name, a in (("am", opts.a_minus), ("ap", opts.a_plus)):
        o = periodic_orbit(model, Sinusoid(a), n_time=opts.n_time)
        arrays.update(OrbitData.from_orbit(o).to_arrays(name + "_"))
        insets[name] = {"A": a, **_orbit_meta(o, Sinusoid(a), dQ_first_order(p, Sinusoid(a)))}
    meta = _base_meta(opts, p, model, "fig4", "external swimmer, sinusoids A sin(2 pi t), 0 < A <= a_max")
    meta.update({
        "sweep": {"n_amplitudes": int(A.size), "a_max": opts.a_max, "wall_s": sweep_s,
                  "max_residual": max(o.residual for o in orbits),
                  "max_spectral_tail": max(o.convergence["spectral_tail"] for o in orbits),
                  "discretisation": dict(orbits[0].discretisation)},
        "switch_amplitudes_numerical": switches.tolist(), "switch_amplitudes_first_order": zeros.tolist(),
        "insets": insets,
    })
    table = opts.out / "fig4_table.csv"
    table.parent.mkdir(parents=True, exist_ok=True)
    with table.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["A", "dQx_numerical", "dQx_first_order", "dQy_numerical"])
        for a, q, f in zip(A, num, first):
            w.writerow([f"{a:.6g}", f"{q[0]:.10g}", f"{f:.10g}", f"{q[1]:.3g}"])
    log(f"fig4: {A.size} amplitudes in {sweep_s:.2f} s; table {table}")
    return save_arrays(opts.out / "fig4.npz", arrays, meta)


# ----------------------------------------------------------------------------- plot
def _title(arrays: dict) -> str:
    eps, rho = arrays["params"][0], arrays["params"][1]
    return rf"externally actuated swimmer, $\rho={rho:g}$, $\epsilon={eps:g}$"


def _fmt_vec(v: np.ndarray) -> str:
    return f"({v[0]:+.4f}, {v[1]:+.4f})"


def _gait_figure(arrays: dict, names: tuple[str, ...], labels: tuple[str, ...], title: str, opts,
                 component: str = "e1") -> object:
    """Shared layout of Figs. 2 and 3: (a) time series, (b) motility map, (c) snapshots, (d) path."""
    style = DEFAULT_STYLE
    data = [OrbitData.from_arrays(arrays, n + "_") for n in names]
    colors = style.colors[: len(names)]
    fig = new_figure(13.0, 7.8)
    fig.get_layout_engine().set(wspace=0.06)
    gs = fig.add_gridspec(2, 3, height_ratios=[2.3, 1.0], width_ratios=[1.05, 1.15, 1.0])
    # (a)
    ax_q, ax_phi = stacked_axes(fig, gs[0, 0], 2)
    for d, col, lab in zip(data, colors, labels):
        plot_time_series([ax_q, ax_phi], d, cycles=opts.cycles_series, color=col, components=False, label=lab)
    handles = [Line2D([], [], color="k", ls="-", label=LABELS["Qx"]),
               Line2D([], [], color="k", ls="--", label=LABELS["Qy"])]
    if len(names) > 1:
        handles += [Line2D([], [], color=c, label=lab) for c, lab in zip(colors, labels)]
    ax_q.legend(handles=handles, loc="upper left", ncol=2 if len(names) > 1 else 1, framealpha=0.9)
    panel_label(ax_q, "(a)")
    # (b)
    ax_m = fig.add_subplot(gs[0, 1])
    curves = [(*d.curve(), lab) for d, lab in zip(data, labels)]
    psi_r, y_r = map_window([c[:2] for c in curves], pad=0.2, y_min=2.0)
    motility_map(ax_m, field_from_samples(arrays["map_y"], arrays["map_V"]), psi_range=psi_r, y_range=y_r,
                 curves=curves, component=component, ylabel="phi", n=(13, 13))
    ax_m.set_title(r"motility map $\mathbf{V}=C\,\mathbf{e}_\phi$ (arrows), $\Omega$ shaded", loc="left")
    panel_label(ax_m, "(b)")
    # (d)
    ax_p = fig.add_subplot(gs[0, 2])
    for d, col, lab, n in zip(data, colors, labels, names):
        text = (rf"{lab}: $\Delta\mathbf{{Q}}$ = {_fmt_vec(d.dQ)}" + "\n"
                + rf"first order $\epsilon\int_\Omega\mathbf{{V}}$ = {_fmt_vec(arrays[n + '_dQ_first'])}")
        plot_trajectory(ax_p, d, cycles=opts.cycles_path, color=col, label=text)
    ax_p.set_title(rf"$\mathbf{{Q}}(t)$ over {opts.cycles_path} periods (dots: period starts)", loc="left")
    ax_p.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=style.font_size - 1.5, framealpha=0.9)
    ax_p.axhline(0.0, color="0.8", lw=0.6, zorder=0)
    panel_label(ax_p, "(d)")
    # (c)
    ax_s = fig.add_subplot(gs[1, :])
    plot_snapshots(ax_s, data[0], n=opts.snapshots, frame="cargo")
    ax_s.set_title(f"snapshots over one period ({labels[0]}), frame translating with the cargo centre; "
                   "dotted: straight tail axis", loc="left", fontsize=style.font_size)
    panel_label(ax_s, "(c)", y=0.98)
    fig.suptitle(f"{title} — {_title(arrays)}", fontsize=style.title_size + 1)
    return fig


def plot_fig2(opts: ExternalFigureOptions) -> Path:
    """Draw fig2.png from fig2.npz."""
    arrays, _ = load_arrays(opts.out / "fig2.npz")
    amp = float(np.max(np.abs(arrays["sine_angle"])))
    with style_context():
        amp_s = "" if amp == 1.0 else f"{amp:g}\\,"
        fig = _gait_figure(arrays, ("sine",), (rf"$\phi={amp_s}\sin 2\pi t$",), "Fig. 2: sinusoidal actuation",
                           opts)
        return savefig(fig, opts.out / "fig2.png")


def plot_fig3(opts: ExternalFigureOptions) -> Path:
    """Draw fig3.png from fig3.npz."""
    arrays, _ = load_arrays(opts.out / "fig3.npz")
    m = float(arrays["modulation"])
    with style_context():
        fig = _gait_figure(arrays, ("vm", "mirror"),
                           (rf"$\phi_m$ (m={m:g})", r"$-\phi_m$ (mirror)"),
                           r"Fig. 3: velocity-modulated $\phi_m=\sin(2\pi t+m\cos 2\pi t)$", opts,
                           component="e2")
        return savefig(fig, opts.out / "fig3.png")


def plot_fig4(opts: ExternalFigureOptions) -> Path:
    """Draw fig4.png from fig4.npz."""
    arrays, _ = load_arrays(opts.out / "fig4.npz")
    style = DEFAULT_STYLE
    A, num, first = arrays["A"], arrays["dQ_num"][:, 0], arrays["dQx_first"]
    with style_context():
        fig = new_figure(13.0, 5.6)
        gs = fig.add_gridspec(1, 2, width_ratios=[1.45, 1.0])
        ax = fig.add_subplot(gs[0, 0])
        ax.axhline(0.0, color="0.6", lw=0.7)
        ax.plot(A, num, color=style.colors[0], lw=1.8, label="numerical (periodic orbit)")
        ax.plot(A, first, ":", color="k", lw=1.8, label=r"first order $\epsilon C(2\pi)^2 A J_1(A)$")
        for i, z in enumerate(arrays["switch_first"]):
            ax.axvline(z, color="0.55", ls=":", lw=0.9, label=r"zeros of $J_1$" if i == 0 else None)
        ax.plot(arrays["switch_num"], np.zeros_like(arrays["switch_num"]), "o", ms=6, mfc="white",
                mec=style.colors[1], mew=1.6, zorder=5, label="numerical switches", clip_on=False)
        inset_colors = {"am": style.colors[3], "ap": style.colors[4]}
        for name, lab in (("am", r"$A^-$"), ("ap", r"$A^+$")):
            a = float(np.max(np.abs(arrays[name + "_angle"])))
            dq = float(arrays[name + "_dQ"][0])
            ax.plot([a], [dq], "s", color=inset_colors[name], ms=6, zorder=6)
            ax.annotate(lab, (a, dq), xytext=(6, -12 if dq < 0 else 6), textcoords="offset points",
                        color=inset_colors[name], fontweight="bold")
        ax.set_xlim(0.0, A[-1])
        ax.set_xlabel(r"amplitude $A$ of $\phi=A\sin 2\pi t$ (rad)")
        ax.set_ylabel(r"$\Delta\mathbf{Q}\cdot\mathbf{e}_1$ per period ($L$)")
        lim = 1.25 * float(max(np.max(np.abs(num)), np.max(np.abs(first))))
        ax.set_ylim(-lim, lim)
        ax.legend(loc="lower left", framealpha=0.95, fontsize=style.font_size - 1.5)
        sw = ", ".join(f"{s:.3f}" for s in arrays["switch_num"])
        zs = ", ".join(f"{z:.3f}" for z in arrays["switch_first"])
        ax.set_title(f"direction switches: numerical {sw}; $J_1$ zeros {zs}", loc="left",
                     fontsize=style.font_size)
        panel_label(ax, "(a)")
        # insets: Q paths for A- and A+
        for k, (name, lab) in enumerate((("am", "A^-"), ("ap", "A^+"))):
            d = OrbitData.from_arrays(arrays, name + "_")
            a = float(np.max(np.abs(d.angle)))
            ins = ax.inset_axes([0.07, 0.64, 0.22, 0.3] if k == 0 else [0.36, 0.07, 0.22, 0.3])
            art = plot_trajectory(ins, d, cycles=opts.cycles_inset, color=inset_colors[name], show_starts=True,
                                  lw=0.9)
            st = art.cycle_starts
            ins.annotate("", xy=st[-1], xytext=st[0], arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.2})
            ins.set_title(rf"${lab}={a:g}$: $\Delta\mathbf{{Q}}\cdot\mathbf{{e}}_1={d.dQ[0]:+.3f}$",
                          fontsize=style.font_size - 1.5, pad=2)
            ins.set_xlabel("")
            ins.set_ylabel("")
            ins.tick_params(labelsize=style.font_size - 3, length=2)
        # (b)
        axm = fig.add_subplot(gs[0, 1])
        curves = []
        for name, lab in (("am", "A^-"), ("ap", "A^+")):
            d = OrbitData.from_arrays(arrays, name + "_")
            curves.append(OmegaCurve(*d.curve(), label=rf"$\Omega({lab}={float(np.max(np.abs(d.angle))):g})$",
                                     color=inset_colors[name]))
        psi_r, y_r = map_window([(c.psi, c.y) for c in curves], pad=0.12, y_min=2.0)
        y_r = (-(A[-1] * 0.5 + 0.5), A[-1] * 0.5 + 0.5) if y_r[1] < A[-1] * 0.5 else y_r
        motility_map(axm, field_from_samples(arrays["map_y"], arrays["map_V"]), psi_range=psi_r, y_range=y_r,
                     curves=curves, component="e1", ylabel="phi", n=(13, 15))
        axm.set_title(r"motility map, $\mathbf{V}\cdot\mathbf{e}_1=C\cos\phi$ changes sign at $\phi=\pm\pi/2,\dots$",
                      loc="left", fontsize=style.font_size)
        panel_label(axm, "(b)")
        fig.suptitle(f"Fig. 4: sinusoids of growing amplitude — {_title(arrays)}", fontsize=style.title_size + 1)
        return savefig(fig, opts.out / "fig4.png")


COMPUTE = {"fig2": compute_fig2, "fig3": compute_fig3, "fig4": compute_fig4}
PLOT = {"fig2": plot_fig2, "fig3": plot_fig3, "fig4": plot_fig4}


def summary(opts: ExternalFigureOptions) -> str:
    """Short human summary from the stored results."""
    lines = []
    f2 = opts.out / "fig2.npz"
    if f2.exists():
        a, _ = load_arrays(f2)
        lines.append(f"Fig. 2 sinusoid A={float(np.max(a['sine_angle'])):g}: dQ numerical {_fmt_vec(a['sine_dQ'])}, "
                     f"first order {_fmt_vec(a['sine_dQ_first'])}")
    f3 = opts.out / "fig3.npz"
    if f3.exists():
        a, _ = load_arrays(f3)
        for n in ("vm", "mirror"):
            lines.append(f"Fig. 3 {n:6s}: dQ numerical {_fmt_vec(a[n + '_dQ'])}, first order "
                         f"{_fmt_vec(a[n + '_dQ_first'])}")
    f4 = opts.out / "fig4.npz"
    if f4.exists():
        a, _ = load_arrays(f4)
        lines.append("Fig. 4 direction switches: numerical " + ", ".join(f"{s:.4f}" for s in a["switch_num"])
                     + " | first order (J1 zeros) " + ", ".join(f"{s:.4f}" for s in a["switch_first"]))
    return "\n".join(lines)


def _add_arguments(ap) -> None:
    d = ExternalFigureOptions()
    ap.add_argument("--nodes", "--modes", dest="nodes", type=int, default=d.nodes, help="tail modes")
    ap.add_argument("--n-time", type=int, default=d.n_time, help="time samples per period (spectral solver)")
    ap.add_argument("--amplitudes", type=int, default=d.n_amplitudes, help="amplitudes in the Fig. 4 sweep")
    ap.add_argument("--modulation", type=float, default=d.modulation, help="velocity modulation m of Fig. 3")


def _options(a) -> ExternalFigureOptions:
    return ExternalFigureOptions(out=a.out, nodes=a.nodes, n_time=a.n_time, n_amplitudes=a.amplitudes,
                                 modulation=a.modulation)


#: The script: one step per figure (compute -> store, plot from the store), the summary on stdout.
SCRIPT = ProblemScript(name="paper_figures_external", description=__doc__.split("\n")[0],
                       steps=tuple(Step(f, COMPUTE[f], PLOT[f]) for f in FIGURES),
                       default_out=ExternalFigureOptions().out, options=_options, add_arguments=_add_arguments,
                       report=summary)


def main(argv: list[str] | None = None) -> int:
    """Compute (unless --plot-only) and draw the selected figures; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    raise SystemExit(main())
