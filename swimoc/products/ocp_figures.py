"""Figures of a stored gait optimisation, drawn from its ``.npz`` / ``.json`` only (Agg figures, no pyplot state).

:func:`plot_result` draws, from ``optimal_gait.npz`` written by
:func:`swimoc.products.ocp_report.save_result`,

``gait.png``
    angle and torque against t, optimal vs the best sinusoid;
``motility.png``
    both domains Omega on the motility map (the rotation map W for a turn objective);
``trajectory.png``
    10-cycle paths of the cargo centre;
``snapshots.png``
    the swimmer over one period.

:func:`plot_mesh_convergence` draws the mesh study stored by
:func:`swimoc.products.ocp_report.mesh_convergence`.
"""

from __future__ import annotations

from pathlib import Path

from swimoc.products.store import load_arrays, read_json

__all__ = ["plot_result", "plot_mesh_convergence"]


def _labels(meta: dict) -> tuple[str, str]:
    r = meta["result"]
    fam = (r.get("baseline") or {}).get("family", "sine")
    return (f"optimal ({r['start_used']})", f"best {fam}")


def _gait_figure(out: Path, opt, sine, prob: dict, angle: str, labels: tuple[str, str], style) -> Path:
    from swimoc.plotting import new_figure, savefig

    lab_o, lab_s = labels
    c_o, c_s = style.colors[0], style.colors[1]
    fig = new_figure(8.0, 5.6)
    ax_a, ax_t = fig.subplots(2, 1, sharex=True)
    ax_a.plot(opt.t, opt.angle, color=c_o, label=lab_o)
    ax_t.plot(opt.t, opt.torque, color=c_o, label=lab_o)
    if sine is not None:
        ax_a.plot(sine.t, sine.angle, color=c_s, ls="--", label=lab_s)
        ax_t.plot(sine.t, sine.torque, color=c_s, ls="--", label=lab_s)
    for s in (1, -1):
        ax_t.axhline(s * prob["tau_max"], color="0.5", lw=0.8, ls=":")
    ax_a.set_ylabel(rf"$\{angle}$ (rad)")
    ax_t.set_ylabel(r"$\tilde\tau$")
    ax_t.set_xlabel(r"$t$ (periods)")
    ax_a.legend(loc="upper right", fontsize=style.font_size - 1)
    ax_a.set_title(f"{prob['swimmer']} swimmer, objective {prob['objective']}: rho={prob['params']['rho']:g}, "
                   f"eps={prob['params']['eps']:g}, |tau~| <= {prob['tau_max']:.4g}", loc="left",
                   fontsize=style.font_size)
    return savefig(fig, out / "gait.png")


def _map_figure(out: Path, arrays: dict, opt, sine, prob: dict, angle: str, labels: tuple[str, str], style) -> Path:
    from swimoc.plotting import field_from_samples, motility_map, new_figure, savefig
    from swimoc.plotting.layout import map_window

    lab_o, lab_s = labels
    fig = new_figure(7.0, 5.6)
    ax = fig.add_subplot(1, 1, 1)
    curves = [(*opt.curve(), lab_o)] + ([(*sine.curve(), lab_s)] if sine is not None else [])
    psi_r, y_r = map_window([c[:2] for c in curves], pad=0.2)
    edge = float(abs(arrays["map_y"]).max()) - 0.05  # stay inside the sampled field (internal: |alpha| < pi/2)
    y_r = (max(y_r[0], -edge), min(y_r[1], edge))
    if prob["objective"] == "turn" and "map_W" in arrays:
        motility_map(ax, field_from_samples(arrays["map_y"], arrays["map_W"]), psi_range=psi_r, y_range=y_r,
                     curves=curves, ylabel=angle, field_label=rf"$W(\{angle})$")
        ax.set_title(r"rotation map $W$: $\Delta\phi=\epsilon\int_\Omega W$ + O($\epsilon^2$)", loc="left")
    else:
        comp = "e2" if prob["objective"] == "lateral" else "e1"
        motility_map(ax, field_from_samples(arrays["map_y"], arrays["map_V"]), psi_range=psi_r, y_range=y_r,
                     curves=curves, ylabel=angle, component=comp, n=(13, 13))
        ax.set_title(rf"motility map $\mathbf{{V}}$ (colour: $\mathbf{{V}}\cdot\mathbf{{{comp}}}$), "
                     r"$\Omega$ of the re-simulated gaits", loc="left", fontsize=style.font_size)
    return savefig(fig, out / "motility.png")


def plot_result(out_dir: str | Path) -> list[Path]:
    """Draw the figures of one stored result (from ``optimal_gait.npz`` only).

    Parameters
    ----------
    out_dir : path
        Directory holding ``optimal_gait.npz`` / ``.json``.

    Returns
    -------
    list of Path
        ``gait.png``, ``motility.png``, ``trajectory.png``, ``snapshots.png``.
    """
    from swimoc.plotting import OrbitData, new_figure, plot_snapshots, plot_trajectory, savefig, style_context
    from swimoc.plotting.style import DEFAULT_STYLE
    from swimoc.registry import swimmer

    out = Path(out_dir)
    arrays, meta = load_arrays(out / "optimal_gait.npz")
    prob = meta["result"]["problem"]
    angle = swimmer(prob["swimmer"]).angle
    opt = OrbitData.from_arrays(arrays, "opt_")
    sine = OrbitData.from_arrays(arrays, "sine_") if "sine_t" in arrays else None
    labels = lab_o, lab_s = _labels(meta)
    style = DEFAULT_STYLE
    c_o, c_s = style.colors[0], style.colors[1]
    with style_context():
        paths = [_gait_figure(out, opt, sine, prob, angle, labels, style),
                 _map_figure(out, arrays, opt, sine, prob, angle, labels, style)]
        # ---- 10-cycle trajectories
        fig = new_figure(7.0, 5.6)
        ax = fig.add_subplot(1, 1, 1)
        plot_trajectory(ax, opt, cycles=10, color=c_o,
                        label=f"{lab_o}: dQ=({opt.dQ[0]:+.4f}, {opt.dQ[1]:+.4f}), dphi={opt.dphi:+.2e}")
        if sine is not None:
            plot_trajectory(ax, sine, cycles=10, color=c_s,
                            label=f"{lab_s}: dQ=({sine.dQ[0]:+.4f}, {sine.dQ[1]:+.4f}), dphi={sine.dphi:+.2e}")
        ax.legend(loc="best", fontsize=style.font_size - 2)
        ax.set_title("cargo centre over 10 periods (dots: period starts)", loc="left")
        paths.append(savefig(fig, out / "trajectory.png"))
        # ---- snapshots
        n_rows = 2 if sine is not None else 1
        fig = new_figure(12.0, 2.6 * n_rows)
        axes = fig.subplots(n_rows, 1, squeeze=False)[:, 0]
        plot_snapshots(axes[0], opt, n=8)
        axes[0].set_title(f"{lab_o}: one period", loc="left", fontsize=style.font_size)
        if sine is not None:
            plot_snapshots(axes[1], sine, n=8)
            axes[1].set_title(f"{lab_s}: one period", loc="left", fontsize=style.font_size)
        paths.append(savefig(fig, out / "snapshots.png"))
    return paths


def plot_mesh_convergence(rows: list[dict] | str | Path, path: str | Path) -> Path:
    """Objective and re-simulation against K, one line per ramp setting.

    Parameters
    ----------
    rows : list of dict or path
        The rows of :func:`~swimoc.products.ocp_report.mesh_convergence`, or
        the ``mesh_convergence.json`` that stores them (key ``rows``).
    path : path
        The PNG to write.
    """
    from swimoc.plotting import new_figure, savefig, style_context

    if isinstance(rows, (str, Path)):
        rows = read_json(rows)["rows"]
    with style_context():
        fig = new_figure(7.0, 4.4)
        ax = fig.add_subplot(1, 1, 1)
        for ramp in dict.fromkeys(r["ramp"] for r in rows):
            rr = [r for r in rows if r["ramp"] == ramp and r["success"]]
            lab = "no rate bound" if ramp is None else f"ramp {ramp:g} of the period"
            ax.plot([r["intervals"] for r in rr], [r["objective"] for r in rr], "o-", label=f"optimiser, {lab}")
            ax.plot([r["intervals"] for r in rr], [r["resimulated"] for r in rr], "x:", label=f"re-simulated, {lab}")
        ax.set_xscale("log")
        ax.set_xlabel("collocation intervals K (degree 3)")
        ax.set_ylabel("objective")
        ax.legend(fontsize=7)
        ax.set_title("mesh convergence of the optimum (fixed start)", loc="left")
        return savefig(fig, path)
