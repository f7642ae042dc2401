"""Grid and time-step convergence of the periodic-orbit solvers (external and internal swimmer).

Physics: the tail is discretised by N Legendre-Galerkin modes (spectral in x); the periodic
orbit is found either per harmonic on n_time samples (external swimmer, spectral in t) or by
periodic Radau IIA collocation on K intervals (any swimmer, order 2d-1 = 5); transients are
integrated by fixed-step Radau.  Question: how fast do dQ and dphi converge, and is the default
resolution within the accuracy the issues promise (external: 1e-3 relative for sinusoids up to
A = 6, eps <= 0.4; internal: 2e-3 for eps <= 0.7, |alpha| <= 1.5)?

Run:    python problems/convergence_study.py            (about a minute)
        python problems/convergence_study.py --plot-only (redraw from results/convergence/*.npz)
Output: results/convergence/{external,internal}.npz/.json, convergence.png, table.md.
Expect: errors falling exponentially in N, spectrally in n_time, like K^-5 for collocation,
        and every default-resolution error far below the promised tolerance.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from swimoc import ExternalSwimmer, InternalSwimmer, Params, Sinusoid, periodic_orbit, velocity_modulated
from swimoc.io import load_arrays, save_arrays
from swimoc.plotting import new_figure, savefig
from swimoc.products import ProblemScript, Step
from swimoc.solvers.orbit_collocation import collocation_orbit
from swimoc.solvers.spectral import spectral_orbit

OUT = Path(__file__).resolve().parents[1] / "results" / "convergence"
NODES = (2, 3, 4, 5, 6, 8, 10, 12)
#: reference resolutions: beyond ~16 modes round-off grows (stiffness lam_N ~ N^8)
REF_NODES_EXT, REF_NODES_INT = 14, 12
NTIME = (32, 64, 128, 256, 512)
KS = (8, 16, 32, 64)


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def external_study() -> dict:
    """dQ errors against a fine reference, for sinusoids A in {1, 3, 6} and eps in {0.1, 0.4}."""
    rows = {"A": [], "eps": [], "ref": [], "default": [], "nodes_err": [], "ntime_err": [], "K_err": []}
    for eps in (0.1, 0.4):
        p = Params.paper(0.15, eps)
        for A in (1.0, 3.0, 6.0):
            _log(f"external eps={eps} A={A}")
            g = Sinusoid(A)
            ref = spectral_orbit(ExternalSwimmer(p, "angle", REF_NODES_EXT), g, n_time=4096).dQ
            nrm = np.linalg.norm(ref)
            rows["A"].append(A)
            rows["eps"].append(eps)
            rows["ref"].append(ref)
            rows["default"].append(np.linalg.norm(periodic_orbit(ExternalSwimmer(p, "angle"), g).dQ - ref) / nrm)
            rows["nodes_err"].append([np.linalg.norm(spectral_orbit(ExternalSwimmer(p, "angle", n), g,
                                                                    n_time=4096).dQ - ref) / nrm for n in NODES])
            m = ExternalSwimmer(p, "angle", REF_NODES_EXT)
            rows["ntime_err"].append([np.linalg.norm(spectral_orbit(m, g, n_time=n).dQ - ref) / nrm for n in NTIME])
            m10 = ExternalSwimmer(p, "angle", 10)
            ref10 = spectral_orbit(m10, g, n_time=4096).dQ
            rows["K_err"].append([np.linalg.norm(collocation_orbit(m10, g, intervals=k).dQ - ref10) / nrm
                                  for k in KS])
    return {k: np.array(v) for k, v in rows.items()}


def internal_study() -> dict:
    """dphi and |dQ| errors at eps = 0.7 for offset/amplitude pairs up to |alpha| = 1.5."""
    p = Params.paper(0.2, 0.7)
    gaits = [("sin A=1.0", Sinusoid(1.0)), ("0.3+1.2 sin", Sinusoid(1.2, offset=0.3)),
             ("vm A=1.5", velocity_modulated(1.4, 0.5)), ("-0.5+1.0 sin", Sinusoid(1.0, offset=-0.5))]
    rows = {"label": [], "ref_dphi": [], "ref_dQ": [], "default_dphi": [], "default_dQ": [],
            "nodes_err": [], "K_err": []}
    fine = InternalSwimmer(p, "angle", REF_NODES_INT)
    for label, g in gaits:
        _log(f"internal {label}")
        ref = collocation_orbit(fine, g, intervals=128)
        scale_phi = max(abs(ref.dphi), 1e-3 * np.linalg.norm(ref.dQ))
        d = periodic_orbit(InternalSwimmer(p, "angle"), g)
        rows["label"].append(label)
        rows["ref_dphi"].append(ref.dphi)
        rows["ref_dQ"].append(ref.dQ)
        rows["default_dphi"].append(abs(d.dphi - ref.dphi) / scale_phi)
        rows["default_dQ"].append(abs(np.linalg.norm(d.dQ) - np.linalg.norm(ref.dQ)) / np.linalg.norm(ref.dQ))
        rows["nodes_err"].append([np.linalg.norm(collocation_orbit(InternalSwimmer(p, "angle", n), g,
                                                                   intervals=128).dQ - ref.dQ)
                                  / np.linalg.norm(ref.dQ) for n in NODES[:-1]])
        ref8 = collocation_orbit(InternalSwimmer(p, "angle", 8), g, intervals=128)
        m8 = InternalSwimmer(p, "angle", 8)
        rows["K_err"].append([np.linalg.norm(collocation_orbit(m8, g, intervals=k).dQ - ref8.dQ)
                              / np.linalg.norm(ref8.dQ) for k in KS])
    return {k: np.array(v) for k, v in rows.items()}


def plot(out: Path) -> None:
    """Draw convergence.png and table.md from the stored studies."""
    import matplotlib

    matplotlib.use("Agg")
    ext, _ = load_arrays(out / "external")
    inn, _ = load_arrays(out / "internal")
    fig = new_figure(17.0, 4.0)
    axes = fig.subplots(1, 4)
    floor = 1e-16
    for i in range(len(ext["A"])):
        lab = f"A={ext['A'][i]:g}, eps={ext['eps'][i]:g}"
        axes[0].semilogy(NODES, np.maximum(ext["nodes_err"][i], floor), "o-", label=lab)
        axes[1].semilogy(NTIME, np.maximum(ext["ntime_err"][i], floor), "o-", label=lab)
        axes[2].loglog(KS, np.maximum(ext["K_err"][i], floor), "o-", label=lab)
    ks = np.array(KS, dtype=float)
    axes[2].loglog(ks, 0.5 * ext["K_err"][:, 0].max() * (ks / ks[0]) ** -5, "k--", label="K^-5")
    for i, lab in enumerate(inn["label"]):
        axes[0].semilogy(NODES[:-1], np.maximum(inn["nodes_err"][i], floor), "s--", label=f"internal {lab}")
        axes[3].loglog(KS, np.maximum(inn["K_err"][i], floor), "s-", label=f"internal {lab}")
    axes[3].loglog(ks, 0.5 * inn["K_err"][:, 0].max() * (ks / ks[0]) ** -5, "k--", label="K^-5")
    titles = ["tail modes N (external n_time=4096; internal K=128)", "external: time samples (spectral)",
              "external: collocation intervals K (d=3)", "internal: collocation intervals K (d=3)"]
    xl = ["N", "n_time", "K", "K"]
    for ax, t, x in zip(axes, titles, xl):
        ax.set_title(t, fontsize=10)
        ax.set_xlabel(x)
        ax.set_ylabel("relative error of dQ")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    savefig(fig, out / "convergence.png")
    lines = ["# Convergence of the periodic-orbit solvers", "",
             "Relative errors against a fine reference (external: N=14, n_time=4096; internal: N=12, K=128).",
             "", "## External swimmer, default resolution (N=10, spectral n_time=256)", "",
             "| A | eps | dQ.e1 (reference) | default error | N=4 error | N=6 error | n_time=64 error |",
             "|---|---|---|---|---|---|---|"]
    for i in range(len(ext["A"])):
        lines.append(f"| {ext['A'][i]:g} | {ext['eps'][i]:g} | {ext['ref'][i][0]:.6e} | {ext['default'][i]:.1e} | "
                     f"{ext['nodes_err'][i][NODES.index(4)]:.1e} | {ext['nodes_err'][i][NODES.index(6)]:.1e} | "
                     f"{ext['ntime_err'][i][NTIME.index(64)]:.1e} |")
    lines += ["", "## Internal swimmer (rho=0.2, eps=0.7), default resolution (N=8, K=32, Radau d=3)", "",
              "| gait | dphi (reference) | |dQ| (reference) | dphi error | |dQ| error |", "|---|---|---|---|---|"]
    for i, lab in enumerate(inn["label"]):
        lines.append(f"| {lab} | {inn['ref_dphi'][i]:.6e} | {np.linalg.norm(inn['ref_dQ'][i]):.6e} | "
                     f"{inn['default_dphi'][i]:.1e} | {inn['default_dQ'][i]:.1e} |")
    lines += ["", "dphi errors are relative to max(|dphi|, 1e-3 |dQ|) (symmetric gaits have dphi = 0).",
              "", "![convergence](convergence.png)", ""]
    (out / "table.md").write_text("\n".join(lines))


def compute(args) -> list[Path]:
    """Both studies, stored as ``external.npz`` / ``internal.npz`` (+ JSON side-cars)."""
    meta = {"nodes": NODES, "n_time": NTIME, "intervals": KS}
    return [save_arrays(args.out / "external", external_study(), {"study": "external", "rho": 0.15, **meta}),
            save_arrays(args.out / "internal", internal_study(), {"study": "internal", "rho": 0.2, "eps": 0.7,
                                                                 **meta})]


#: The script: the studies (stored), then the figure and table (from the store).
SCRIPT = ProblemScript(name="convergence_study", description="convergence study of the periodic-orbit solvers",
                       steps=(Step("convergence", compute, lambda a: plot(a.out)),), default_out=OUT,
                       report=lambda a: (a.out / "table.md").read_text() if (a.out / "table.md").exists() else "")


def main(argv=None) -> int:
    """Compute (unless --plot-only), store and plot the convergence studies; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
