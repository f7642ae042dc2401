"""Tables and motility maps of the internal swimmer's first-order fields W(alpha) and V(alpha).

Physics: for the internally actuated swimmer (paper, Section 4) the rotation and the displacement
per cycle are, at first order in eps, area integrals over the domain Omega bounded by the curve
(alphadot(t), alpha(t)):  dphi = eps int_Omega W dpsi dalpha,  Delta_0 Q = eps int_Omega V dpsi dalpha.
The paper does not print W or V; swimoc derives them (swimoc.theory.internal).
Question: what do W and V look like, and how do Omega of a sinusoid and of a velocity-modulated gait
sit on them?

Run:    python problems/internal_theory_tables.py [--rho 0.2] [--eps 0.7] [--plot-only] [--out DIR]
Output: results/internal_theory/fields.csv (alpha, W, V.e1, V.e2, U0x, U0y, varphi0, Phi0),
        fields.npz/.json, motility_maps.png.
Expect: W odd in alpha and negative for alpha > 0; V.e1 < 0 everywhere (head-first); V.e2 odd.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swimoc import InternalSwimmer, Params, Sinusoid, periodic_orbit, velocity_modulated
from swimoc.products import ProblemScript, Step, load_arrays, save_arrays
from swimoc.theory.internal import InternalTheory

OUT = Path(__file__).resolve().parents[1] / "results" / "internal_theory"


@dataclass(frozen=True)
class TableOptions:
    """Options of the script: parameters and output directory."""

    out: Path = OUT
    rho: float = 0.2
    eps: float = 0.7


def compute(opts: TableOptions) -> Path:
    """Tabulate the fields and the gaits' Omega curves; store them (fields.npz/.json, fields.csv)."""
    rho, eps, out = opts.rho, opts.eps, opts.out
    p = Params.paper(rho, eps)
    th = InternalTheory(p)
    alpha = np.linspace(-1.5, 1.5, 301)
    V = th.V(alpha)
    arrays = {"alpha": alpha, "W": th.W(alpha), "V": V, "U0x": th.U0x(alpha), "U0y": th.U0y(alpha),
              "varphi0": th.varphi0(alpha), "Phi0": th.Phi0(alpha)}
    gaits = {"sinusoid 1.2 sin(2 pi t)": Sinusoid(1.2), "velocity-modulated (turns ccw)": velocity_modulated(1.2, 0.5),
             "offset -0.4 + 0.8 sin": Sinusoid(0.8, offset=-0.4)}
    model = InternalSwimmer(p, "angle")
    rows = []
    for i, (label, g) in enumerate(gaits.items()):
        t = np.linspace(0, 1, 401)[:-1]
        arrays[f"curve{i}"] = np.vstack([g(t, 1), g(t)])
        orbit = periodic_orbit(model, g)
        rows.append({"label": label, "spec": g.spec(), "dphi": orbit.dphi, "dphi_first_order": th.dphi_first_order(g),
                     "dQ": orbit.dQ.tolist(), "dQ_first_order": th.dQ_first_order(g).tolist()})
    save_arrays(out / "fields", arrays, {"rho": rho, "eps": eps, "params": p.to_dict(), "gaits": rows})
    header = "alpha,W,V_e1,V_e2,U0x,U0y,varphi0,Phi0"
    table = np.column_stack([alpha, arrays["W"], V[0], V[1], arrays["U0x"], arrays["U0y"], arrays["varphi0"],
                             arrays["Phi0"]])
    np.savetxt(out / "fields.csv", table, delimiter=",", header=header, comments="", fmt="%.10e")
    return out / "fields.npz"


def plot(opts: TableOptions) -> Path:
    """Draw motility_maps.png from the stored fields; print the gaits' rotations and displacements."""
    from swimoc.plotting import field_from_samples, motility_map, new_figure, savefig

    out = opts.out
    arrays, meta = load_arrays(out / "fields")
    curves = [(arrays[f"curve{i}"][0], arrays[f"curve{i}"][1], g["label"]) for i, g in enumerate(meta["gaits"])]
    fig = new_figure(16, 5)
    axes = fig.subplots(1, 3)
    W = field_from_samples(arrays["alpha"], arrays["W"])
    V = field_from_samples(arrays["alpha"], arrays["V"])
    rng = dict(psi_range=(-12, 12), y_range=(-1.5, 1.5))
    motility_map(axes[0], W, curves=curves, ylabel="alpha", field_label="W(alpha)", legend_loc="lower right", **rng)
    axes[0].set_title(f"rotation field W (rho = {meta['rho']:g})")
    motility_map(axes[1], V, curves=curves[:1], ylabel="alpha", component="e1", field_label="V.e1", legend=False, **rng)
    axes[1].set_title("translation field V, colour V.e1")
    motility_map(axes[2], V, curves=curves[1:2], ylabel="alpha", component="e2", field_label="V.e2", legend=False,
                 **rng)
    axes[2].set_title("translation field V, colour V.e2")
    png = savefig(fig, out / "motility_maps.png")
    for g in meta["gaits"]:
        print(f"{g['label']:34s} dphi = {g['dphi']: .4e} (first order {g['dphi_first_order']: .4e})  "
              f"dQ = ({g['dQ'][0]: .3e}, {g['dQ'][1]: .3e})")
    return png


def _arguments(ap) -> None:
    ap.add_argument("--rho", type=float, default=0.2, help="cargo radius / tail length (default 0.2)")
    ap.add_argument("--eps", type=float, default=0.7, help="for the numerical comparison of the gaits (default 0.7)")


SCRIPT = ProblemScript(name="internal_theory", description="tables and maps of W(alpha), V(alpha)",
                       steps=(Step("fields", compute, plot),), default_out=OUT, add_arguments=_arguments,
                       options=lambda a: TableOptions(out=a.out, rho=a.rho, eps=a.eps))


def main(argv=None) -> int:
    """Compute (unless --plot-only) and plot; the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
