"""Convergence and small-deflection limits of the nonlinear tail (issue #12), measured.

Physics
    swimoc.physics.nonlinear: the inextensible Kirchhoff tail in its tangent angle
    theta = beta + sum_k c_k psi_k(s) (integrated Legendre modes), virtual-power (Ritz-Galerkin)
    equations with Gauss quadrature in s, Radau IIA collocation in t (periodic orbit).
Question
    (1) Convergence order in the number of modes N (arc length), the quadrature points M and the
    collocation intervals K (time), at eps = 10 and 100; the energy balance (drive work =
    dissipation) against K.  (2) The rates at which the nonlinear dQ approaches the paper's linear
    model: eps -> 0 at A = 1, A -> 0 at eps = 0.4 (with and without the drag term the linear model
    drops), the lateral dQ of a gait without time symmetry, and the breaking of time-reversal invariance.
How to run
    PYTHONPATH=. python problems/nonlinear_convergence.py        (~3 min on 2 cores)
Output
    results/nonlinear/convergence.{npz,json,md,png}
What to expect
    Spectral (exponential) convergence in N and M, order 5 in K (Radau IIA, 3 stages), energy balance
    at the time-discretisation error; |dQ_nl - dQ_lin| ~ eps^3, relative difference -> const as A -> 0
    (-> A^2 with the restored term), lateral difference ~ eps^2, time-reversal breaking ~ eps^2.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from swimoc.gaits import parse_gait_spec
from swimoc.gaits.sinusoid import Sinusoid
from swimoc.io import load_arrays, save_arrays, write_json
from swimoc.params import Params
from swimoc.physics.external import ExternalSwimmer
from swimoc.physics.nonlinear import NonlinearExternalSwimmer, NonlinearInternalSwimmer
from swimoc.physics.nonlinear.energy import energy_balance
from swimoc.physics.nonlinear.limits import longitudinal_defect
from swimoc.physics.nonlinear.orbit import mapped_collocation_orbit
from swimoc.plotting import new_figure, savefig
from swimoc.products import ProblemScript, Step, stored_text_report
from swimoc.solvers import periodic_orbit

OUT = Path(__file__).resolve().parents[1] / "results" / "nonlinear" / "convergence"
ASYM = "expr:sin(2*pi*t)+0.5*sin(4*pi*t+1)"
REV = "expr:sin(-2*pi*t)+0.5*sin(-4*pi*t+1)"


def slope(x, y) -> float:
    """Least-squares slope of log y against log x."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def last_slope(x, y) -> float:
    """Slope of log y against log x between the last two points (the most asymptotic pair)."""
    return float(np.log(y[-1] / y[-2]) / np.log(x[-1] / x[-2]))


def orbit(eps, gait, modes, K, n_quad=None, rho=0.15):
    """dQ_x of the nonlinear external swimmer."""
    return mapped_collocation_orbit(NonlinearExternalSwimmer(Params.paper(rho, eps), modes=modes, n_quad=n_quad),
                                    gait, intervals=K)


def compute(args) -> Path:
    """Run every study, store arrays + a markdown summary (``<out>/convergence.npz/.json/.md``)."""
    stem = args.out / OUT.name
    arrays, summary, lines = {}, {}, ["# Nonlinear tail: convergence and small-deflection limits (measured)", ""]
    g1 = Sinusoid(1.0)
    # (1a) modes N at eps = 10 and 100
    for eps, Ns, Kf in ((10.0, (2, 3, 4, 5, 6, 7, 8, 9, 10), 48), (100.0, (4, 6, 8, 10, 12, 14), 48)):
        ref = orbit(eps, g1, 16, Kf).dQ[0]
        err = np.array([abs(orbit(eps, g1, n, Kf).dQ[0] - ref) / abs(ref) for n in Ns])
        rate = float(-np.polyfit(np.array(Ns, float)[err > 1e-12], np.log(err[err > 1e-12]), 1)[0])
        arrays[f"modes_eps{eps:g}"], arrays[f"err_modes_eps{eps:g}"] = np.array(Ns), err
        summary[f"modes_eps{eps:g}"] = {"N": list(Ns), "rel_error": err.tolist(), "exp_rate_per_mode": rate}
        lines += [f"**Modes N, eps = {eps:g}, A = 1** (K = {Kf}, reference N = 16): relative dQ error "
                  + ", ".join(f"N={n}: {e:.1e}" for n, e in zip(Ns, err))
                  + f" -- spectral, error ~ exp(-{rate:.2f} N).", ""]
    # (1b) quadrature points M at N = 8
    ref = orbit(10.0, g1, 8, 48, n_quad=30).dQ[0]
    Ms = (9, 10, 12, 14, 18)
    errM = np.array([abs(orbit(10.0, g1, 8, 48, n_quad=m).dQ[0] - ref) / abs(ref) for m in Ms])
    arrays["quad_M"], arrays["err_quad"] = np.array(Ms), errM
    summary["quadrature"] = {"M": list(Ms), "rel_error": errM.tolist()}
    lines += ["**Quadrature points M** (eps = 10, N = 8, reference M = 30): "
              + ", ".join(f"M={m}: {e:.1e}" for m, e in zip(Ms, errM)) + " (default M = N + 6).", ""]
    # (1c) intervals K
    m = NonlinearExternalSwimmer(Params.paper(0.15, 10.0), modes=10)
    ref = mapped_collocation_orbit(m, g1, intervals=96).dQ[0]
    Ks = (6, 8, 12, 16, 24, 32)
    errK = np.array([abs(mapped_collocation_orbit(m, g1, intervals=k).dQ[0] - ref) / abs(ref) for k in Ks])
    orderK = slope(1.0 / np.array(Ks[2:]), errK[2:])
    arrays["K"], arrays["err_K"] = np.array(Ks), errK
    summary["intervals"] = {"K": list(Ks), "rel_error": errK.tolist(), "order": orderK}
    lines += ["**Intervals K** (eps = 10, N = 10, Radau IIA d = 3, reference K = 96): "
              + ", ".join(f"K={k}: {e:.1e}" for k, e in zip(Ks, errK)) + f" -- order {orderK:.2f} (fit K >= 12; K = 6, 8 pre-asymptotic).", ""]
    # (1d) energy balance
    imb = {}
    for cls, gait, name in ((NonlinearExternalSwimmer, g1, "external"),
                            (NonlinearInternalSwimmer, Sinusoid(0.8, offset=0.4), "internal")):
        mm = cls(Params.paper(0.2, 2.0), modes=8)
        imb[name] = [energy_balance(mapped_collocation_orbit(mm, gait, intervals=k), mm)["imbalance"]
                     for k in (8, 16, 32)]
    summary["energy_imbalance"] = {"K": [8, 16, 32], **imb}
    lines += ["**Energy balance** |work - dissipation| / work over a cycle (eps = 2, rho = 0.2, N = 8; dissipation "
              "recomputed from FFT-differentiated material velocities): "
              + "; ".join(f"{k}: " + ", ".join(f"{v:.1e}" for v in vals) for k, vals in imb.items())
              + " for K = 8, 16, 32.", ""]
    # (2a) eps -> 0 at A = 1
    epss = np.array([0.4, 0.2, 0.1, 0.05, 0.025])
    diff, reld = [], []
    for eps in epss:
        nl = orbit(eps, g1, 8, 24).dQ[0]
        li = periodic_orbit(ExternalSwimmer(Params.paper(0.15, eps)), g1).dQ[0]
        diff.append(abs(nl - li))
        reld.append(abs(nl - li) / abs(nl))
    arrays["eps_limit"], arrays["diff_eps_limit"] = epss, np.array(diff)
    summary["eps_limit"] = {"eps": epss.tolist(), "abs_diff": diff, "rel_diff": reld, "order": slope(epss, diff),
                            "order_last": last_slope(epss, diff)}
    lines += ["**eps -> 0, phi = sin 2 pi t**: |dQ_nl - dQ_lin| = " + ", ".join(
        f"{d:.2e} (eps={e:g})" for e, d in zip(epss, diff)) + f" -- slope {slope(epss, diff):.2f} "
        f"(last pair {last_slope(epss, diff):.2f}; relative: slope {slope(epss, reld):.2f}).", ""]
    # (2b) A -> 0 at eps = 0.4
    amps = np.array([0.3, 0.1, 0.03, 0.01, 0.003])
    rel, relf = [], []
    p = Params.paper(0.15, 0.4)
    lm = ExternalSwimmer(p, modes=14)
    nm = NonlinearExternalSwimmer(p, modes=10)  # resolution: the restored difference reaches ~1e-7 at A = 0.003
    for a in amps:
        nl = mapped_collocation_orbit(nm, Sinusoid(a), intervals=40).dQ[0]
        lo = periodic_orbit(lm, Sinusoid(a), n_time=512)
        rel.append(abs(nl - lo.dQ[0]) / abs(nl))
        relf.append(abs(nl - lo.dQ[0] - longitudinal_defect(lo, lm)[0][0]) / abs(nl))
    arrays["amp_limit"], arrays["rel_amp"], arrays["rel_amp_restored"] = amps, np.array(rel), np.array(relf)
    summary["amplitude_limit"] = {"A": amps.tolist(), "rel_diff": rel, "rel_diff_restored": relf,
                                  "order_restored": slope(amps, relf), "order_restored_last": last_slope(amps, relf)}
    lines += ["**A -> 0 at eps = 0.4**: relative |dQ_nl - dQ_lin| / |dQ_nl| = " + ", ".join(
        f"{r:.2e} (A={a:g})" for a, r in zip(amps, rel)) + " -> a constant; with the dropped term "
        "(gamma-1) y_t y_x restored: " + ", ".join(f"{r:.2e}" for r in relf)
        + f" -- slope {slope(amps, relf):.2f} (last pair {last_slope(amps, relf):.2f}).", ""]
    # (2c) lateral dQ of an asymmetric gait, (2d) time reversal
    ga, gr = parse_gait_spec(ASYM), parse_gait_spec(REV)
    epss2 = np.array([0.4, 0.2, 0.1, 0.05])
    lat, rev, size = [], [], []
    for eps in epss2:
        a = orbit(eps, ga, 8, 32)
        b = orbit(eps, gr, 8, 32)
        li = periodic_orbit(ExternalSwimmer(Params.paper(0.15, eps)), ga)
        lat.append(abs(a.dQ[1] - li.dQ[1]))
        rev.append(float(np.linalg.norm(a.dQ - b.dQ)))
        size.append(float(np.linalg.norm(a.dQ)))
    summary["lateral"] = {"eps": epss2.tolist(), "abs_diff_dQy": lat, "order": slope(epss2, lat),
                          "order_last": last_slope(epss2, lat)}
    summary["time_reversal"] = {"eps": epss2.tolist(), "abs_diff": rev, "dQ_norm": size, "order": slope(epss2, rev),
                                "order_last": last_slope(epss2, rev)}
    lines += [f"**Gait {ASYM[5:]}** (eps = 0.4, 0.2, 0.1, 0.05): lateral |dQy_nl - dQy_lin| slope "
              f"{slope(epss2, lat):.2f} in eps (last pair {last_slope(epss2, lat):.2f}; relative: "
              f"{slope(epss2, np.array(lat) / np.array(size)):.2f}); time reversal |dQ(gait) - dQ(reversed gait)| "
              f"slope {slope(epss2, rev):.2f} (last pair {last_slope(epss2, rev):.2f}; dQ itself ~ eps: "
              "invariant at first order only).", ""]
    path = save_arrays(stem, arrays, {"summary": summary})
    stem.with_suffix(".md").write_text("\n".join(lines))
    write_json(stem.parent / "convergence_summary.json", summary)
    return path


def plot(args) -> Path:
    """The figure, from ``convergence.npz`` (an Agg figure, no pyplot)."""
    a, _ = load_arrays(args.out / OUT.name)
    fig = new_figure(13.0, 3.8)
    ax = fig.subplots(1, 3)
    for key, lab in (("eps10", "eps = 10"), ("eps100", "eps = 100")):
        ax[0].semilogy(a[f"modes_{key}"], a[f"err_modes_{key}"], "o-", label=lab)
    ax[0].set_xlabel("modes N")
    ax[0].set_ylabel("relative error of dQ_x")
    ax[0].set_title("arc length: spectral")
    ax[0].legend()
    ax[1].loglog(a["K"], a["err_K"], "o-", label="Radau IIA d=3")
    k = np.array(a["K"], float)
    ax[1].loglog(k, a["err_K"][0] * (k / k[0]) ** -5.0, "k--", lw=0.8, label="K^-5")
    ax[1].set_xlabel("intervals K")
    ax[1].set_title("time")
    ax[1].legend()
    ax[2].loglog(a["eps_limit"], a["diff_eps_limit"], "o-", label="|dQ_nl - dQ_lin|, A = 1 (vs eps)")
    e = np.array(a["eps_limit"])
    ax[2].loglog(e, a["diff_eps_limit"][0] * (e / e[0]) ** 3, "k--", lw=0.8, label="eps^3")
    ax[2].loglog(a["amp_limit"], a["rel_amp"], "s-", label="relative, eps = 0.4 (vs A)")
    ax[2].loglog(a["amp_limit"], a["rel_amp_restored"], "^-", label="relative, dropped term restored (vs A)")
    ax[2].set_xlabel("eps  or  A")
    ax[2].set_title("small-deflection limits")
    ax[2].legend(fontsize=7)
    return savefig(fig, (args.out / OUT.name).with_suffix(".png"))



#: The script: the studies (stored), then the figure (from the store), the summary on stdout.
SCRIPT = ProblemScript(name="nonlinear_convergence", description=__doc__.splitlines()[0],
                       steps=(Step("convergence", compute, plot),),
                       default_out=OUT.parent, report=stored_text_report(OUT.with_suffix(".md").name))


def main(argv=None) -> int:
    """Run every study, store arrays + a markdown summary, draw the figure; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
