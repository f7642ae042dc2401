"""Thrust of the externally actuated swimmer against the Sperm number, linear vs geometrically nonlinear tail.

Physics
    The cargo (rho = 0.15) is rocked by the prescribed angle phi = A sin(2 pi t); its elastic tail is
    the geometrically exact inextensible filament of ``swimoc.physics.nonlinear`` (same resistive-force
    drag and cargo drag as the paper, no small-deflection approximation).  The Sperm number is
    Sp = eps^(1/4): the tail length over the elasto-viscous penetration length (B / (xi_perp omega))^(1/4).
Question
    How does the displacement per period ("thrust", -dQ_x: the swimmer moves head first, towards -x)
    depend on Sp from eps = 0.1 to 1000, where is its maximum, and where does the paper's linear model
    (swimoc.physics.external) stop describing it?  Wiggins & Goldstein (1998) found for driven elastica
    that propulsion grows like Sp^4 (= eps) at small Sp, peaks at Sp of order a few, and decays at large
    Sp because only a length ~ L / Sp of the tail is set in motion.
How to run
    PYTHONPATH=. python problems/nonlinear_sperm_number.py            (~5 min on 2 cores)
    PYTHONPATH=. python problems/nonlinear_sperm_number.py --plot-only
Output
    results/nonlinear/sperm_number.{npz,json,png}: per eps the nonlinear and linear dQ_x for A = 1 and
    A = 0.3, the nonlinear error estimate (two resolutions), the tip deflection, and the refined maximum.
What to expect
    Both models agree at small Sp (thrust ~ eps); the nonlinear thrust peaks at Sp ~ 1.25 (eps ~ 2.5) and
    decays slowly; the linear model overshoots, then changes sign (swims backwards) from eps ~ 20 on -- at
    A = 0.3 as at A = 1: the cause is not the geometric nonlinearity but the drag term (gamma-1) y_t y_x
    the linear longitudinal balance drops (swimoc.physics.nonlinear.limits); restored, the linear model
    follows the nonlinear curve at A = 0.3 at all Sp.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from swimoc.gaits.sinusoid import Sinusoid
from swimoc.io import load_arrays, save_arrays
from swimoc.params import Params
from swimoc.physics.external import ExternalSwimmer
from swimoc.physics.nonlinear.external import NonlinearExternalSwimmer
from swimoc.physics.nonlinear.limits import longitudinal_defect
from swimoc.physics.nonlinear.orbit import nonlinear_orbit
from swimoc.plotting import new_figure, savefig
from swimoc.products import ProblemScript, Step
from swimoc.solvers import periodic_orbit

OUT = Path(__file__).resolve().parents[1] / "results" / "nonlinear" / "sperm_number"
RHO = 0.15
AMPLITUDES = (1.0, 0.3)
EPS = np.logspace(-1, 3, 29)
MODES, INTERVALS, TOL = 12, 32, 1e-3


def _nonlinear(eps: float, amplitude: float, guess=None):
    """Nonlinear orbit at eps with its error estimate; more modes/intervals until the estimate is < TOL."""
    for modes, K in ((MODES, INTERVALS), (16, 48), (20, 64)):
        o = nonlinear_orbit(NonlinearExternalSwimmer(Params.paper(RHO, eps), modes=modes), Sinusoid(amplitude),
                            intervals=K, guess=guess)
        if o.convergence["error_estimate"] < TOL:
            break
    return o


def compute() -> tuple[dict, dict]:
    """Sweep eps for both amplitudes; refine the maximum of the nonlinear thrust (A = 1)."""
    arrays: dict[str, np.ndarray] = {"eps": EPS, "Sp": EPS**0.25, "amplitude": np.array(AMPLITUDES)}
    meta: dict = {"rho": RHO, "gait": "phi = A sin(2 pi t), angle drive", "tolerance": TOL}
    for amp in AMPLITUDES:
        key = f"A{amp:g}".replace(".", "p")
        nl, err, lin, restored, tip, modes = [], [], [], [], [], []
        guess = None
        for eps in EPS:
            o = _nonlinear(float(eps), amp, guess)
            guess = o
            nl.append(o.dQ[0])
            err.append(o.convergence["error_estimate"])
            tip.append(np.max(np.abs(o.sample("tip"))))
            modes.append(o.discretisation["modes"])
            lin_model = ExternalSwimmer(Params.paper(RHO, float(eps)), modes=16)
            lo = periodic_orbit(lin_model, Sinusoid(amp))
            lin.append(lo.dQ[0])
            restored.append(lo.dQ[0] + longitudinal_defect(lo, lin_model)[0][0])
            print(f"A={amp:g} eps={eps:9.4g} Sp={eps**0.25:6.3f} dQx nl={nl[-1]: .6e} (err {err[-1]:.1e}) "
                  f"lin={lin[-1]: .6e} tip={tip[-1]:.3f}", file=sys.stderr, flush=True)
        arrays.update({f"dQx_nonlinear_{key}": np.array(nl), f"error_estimate_{key}": np.array(err),
                       f"dQx_linear_{key}": np.array(lin), f"dQx_linear_restored_{key}": np.array(restored),
                       f"tip_max_{key}": np.array(tip),
                       f"modes_{key}": np.array(modes)})
    # refine the maximum of the A = 1 nonlinear thrust: parabola in log Sp through the finest samples
    thrust = -arrays["dQx_nonlinear_A1"]
    i = int(np.argmax(thrust))
    sp_fine = np.linspace(EPS[max(i - 1, 0)] ** 0.25, EPS[min(i + 1, EPS.size - 1)] ** 0.25, 9)
    t_fine = np.array([-_nonlinear(float(s**4), 1.0).dQ[0] for s in sp_fine])
    j = int(np.clip(np.argmax(t_fine), 1, sp_fine.size - 2))
    x = np.log(sp_fine[j - 1 : j + 2])
    a, b, c = np.polyfit(x, t_fine[j - 1 : j + 2], 2)
    sp_max = float(np.exp(-b / (2 * a)))
    meta["maximum"] = {"Sp": sp_max, "eps": sp_max**4, "thrust": float(c - b * b / (4 * a)),
                       "method": "parabola in log Sp through the 3 best of 9 refined samples"}
    arrays.update({"Sp_refined": sp_fine, "thrust_refined": t_fine})
    lin1 = arrays["dQx_linear_A1"]
    flip = np.nonzero(np.sign(lin1) != np.sign(arrays["dQx_nonlinear_A1"]))[0]
    meta["linear_wrong_sign_from_eps"] = float(EPS[flip[0]]) if flip.size else None
    return arrays, meta


def plot(arrays: dict, meta: dict, path: Path) -> Path:
    """Thrust against Sp: nonlinear (with the maximum) and linear, both amplitudes (an Agg figure, no pyplot)."""
    import matplotlib.ticker

    fig = new_figure(10.0, 4.0)
    axes = fig.subplots(1, 2)
    sp = arrays["Sp"]
    for ax, amp in zip(axes, AMPLITUDES):
        key = f"A{amp:g}".replace(".", "p")
        ax.semilogx(sp, -arrays[f"dQx_nonlinear_{key}"], "o-", ms=3, label="nonlinear tail")
        ax.semilogx(sp, -arrays[f"dQx_linear_{key}"], "s--", ms=3, label="linear model (paper)")
        ax.semilogx(sp, -arrays[f"dQx_linear_restored_{key}"], ":", color="0.3",
                    label="linear + dropped (gamma-1) y_t y_x term")
        ax.axhline(0.0, color="0.6", lw=0.8)
        if amp == 1.0:
            m = meta["maximum"]
            ax.plot([m["Sp"]], [m["thrust"]], "k*", ms=10, label=f"max: Sp={m['Sp']:.2f}")
        ax.set_xlabel("Sp = eps^(1/4)  (W&G's Sp, angular frequency: 1.58 Sp)")
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xticks([0.6, 1, 2, 3, 5])
        ax.set_ylabel("thrust per period  -dQ_x / L")
        ax.set_title(f"external swimmer, phi = {amp:g} sin 2 pi t, rho = {RHO}")
        ax.legend(fontsize=8)
    return savefig(fig, path.with_suffix(".png"))


def _stem(args) -> Path:
    return args.out / OUT.name


def _report(args) -> str:
    if not _stem(args).with_suffix(".npz").exists():
        return ""
    m = load_arrays(_stem(args))[1]
    mx = m["maximum"]
    return (f"maximum thrust {mx['thrust']:.5g} L per period at Sp = {mx['Sp']:.3f} (eps = {mx['eps']:.3g}); "
            f"linear model has the wrong sign from eps = {m['linear_wrong_sign_from_eps']}")


#: The script: the Sp sweep (stored), then its figure (from the store), the maximum on stdout.
SCRIPT = ProblemScript(name="nonlinear_sperm_number", description=__doc__.splitlines()[0],
                       steps=(Step("sperm_number", lambda a: save_arrays(_stem(a), *compute()),
                                   lambda a: plot(*load_arrays(_stem(a)), _stem(a))),),
                       default_out=OUT.parent, report=_report)


def main(argv=None) -> int:
    """Compute (unless --plot-only), store, plot; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
