"""Storage, figures and the summary table of gait optimisations.

:func:`save_result` writes, under an output directory,

``optimal_gait.npz`` / ``.json``
    the optimal torque on its mesh (``knots``, ``tau_knots``, ``rates``), every
    state and output on the collocation grid (``grid_*``), and the re-simulated
    optimum and the best sinusoid as :class:`swimoc.plotting.OrbitData` arrays
    (prefixes ``opt_`` and ``sine_``), plus the motility field samples; the
    JSON carries the full :meth:`OCPResult.to_dict` and provenance;
``summary.json``
    :meth:`OCPResult.to_dict` (the same numbers, without arrays).

:func:`plot_result` redraws the figures from the ``.npz`` alone
(``gait.png``: angle and torque against t, optimal vs best sine;
``motility.png``: both domains Omega on the motility map;
``trajectory.png``: 10-cycle paths; ``snapshots.png``: the swimmer over one
period).  :func:`write_table` collects ``summary.json`` files into the
Markdown table ``results/ocp_table.md``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

import numpy as np

from swimoc.io import load_arrays, provenance, save_arrays, write_json

__all__ = ["save_result", "plot_result", "write_table", "table_row", "run_problem", "TABLE_COLUMNS", "PROBLEM_NAMES"]

MAP_SAMPLES = 601


def _map_arrays(problem) -> dict[str, np.ndarray]:
    p = problem.params
    if problem.swimmer == "external":
        from swimoc.theory.external import velocity_field

        y = np.linspace(-4.0, 4.0, MAP_SAMPLES)
        return {"map_y": y, "map_V": velocity_field(p, y)}
    from swimoc.theory.internal import InternalTheory

    th = InternalTheory(p)
    y = np.linspace(-1.55, 1.55, MAP_SAMPLES)
    return {"map_y": y, "map_V": th.V(y), "map_W": th.W(y)}


def _decimated(data, max_samples: int = 600):
    """An :class:`OrbitData` with at most about ``max_samples`` time samples (keeps t = 0 and t = 1)."""
    from dataclasses import replace

    n = data.t.size
    step = next(k for k in range(max(1, (n - 1) // max_samples), 0, -1) if (n - 1) % k == 0)
    if step == 1:
        return data
    sl = slice(None, None, step)
    return replace(data, t=data.t[sl], angle=data.angle[sl], angle_dot=data.angle_dot[sl], phi=data.phi[sl],
                   Q=data.Q[:, sl], tail_y=data.tail_y[:, sl], torque=data.torque[sl])


def save_result(res, out_dir: str | Path, name: str) -> dict[str, Path]:
    """Write ``optimal_gait.npz/.json`` and ``summary.json`` for a successful result."""
    from swimoc.plotting import OrbitData

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = res.to_dict()
    summary["name"] = name
    summary["provenance"] = provenance()
    paths = {"summary": write_json(out / "summary.json", summary)}
    if not res.success:
        return paths
    arrays: dict[str, np.ndarray] = {"knots": res.knots, "tau_knots": res.tau_knots, "rates": res.rates,
                                     "grid_t": res.t}
    for k, v in res.samples.items():
        arrays["grid_" + k] = np.asarray(v)
    orbit = res.resimulated.get("orbit")
    if orbit is not None:
        arrays.update(_decimated(OrbitData.from_orbit(orbit)).to_arrays("opt_"))
    if res.baseline is not None and res.baseline.orbit is not None:
        arrays.update(_decimated(OrbitData.from_orbit(res.baseline.orbit)).to_arrays("sine_"))
    arrays.update(_map_arrays(res.problem))
    meta = {"name": name, "description": f"{res.problem.swimmer} swimmer, objective {res.problem.objective}",
            "result": summary}
    paths["gait"] = save_arrays(out / "optimal_gait.npz", arrays, meta)
    return paths


def _labels(meta: dict) -> tuple[str, str]:
    r = meta["result"]
    fam = (r.get("baseline") or {}).get("family", "sine")
    return (f"optimal ({r['start_used']})", f"best {fam}")


def plot_result(out_dir: str | Path) -> list[Path]:
    """Draw the figures of one stored result (from ``optimal_gait.npz`` only)."""
    from swimoc.plotting import (OrbitData, field_from_samples, motility_map, new_figure, plot_snapshots,
                                 plot_trajectory, savefig, style_context)
    from swimoc.plotting.layout import map_window
    from swimoc.plotting.style import DEFAULT_STYLE

    out = Path(out_dir)
    arrays, meta = load_arrays(out / "optimal_gait.npz")
    r = meta["result"]
    prob = r["problem"]
    internal = prob["swimmer"] == "internal"
    ang = "alpha" if internal else "phi"
    opt = OrbitData.from_arrays(arrays, "opt_")
    sine = OrbitData.from_arrays(arrays, "sine_") if "sine_t" in arrays else None
    lab_o, lab_s = _labels(meta)
    style = DEFAULT_STYLE
    c_o, c_s = style.colors[0], style.colors[1]
    title = (f"{prob['swimmer']} swimmer, objective {prob['objective']}: rho={prob['params']['rho']:g}, "
             f"eps={prob['params']['eps']:g}, |tau~| <= {prob['tau_max']:.4g}")
    paths = []
    with style_context():
        # ---- angle and torque against t
        fig = new_figure(8.0, 5.6)
        ax_a, ax_t = fig.subplots(2, 1, sharex=True)
        ax_a.plot(opt.t, opt.angle, color=c_o, label=lab_o)
        ax_t.plot(opt.t, opt.torque, color=c_o, label=lab_o)
        if sine is not None:
            ax_a.plot(sine.t, sine.angle, color=c_s, ls="--", label=lab_s)
            ax_t.plot(sine.t, sine.torque, color=c_s, ls="--", label=lab_s)
        for s in (1, -1):
            ax_t.axhline(s * prob["tau_max"], color="0.5", lw=0.8, ls=":")
        ax_a.set_ylabel(rf"$\{ang}$ (rad)")
        ax_t.set_ylabel(r"$\tilde\tau$")
        ax_t.set_xlabel(r"$t$ (periods)")
        ax_a.legend(loc="upper right", fontsize=style.font_size - 1)
        ax_a.set_title(title, loc="left", fontsize=style.font_size)
        paths.append(savefig(fig, out / "gait.png"))
        # ---- motility map with both domains
        fig = new_figure(7.0, 5.6)
        ax = fig.add_subplot(1, 1, 1)
        curves = [(*opt.curve(), lab_o)] + ([(*sine.curve(), lab_s)] if sine is not None else [])
        psi_r, y_r = map_window([c[:2] for c in curves], pad=0.2)
        if internal:
            y_r = (max(y_r[0], -1.5), min(y_r[1], 1.5))
        if internal and prob["objective"] == "turn":
            motility_map(ax, field_from_samples(arrays["map_y"], arrays["map_W"]), psi_range=psi_r, y_range=y_r,
                         curves=curves, ylabel="alpha", field_label=r"$W(\alpha)$")
            ax.set_title(r"rotation map $W$: $\Delta\phi=\epsilon\int_\Omega W$ + O($\epsilon^2$)", loc="left")
        else:
            comp = "e2" if prob["objective"] == "lateral" else "e1"
            motility_map(ax, field_from_samples(arrays["map_y"], arrays["map_V"]), psi_range=psi_r, y_range=y_r,
                         curves=curves, ylabel=ang, component=comp, n=(13, 13))
            ax.set_title(rf"motility map $\mathbf{{V}}$ (colour: $\mathbf{{V}}\cdot\mathbf{{{comp}}}$), "
                         r"$\Omega$ of the re-simulated gaits", loc="left", fontsize=style.font_size)
        paths.append(savefig(fig, out / "motility.png"))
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


#: Columns of :func:`write_table`.
TABLE_COLUMNS = ("problem", "objective", "optimal", "best sine", "ratio", "tau_max", "eps", "rho", "mesh",
                 "IPOPT it", "wall s", "NLP vars/cons", "resim err", "first-order ratio", "start", "stable",
                 "problem solved")


def _g(v, fmt: str = ".4g") -> str:
    return "–" if v is None else format(v, fmt)


def table_row(summary: dict) -> list[str]:
    """One Markdown table row from a ``summary.json`` dict."""
    prob = summary["problem"]
    m = summary["method"]
    base = summary.get("baseline") or {}
    rs = summary.get("resimulated") or {}
    size = summary.get("nlp_size") or {}
    K = (summary.get("nlp_size") or {}).get("intervals", m.get("intervals"))
    kind = "phases" if m.get("kind") == "phase_collocation" else "rate-limited"
    mesh = f"{kind} K={K} d={m['degree']} {m.get('scheme', 'radau')}, N={prob['nodes']}"
    return [summary.get("name", f"{prob['swimmer']}_{prob['objective']}"), prob["objective"],
            _g(summary.get("objective_value")), _g(base.get("objective")), _g(summary.get("ratio_vs_baseline"), ".3f"),
            _g(prob["tau_max"]), _g(prob["params"]["eps"], "g"), _g(prob["params"]["rho"], "g"), mesh,
            str(summary.get("iterations", "–")), _g(summary.get("wall_s"), ".1f"),
            f"{size.get('variables', '–')}/{size.get('constraints', '–')}",
            _g(rs.get("objective_error"), ".2e"), _g(summary.get("first_order_ratio"), ".3f"),
            summary.get("start_used", ""), str(summary.get("stable", "–")), _solved(prob)]


def _solved(prob: dict) -> str:
    tr = prob.get("torque_rate")
    if not tr or tr.get("ramp") is None and not tr.get("penalty"):
        return "physical: |tau~| <= bound only"
    return f"rate limit: full swing >= {tr['ramp']:g} of the period (actuator)"


def write_table(results_dir: str | Path, names: Iterable[str], path: str | Path | None = None) -> Path:
    """Write the Markdown table of the optimisations ``names`` found under ``results_dir``."""
    root = Path(results_dir)
    rows = []
    notes = []
    for n in names:
        f = root / n / "summary.json"
        if not f.exists():
            continue
        s = json.loads(f.read_text())
        s.setdefault("name", n)
        rows.append(table_row(s))
        if s.get("warnings"):
            notes.append(f"* `{n}`: " + "; ".join(s["warnings"]))
        if not s.get("success"):
            notes.append(f"* `{n}`: FAILED ({s.get('return_status')}): {s.get('message')}")
    lines = ["# Optimal gaits vs the best sinusoid", "",
             "Generated by `problems/*.py` (swimoc.ocp.report.write_table) from `results/<name>/summary.json`.", "",
             "* *optimal*, *best sine*: the objective per period (thrust, lateral: displacement in tail "
             "lengths; turn: rad; efficiency: thrust / actuation work, units 1/(xi_perp omega L^2)).",
             "* *best sine*: best sinusoidal ANGLE gait whose actual peak torque is <= tau_max (lateral: best "
             "velocity-modulated sinusoid with the same mean; internal: offset sinusoid), same tail modes "
             "(see `swimoc/ocp/baseline.py`). *ratio* = optimal / best sine.",
             "* *resim err*: relative objective error of the optimiser against the periodic orbit of the optimal "
             "torque at finer resolution (external: spectral, N+8 modes, 4096 samples; internal: collocation, "
             "N+4 modes, 2K intervals, degree d+1).",
             "* *first-order ratio*: first-order prediction / re-simulated objective (external: on "
             "phi0 = phi_in + T0^-1 int tau~; internal: on alpha0 from the leading-order joint torque).",
             "* *problem solved*: `physical` = `|tau~| <= tau_max` and nothing else, by the switching-time "
             "transcription (`PhaseCollocation`, re-simulated by the spectral orbit of the exact piecewise-constant "
             "torque with 4 more modes; convergence table in `summary.json`); `rate limit` = an actuator torque-rate "
             "limit stated as part of the problem (`TorqueRate(ramp=0.05)`: a full swing takes 5 % of the period), "
             "not the physical optimum.  *stable*: Floquet stability of the optimum under its open-loop torque.", "",
             "| " + " | ".join(TABLE_COLUMNS) + " |", "|" + "---|" * len(TABLE_COLUMNS)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    if notes:
        lines += ["", "Notes:", ""] + notes
    out = Path(path) if path is not None else root / "ocp_table.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return out


#: The optimisation problems with a script in ``problems/`` (and a row in ``results/ocp_table.md``).
PROBLEM_NAMES = ("external_thrust", "external_lateral", "external_efficiency", "internal_turn", "internal_thrust")


def run_problem(name: str, problem, method, results_root: str | Path, start: str = "auto",
                verbose: bool = True, figures: bool = True):
    """Solve, store (``results_root/name/``), draw and update ``results_root/ocp_table.md``.

    Returns the :class:`~swimoc.ocp.result.OCPResult`.
    """
    import sys

    root = Path(results_root)
    res = problem.solve(method, start=start, verbose=verbose)
    save_result(res, root / name, name)
    if res.success and figures:
        plot_result(root / name)
    write_table(root, PROBLEM_NAMES)
    if verbose:
        print(f"[{name}] {res.return_status}: objective {res.objective_value:.6g}, ratio vs best sine "
              f"{res.ratio_vs_baseline:.4f}, wall {res.wall_s:.1f} s", file=sys.stderr)
    return res


def script_main(name: str, build, description: str, argv=None, extra=None,
                results_root: str | Path | None = None) -> int:
    """Command line shared by the ``problems/*.py`` optimisation scripts.

    Parameters
    ----------
    name : str
        Result name (``results/<name>/``).
    build : callable
        ``build(nodes) -> GaitOCP``.
    description : str
        ``--help`` text.
    extra : callable, optional
        ``extra(result, out_dir, args)`` run after a successful solve (studies).
    results_root : path, optional
        Default of ``--results`` (the scripts pass ``<project>/results``).

    Returns the exit status: 0 on success, 1 on a failed solve.
    """
    import argparse
    import sys

    from swimoc.ocp.options import DirectCollocation
    from swimoc.ocp.problem import DEFAULT_NODES

    root = Path(results_root) if results_root is not None else Path.cwd() / "results"
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--results", type=Path, default=root, help="results root (default <project>/results)")
    ap.add_argument("--ramp", type=float, default=None,
                    help="actuator torque-rate limit (then DirectCollocation); default: the physical problem")
    ap.add_argument("--intervals", type=int, default=40, help="with --ramp: collocation intervals (default 40)")
    ap.add_argument("--degree", type=int, default=3, help="collocation degree (default 3)")
    ap.add_argument("--nodes", type=int, default=DEFAULT_NODES, help=f"tail modes (default {DEFAULT_NODES})")
    ap.add_argument("--start", default="auto", help="start (default auto: multi-start)")
    ap.add_argument("--plot-only", action="store_true", help="redraw the figures from the stored .npz")
    ap.add_argument("--no-study", action="store_true", help="skip the extra study (mesh convergence etc.)")
    args = ap.parse_args(argv)
    out = args.results / name
    if args.plot_only:
        for p in plot_result(out):
            print(p)
        write_table(args.results, PROBLEM_NAMES)
        return 0
    problem = build(args.nodes)
    if args.ramp is not None or problem.torque_rate is not None:
        from dataclasses import replace as _replace

        from swimoc.ocp.options import TorqueRate

        if args.ramp is not None:
            problem = _replace(problem, torque_rate=TorqueRate(ramp=args.ramp))
        method = DirectCollocation(intervals=args.intervals, degree=args.degree)
    else:
        method = None  # the default: the physical problem (internal swimmer: the stated rate limit)
    res = run_problem(name, problem, method, args.results, start=args.start)
    d = res.to_dict()
    if not res.success:
        print(f"{name}: FAILED: {res.return_status}: {res.message}", file=sys.stderr)
        return 1
    if extra is not None and not args.no_study:
        extra(res, out, args)
        write_table(args.results, PROBLEM_NAMES)
    rs, fo = d["resimulated"], d["first_order"]
    print(f"{name}: objective {res.objective_value:.6g} (best sinusoid {res.baseline.objective:.6g}, "
          f"ratio {res.ratio_vs_baseline:.4f})")
    print(f"  dQ = ({res.dQ[0]:+.6e}, {res.dQ[1]:+.6e}), dphi = {res.dphi:+.6e}, peak |tau~| = {res.torque_max:.6g}")
    print(f"  re-simulated objective {rs.get('objective'):.6g} (relative error {rs.get('objective_error'):.2e}); "
          f"first order {fo.get('objective'):.6g} (ratio {d.get('first_order_ratio'):.4f})")
    print(f"  start {res.start_used}, {res.iterations} IPOPT iterations, {res.wall_s:.1f} s; results in {out}")
    for w in res.warnings:
        print(f"  WARNING: {w}")
    return 0


def mesh_convergence(problem, intervals=(20, 30, 40, 60, 80, 120), degree: int = 3, start: str = "square2",
                     ramps=(None,), verbose: bool = True) -> list[dict]:
    """Objective of the optimum against the number of intervals, from one fixed start.

    ``ramps`` lists torque-rate settings to compare (``None`` keeps the
    problem's; ``'off'`` removes the rate bound: the chattering, mesh-dependent
    unregularised problem).  Returns one row per (ramp, K): objective,
    re-simulated objective and error, IPOPT iterations, wall time, status.
    """
    import sys
    from dataclasses import replace

    from swimoc.ocp.options import DirectCollocation, TorqueRate

    rows = []
    for ramp in ramps:
        pr = problem if ramp is None else replace(problem, torque_rate=TorqueRate(ramp=None if ramp == "off"
                                                                                    else float(ramp)))
        for K in intervals:
            res = pr.solve(DirectCollocation(intervals=int(K), degree=degree), start=start, refine=False)
            row = {"ramp": pr.torque_rate.ramp, "intervals": int(K), "degree": degree, "success": res.success,
                   "return_status": res.return_status, "objective": res.objective_value,
                   "resimulated": res.resimulated.get("objective"),
                   "resim_error": res.resimulated.get("objective_error"), "iterations": res.iterations,
                   "wall_s": res.wall_s}
            rows.append(row)
            if verbose:
                print(f"[mesh] ramp={pr.torque_rate.ramp} K={K}: {res.return_status} objective "
                      f"{res.objective_value:.6g} resim {row['resimulated']} ({res.iterations} it, "
                      f"{res.wall_s:.1f} s)", file=sys.stderr)
    return rows


def plot_mesh_convergence(rows: list[dict], path: str | Path) -> Path:
    """Objective and re-simulation against K, one line per ramp setting."""
    from swimoc.plotting import new_figure, savefig, style_context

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
