"""Worked examples in physical units: a magnetic micro-swimmer in water and a millimetre robot in glycerol.

Physics: the externally actuated swimmer (paper, Section 3) beating phi = A sin(2 pi t) with A = 1 rad, for
two physical swimmers described in problems/swimmers/*.toml (materials and sources in those files):
  * micro: Permalloy tail L = 20 um, r_f = 20 nm, E = 100 GPa, magnetic head a = 3 um, water at 20 degC;
  * robot: steel-wire tail L = 10 mm, r_f = 25 um, E = 193 GPa, NdFeB head a = 1.5 mm, glycerol at 20 degC.
The Machin number eps = xi_perp f L^4 / B grows linearly with the beat frequency f.
Question: how fast do they swim (um/s), what torque and power does the actuation need (pN um, fW), what are
their Machin numbers, and up to which frequency is the small-eps model (and its first-order theory) valid?
Also checks the paper's own worked example (Permalloy, L/r_f = 1e3, E = 1e11 Pa, water): the paper prints
eps = 8 mu omega (L/r_f)^4 / ((log(L/r_f) + lambda_perp) E) ~ 0.96e-2 s x omega; eq. (Machin) gives twice that.

Run:    python problems/dimensional_examples.py [--plot-only]      (a few seconds)
Output: results/dimensional/examples.npz/.json (frequency sweeps, dimensional blocks at the nominal
        frequencies), results/dimensional/table.md, results/dimensional/speed_vs_frequency.png.
Expect: micro: ~3 um/s at 10 Hz, eps ~ 0.22 at 10 Hz, eps = 1 near 46 Hz; robot: ~0.3 mm/s at 1 Hz,
        eps ~ 0.46 at 1 Hz, eps = 1 near 2.2 Hz and Re = 0.1 near 1.1 Hz; first-order error ~ eps^2.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from swimoc import ExternalSwimmer, Sinusoid, periodic_orbit
from swimoc.dimensional import dimensional_block
from swimoc.io import load_arrays, read_json, save_arrays
from swimoc.products import ProblemScript, Step
from swimoc.theory import external as fo
from swimoc.units import DimensionalSwimmer

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "dimensional"
SWIMMERS = {"micro": ROOT / "problems" / "swimmers" / "magnetic_microswimmer.toml",
            "robot": ROOT / "problems" / "swimmers" / "glycerol_robot.toml"}
#: Frequency sweeps [Hz] (log-spaced) per example.
SWEEPS = {"micro": (0.5, 100.0), "robot": (0.02, 5.0)}
FIGURES = ("speed_vs_frequency",)
AMPLITUDE = 1.0


def _crossing(x: np.ndarray, y: np.ndarray, level: float) -> float | None:
    """First x where y (increasing through level) crosses level, log-linear interpolation; None if never."""
    above = np.nonzero(y >= level)[0]
    if not len(above) or above[0] == 0:
        return None
    i = above[0]
    lx0, lx1 = np.log(x[i - 1]), np.log(x[i])
    return float(np.exp(lx0 + (level - y[i - 1]) * (lx1 - lx0) / (y[i] - y[i - 1])))


def paper_example() -> dict:
    """The paper's Permalloy example: eps per Hz as printed and as eq. (Machin) gives."""
    sw = DimensionalSwimmer.from_mapping(dict(
        tail_length="20 um", cargo_radius="3 um", filament_radius="20 nm", youngs_modulus="1e11 N/m^2",
        viscosity="8.90e-4 Pa*s", frequency="1 Hz"))
    f_perp = math.log(1e3) + 0.5
    return {"eps_per_Hz_printed": 8 * 8.90e-4 * 1e12 / (f_perp * 1e11), "eps_per_Hz": sw.machin}


def sweep(name: str, n: int = 41) -> dict:
    """Orbits of phi = A sin 2 pi t over the example's frequency range, in physical units."""
    base = DimensionalSwimmer.from_toml(SWIMMERS[name])
    freqs = np.geomspace(*SWEEPS[name], n)
    gait = Sinusoid(AMPLITUDE)
    rows = {k: [] for k in ("eps", "sperm", "reynolds", "speed", "peak_torque", "mean_power", "fo_error", "dQx")}
    for f in freqs:
        sw = base.replace(frequency=float(f))
        orbit = periodic_orbit(ExternalSwimmer(sw.params, "angle"), gait)
        block = dimensional_block(sw, orbit)
        dq_fo = fo.dQ_first_order(sw.params, gait, drive="angle")
        rows["eps"].append(sw.machin)
        rows["sperm"].append(sw.sperm)
        rows["reynolds"].append(np.nan if sw.reynolds is None else sw.reynolds)
        rows["speed"].append(block["speed"]["value"])
        rows["peak_torque"].append(block["peak_torque"]["value"])
        rows["mean_power"].append(block["mean_power"]["value"])
        rows["fo_error"].append(float(np.linalg.norm(dq_fo - orbit.dQ) / np.linalg.norm(orbit.dQ)))
        rows["dQx"].append(float(orbit.dQ[0]))
    out = {"frequency": freqs, **{k: np.array(v) for k, v in rows.items()}}
    nominal = periodic_orbit(ExternalSwimmer(base.params, "angle"), gait)
    limits = {"f_eps_1": base.frequency / base.machin,
              "f_fo_error_5pct": _crossing(freqs, out["fo_error"], 0.05),
              "f_fo_error_10pct": _crossing(freqs, out["fo_error"], 0.10),
              "f_reynolds_0.1": _crossing(freqs, out["reynolds"], 0.1) if base.reynolds is not None else None}
    meta = {"swimmer_table": base.to_table(), "nominal_frequency_Hz": base.frequency,
            "dimensional": dimensional_block(base, nominal), "params": base.params.to_dict(),
            "warnings": base.validity_warnings(), "limits_Hz": limits,
            "fo_error_nominal": float(np.linalg.norm(fo.dQ_first_order(base.params, gait, drive="angle") - nominal.dQ)
                                      / np.linalg.norm(nominal.dQ)),
            "orbit": nominal.summary()}
    return {"arrays": out, "meta": meta}


def compute(out: Path) -> None:
    """Run both sweeps and the paper check; store arrays, metadata and a Markdown table."""
    arrays, meta = {}, {"gait": Sinusoid(AMPLITUDE).spec(), "paper_example": paper_example(), "examples": {}}
    for name in SWIMMERS:
        r = sweep(name)
        arrays.update({f"{name}_{k}": v for k, v in r["arrays"].items()})
        meta["examples"][name] = r["meta"]
    save_arrays(out / "examples", arrays, meta)
    (out / "table.md").write_text(table_markdown(meta))


def table_markdown(meta: dict) -> str:
    """The worked examples as a Markdown table (from stored metadata)."""
    keys = ("machin", "sperm", "speed", "distance_per_cycle", "peak_torque", "mean_power", "rotational_diffusion",
            "translational_diffusion", "reynolds")
    names = list(meta["examples"])
    lines = ["| quantity | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    lines.append("| frequency | " + " | ".join(f"{meta['examples'][n]['nominal_frequency_Hz']:g} Hz" for n in names)
                 + " |")
    for k in keys:
        cells = []
        for n in names:
            e = meta["examples"][n]["dimensional"].get(k)
            cells.append("-" if e is None else f"{e['value']:.4g}" + ("" if e["unit"] == "1" else f" {e['unit']}"))
        lines.append(f"| {k.replace('_', ' ')} | " + " | ".join(cells) + " |")
    lines.append("| first-order error at nominal f | " + " | ".join(
        f"{100 * meta['examples'][n]['fo_error_nominal']:.2g} %" for n in names) + " |")
    for k, label in (("f_eps_1", "f where eps = 1"), ("f_fo_error_5pct", "f where first order is 5 % off"),
                     ("f_fo_error_10pct", "f where first order is 10 % off"), ("f_reynolds_0.1", "f where Re = 0.1")):
        cells = [meta["examples"][n]["limits_Hz"][k] for n in names]
        lines.append(f"| {label} | " + " | ".join("-" if c is None else f"{c:.3g} Hz" for c in cells) + " |")
    pe = meta["paper_example"]
    lines += ["", f"Paper's worked example (Permalloy, L/r_f = 1e3, E = 1e11 Pa, mu = 8.90e-4 Pa s): eps / f = "
              f"{pe['eps_per_Hz']:.4g} s from eq. (Machin); the printed formula gives {pe['eps_per_Hz_printed']:.4g} s "
              "(factor 2 slip)."]
    return "\n".join(lines) + "\n"


def plot(out: Path) -> None:
    """speed_vs_frequency.png: speed, eps and first-order error against frequency, from the stored sweep."""
    from swimoc.plotting import new_figure, savefig

    arrays, meta = load_arrays(out / "examples")
    fig = new_figure(9.0, 6.0)
    axes = fig.subplots(2, 2)
    for col, name in enumerate(meta["examples"]):
        f = arrays[f"{name}_frequency"]
        ax = axes[0, col]
        ax.loglog(f, arrays[f"{name}_speed"], "k-")
        ax.set_xlabel("beat frequency f [Hz]")
        ax.set_ylabel("speed [um/s]")
        ax.set_title(f"{name}: phi = sin(2 pi t)")
        ax = axes[1, col]
        ax.loglog(f, arrays[f"{name}_eps"], "k-", label="Machin number eps")
        ax.loglog(f, arrays[f"{name}_fo_error"], "C0--", label="first-order relative error")
        if np.isfinite(arrays[f"{name}_reynolds"]).any():
            ax.loglog(f, arrays[f"{name}_reynolds"], "C3:", label="Reynolds number")
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_xlabel("beat frequency f [Hz]")
        ax.legend(fontsize=7)
    savefig(fig, out / "speed_vs_frequency.png")


def _report(args) -> str:
    out = args.out
    if (out / "table.md").exists():
        return (out / "table.md").read_text()
    return table_markdown(read_json(out / "examples.json")) if (out / "examples.json").exists() else ""


#: The script: the sweeps (stored) and their figure (from the store), the table on stdout.
SCRIPT = ProblemScript(name="dimensional_examples", description=__doc__.splitlines()[0],
                       steps=(Step(FIGURES[0], lambda a: compute(a.out), lambda a: plot(a.out)),),
                       default_out=OUT, report=_report)


def main(argv=None) -> int:
    """Compute (unless --plot-only), draw, print the table; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    raise SystemExit(main())
