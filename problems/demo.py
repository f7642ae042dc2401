"""swimoc demo: an externally actuated flagellar swimmer in a few seconds.

Physics
-------
A spherical cargo (radius ``rho = 0.15`` tail lengths) with an elastic tail
clamped to it is turned back and forth by an external field, ``phi(t)``
prescribed, at Machin number ``eps = 0.4``.  A rigid tail would only wiggle in
place; the elastic one makes the stroke non-reciprocal.  At first order in
``eps`` the net displacement per period is the integral of the motility map
``V = C e_phi`` over the domain Omega enclosed by the gait curve
``(phidot(t), phi(t))`` (paper, eq. ``Dq``).

What it does
------------
For two gaits of the same amplitude -- the sinusoid ``phi = sin(2 pi t)`` and
the velocity-modulated ``phi = sin(2 pi t + m cos 2 pi t)`` (slow for
``phi > 0``, fast for ``phi < 0``) -- it computes the periodic orbit of the
Legendre-Galerkin tail model (spectral harmonic balance, no transient) and the
first-order prediction, then writes into ``--out`` (default ``results/demo``,
which git ignores: running the demo leaves the work tree clean):

* ``demo.npz`` / ``demo.json``  the two orbits as arrays (+ metadata);
* ``summary.json``              dQ numerical and first order, dphi, torque_max,
                                nodes, timings, provenance;
* ``motility_map.png``          the map with both gaits' Omega;
* ``trajectories.png``          Q over 10 periods for both gaits.

Run::

    python problems/demo.py                 # ~3 s
    python problems/demo.py --out /tmp/demo --nodes 8

Expect: the sinusoid swims head-first along ``-e1`` (dQ ~ (-0.027, 0) per
period, first order -0.028); the modulated gait drifts sideways to ``+e2``
(dQ ~ (-0.034, +0.0027)).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swimoc import ExternalSwimmer, Params, Sinusoid, periodic_orbit, velocity_modulated
from swimoc.products import ProblemScript, Step, options_to_dict, read_json, stderr_logger
from swimoc.io import load_arrays, provenance, save_arrays, write_json
from swimoc.plotting import (OrbitData, field_from_samples, motility_map, new_figure, plot_trajectory, savefig,
                             style_context)
from swimoc.plotting.layout import map_window
from swimoc.plotting.style import DEFAULT_STYLE
from swimoc.theory.external import C, dQ_first_order, velocity_field

ROOT = Path(__file__).resolve().parents[1]
GAITS = ("sine", "modulated")


@dataclass(frozen=True)
class DemoOptions:
    """Settings of the demo."""

    out: Path = ROOT / "results" / "demo"
    rho: float = 0.15
    eps: float = 0.4
    nodes: int = 10
    n_time: int = 256
    amplitude: float = 1.0
    modulation: float = 0.6
    cycles: int = 10

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return options_to_dict(self, ROOT)


log = stderr_logger("demo")


def gaits(opts: DemoOptions) -> dict:
    """The two demo gaits by name."""
    return {"sine": Sinusoid(opts.amplitude), "modulated": velocity_modulated(opts.amplitude, opts.modulation)}


def compute(opts: DemoOptions) -> dict:
    """Periodic orbits + first-order theory for both gaits; writes demo.npz/.json and summary.json.

    Returns the summary dict.
    """
    t_all = time.perf_counter()
    p = Params.paper(rho=opts.rho, eps=opts.eps)
    t0 = time.perf_counter()
    model = ExternalSwimmer(p, drive="angle", modes=opts.nodes)
    timings = {"model_build_s": time.perf_counter() - t0}
    y = np.linspace(-3.5, 3.5, 701)
    arrays = {"params": np.array([p.eps, p.rho, p.gamma, p.eta, p.eta_rot]), "map_y": y,
              "map_V": velocity_field(p, y), "amplitude": np.array(opts.amplitude),
              "modulation": np.array(opts.modulation)}
    results = {}
    for name, gait in gaits(opts).items():
        log(f"periodic orbit for {name}: {gait.spec()}")
        t0 = time.perf_counter()
        orbit = periodic_orbit(model, gait, n_time=opts.n_time)
        t_orbit = time.perf_counter() - t0
        t0 = time.perf_counter()
        fo = dQ_first_order(p, gait)
        t_theory = time.perf_counter() - t0
        arrays.update(OrbitData.from_orbit(orbit).to_arrays(name + "_"))
        arrays[name + "_dQ_first"] = fo
        results[name] = {
            "gait": gait.spec(),
            "dQ_numerical": [float(v) for v in orbit.dQ],
            "dQ_first_order": [float(v) for v in fo],
            "dphi": float(orbit.dphi),
            "torque_max": float(orbit.torque_max),
            "solver": {"method": orbit.method, "residual": float(orbit.residual),
                       "convergence": {k: float(v) for k, v in orbit.convergence.items()}},
            "timings": {"orbit_s": t_orbit, "first_order_s": t_theory},
        }
    save_arrays(opts.out / "demo.npz", arrays, {"options": opts.to_dict(), "params": p.to_dict(),
                                                "model": model.describe()})
    timings["compute_total_s"] = time.perf_counter() - t_all
    summary = {
        "swimmer": "external", "drive": "angle", "params": p.to_dict(), "C": C(p), "nodes": model.nodes,
        "n_time": opts.n_time, "gaits": results, "timings": timings, "options": opts.to_dict(),
        "provenance": provenance(),
    }
    write_json(opts.out / "summary.json", summary)
    log(f"wrote {opts.out / 'summary.json'}")
    return summary


def plot(opts: DemoOptions) -> list[Path]:
    """Draw motility_map.png and trajectories.png from demo.npz (nothing recomputed)."""
    arrays, _ = load_arrays(opts.out / "demo.npz")
    style = DEFAULT_STYLE
    data = {n: OrbitData.from_arrays(arrays, n + "_") for n in GAITS}
    amp, mod = float(arrays["amplitude"]), float(arrays["modulation"])
    a_s = "" if amp == 1.0 else f"{amp:g}\\,"
    labels = {"sine": rf"$\phi={a_s}\sin 2\pi t$", "modulated": rf"$\phi={a_s}\sin(2\pi t+{mod:g}\cos 2\pi t)$"}
    eps, rho = arrays["params"][0], arrays["params"][1]
    out = []
    with style_context():
        fig = new_figure(6.6, 5.2)
        ax = fig.add_subplot(111)
        curves = [(*data[n].curve(), labels[n]) for n in GAITS]
        psi_r, y_r = map_window([c[:2] for c in curves], pad=0.2, y_min=2.0)
        motility_map(ax, field_from_samples(arrays["map_y"], arrays["map_V"]), psi_range=psi_r, y_range=y_r,
                     curves=curves, component="e2", n=(13, 13))
        ax.set_title(rf"motility map $\mathbf{{V}}=C\,\mathbf{{e}}_\phi$, $\rho={rho:g}$, $\epsilon={eps:g}$:"
                     "\n" + r"$\Delta\mathbf{Q}\approx\epsilon\int_\Omega\mathbf{V}\,d\psi\,d\phi$", loc="left")
        out.append(savefig(fig, opts.out / "motility_map.png"))
        fig = new_figure(6.6, 5.0)
        ax = fig.add_subplot(111)
        for i, n in enumerate(GAITS):
            d = data[n]
            plot_trajectory(ax, d, cycles=opts.cycles, color=style.colors[i],
                            label=rf"{labels[n]}: $\Delta\mathbf{{Q}}$ = ({d.dQ[0]:+.4f}, {d.dQ[1]:+.4f})")
        ax.axhline(0.0, color="0.8", lw=0.6, zorder=0)
        ax.set_title(rf"cargo centre $\mathbf{{Q}}(t)$ over {opts.cycles} periods (dots: period starts)", loc="left")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=style.font_size - 1)
        out.append(savefig(fig, opts.out / "trajectories.png"))
    for path in out:
        log(f"wrote {path}")
    return out


def report(summary: dict) -> str:
    """Short human summary."""
    lines = [f"external swimmer, rho={summary['params']['rho']:g}, eps={summary['params']['eps']:g}, "
             f"{summary['nodes']} tail modes, C={summary['C']:.4g}"]
    for name, r in summary["gaits"].items():
        q, f = r["dQ_numerical"], r["dQ_first_order"]
        lines.append(f"  {name:9s} dQ/period numerical ({q[0]:+.5f}, {q[1]:+.5f})  first order ({f[0]:+.5f}, "
                     f"{f[1]:+.5f})  max|torque~| {r['torque_max']:.3f}  [{r['timings']['orbit_s'] * 1e3:.1f} ms]")
    lines.append(f"  compute {summary['timings']['compute_total_s']:.2f} s")
    return "\n".join(lines)


def _add_arguments(ap) -> None:
    d = DemoOptions()
    ap.add_argument("--nodes", "--modes", dest="nodes", type=int, default=d.nodes, help="tail modes")
    ap.add_argument("--n-time", type=int, default=d.n_time, help="time samples per period")
    ap.add_argument("--modulation", type=float, default=d.modulation, help="velocity modulation m")
    ap.add_argument("--cycles", type=int, default=d.cycles, help="periods in the trajectory plot")


def _options(a) -> DemoOptions:
    return DemoOptions(out=a.out, nodes=a.nodes, n_time=a.n_time, modulation=a.modulation, cycles=a.cycles)


def _compute_step(opts: DemoOptions) -> Path:
    compute(opts)
    return opts.out / "summary.json"


def _report(opts: DemoOptions) -> str:
    path = opts.out / "summary.json"
    return f"{report(read_json(path))}\n  outputs in {opts.out}" if path.exists() else ""


#: The script (``--no-plot``: compute and write summary.json / demo.npz only).
SCRIPT = ProblemScript(name="demo", description=__doc__.split("\n")[0],
                       steps=(Step("orbits", _compute_step, plot),), default_out=DemoOptions().out,
                       options=_options, add_arguments=_add_arguments, report=_report)


def main(argv: list[str] | None = None) -> int:
    """Compute, plot, print the summary; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    raise SystemExit(main())
