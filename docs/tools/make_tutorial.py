"""Write docs/tutorial.ipynb from the cells below (then execute it to store its outputs).

Run:  python docs/tools/make_tutorial.py [--execute]
The notebook is the source of truth once written; this script documents how it was made and lets it
be regenerated consistently.  ``--execute`` runs it with nbclient and stores the outputs (what the
documentation shows); the test suite executes it again (tests/test_docs_notebook.py).
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat

DOCS = Path(__file__).resolve().parents[1]

CELLS = [
    ("md", """# Tutorial: a magnetic micro-swimmer, from physical units to an optimal gait

This notebook walks through swimoc with one physical swimmer: a 20 um Permalloy tail on a 3 um magnetic
head, beating at 10 Hz in water.  It describes the swimmer in physical units, finds its periodic orbit
and motility map, optimises its gait against a sinusoid under the same torque bound, and sweeps a small
atlas.  It runs in well under a minute (the test suite executes it)."""),
    ("md", """## 1. A swimmer in physical units

Every value is a string with its unit (parsed by pint).  The description fixes the model's
non-dimensional numbers; the Machin number is $\\varepsilon = \\xi_\\perp f L^4 / B$."""),
    ("code", """import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from swimoc import ExternalSwimmer, Sinusoid, periodic_orbit, velocity_modulated
from swimoc.dimensional import format_block
from swimoc.units import DimensionalSwimmer

swimmer = DimensionalSwimmer.from_mapping({
    "tail_length": "20 um",
    "cargo_radius": "3 um",
    "filament_radius": "20 nm",
    "youngs_modulus": "100 GPa",      # Permalloy, as in the paper's worked example
    "viscosity": "1.0016 mPa*s",      # water at 20 degC
    "frequency": "10 Hz",
    "temperature": "20 degC",
})
p = swimmer.params
print(p)
print(f"Machin number eps = {swimmer.machin:.4f}, Sperm number = {swimmer.sperm:.3f}")
print("validity warnings:", swimmer.validity_warnings() or "none")"""),
    ("md", """A unit that does not fit is refused with one line naming the key:"""),
    ("code", """try:
    DimensionalSwimmer.from_mapping({**swimmer.to_table(), "viscosity": "1 mm"})
except ValueError as err:
    print(err)"""),
    ("md", """## 2. Its periodic orbit, in both unit systems

The external swimmer driven by the angle $\\varphi = \\sin 2\\pi t$ (one beat per period).  The result
shows a short summary in a notebook; `.dimensional(swimmer)` converts it."""),
    ("code", """model = ExternalSwimmer(p, drive="angle")
sine = periodic_orbit(model, Sinusoid(1.0))
sine"""),
    ("code", """block = sine.dimensional(swimmer)
print(format_block(block))
# the speed is |dQ| L f
print(np.linalg.norm(sine.dQ) * swimmer.tail_length * swimmer.frequency * 1e6, "um/s")"""),
    ("md", """`to_xarray` gives the whole cycle as an xarray Dataset with coordinates `t` and `s` (arc length) and
CF-style `units` attributes, here in physical units:"""),
    ("code", """ds = sine.to_xarray(swimmer)
ds[["Qx", "Qy", "torque", "y"]]"""),
    ("code", """fig, ax = plt.subplots(figsize=(6, 3))
for i in range(0, ds.sizes["t"], 32):
    ax.plot(ds["s"], ds["y"].isel(t=i), color=plt.cm.viridis(i / ds.sizes["t"]))
ax.set_xlabel(f"s [{ds['s'].attrs['units']}]")
ax.set_ylabel(f"y [{ds['y'].attrs['units']}]")
ax.set_title("tail shapes over one beat (tail frame)");"""),
    ("md", """## 3. The motility map

At first order in $\\varepsilon$, the displacement per cycle is the integral of the field
$V = C e_\\varphi$ over the domain $\\Omega$ enclosed by the gait's curve $(\\dot\\varphi, \\varphi)$.  A
velocity-modulated gait (fast when $\\varphi < 0$) makes $\\Omega$ lopsided, and the swimmer moves
sideways."""),
    ("code", """from swimoc.plotting import motility_map
from swimoc.theory import external as fo

modulated = periodic_orbit(model, velocity_modulated(1.0, 0.5))
fig, ax = plt.subplots(figsize=(6, 4))
motility_map(ax, lambda y: fo.velocity_field(p, y), psi_range=(-13, 13), y_range=(-1.3, 1.3),
             curves=[(sine.sample("phidot"), sine.sample("phi"), "sinusoid"),
                     (modulated.sample("phidot"), modulated.sample("phi"), "velocity-modulated")],
             component="e1")
for name, orbit, gait in (("sinusoid", sine, Sinusoid(1.0)), ("modulated", modulated, velocity_modulated(1.0, 0.5))):
    v = orbit.dimensional(swimmer)["velocity"]["value"]
    first = fo.dQ_first_order(p, gait, drive="angle")
    print(f"{name:10s} dQ = {orbit.dQ}, first order {first}; velocity ({v[0]:.3f}, {v[1]:.3f}) um/s")"""),
    ("md", """## 4. An optimal gait against the sinusoid

Under the sinusoid's own peak torque, which periodic torque swims furthest per beat?  A small mesh
(20 intervals, 6 tail modes) keeps this quick; every result is re-simulated by the orbit solver and
compared with the best sinusoid under the same bound (see the resolution page before trusting digits)."""),
    ("code", """from swimoc.ocp import DirectCollocation, GaitOCP

ocp = GaitOCP(swimmer="external", params=p, objective="thrust", tau_max=sine.torque_max, nodes=6)
res = ocp.solve(DirectCollocation(intervals=20, degree=3), start="auto")
res"""),
    ("code", """opt = res.dimensional(swimmer)
print(f"optimal gait: {opt['speed']['value']:.3f} um/s at peak torque {opt['peak_torque']['value']:.1f} pN um, "
      f"mean power {opt['mean_power']['value']:.2f} fW")
print(f"sinusoid:     {block['speed']['value']:.3f} um/s at peak torque {block['peak_torque']['value']:.1f} pN um, "
      f"mean power {block['mean_power']['value']:.2f} fW")
print(f"ratio vs the best sinusoid {res.ratio_vs_baseline:.3f}; re-simulated objective {res.resimulated['objective']:.5f} "
      f"vs optimised {res.objective_value:.5f}")

opt_ds, sine_ds = res.to_xarray(swimmer), sine.to_xarray(swimmer)
fig, ax = plt.subplots(figsize=(6, 3))
ax.plot(sine_ds["t"] * 1e3, sine_ds["torque"], label="phi = sin(2 pi t)")
ax.plot(opt_ds["t"] * 1e3, opt_ds["tau"], label="thrust-optimal torque")
ax.set_xlabel("t [ms]")
ax.set_ylabel("torque [pN um]")
ax.legend();"""),
    ("md", """## 5. A small atlas

A sweep over the amplitude of the sinusoid and the Machin number, evaluated by the first-order theory
and the full periodic orbit, stored as netCDF.  For this swimmer the Machin number is the beat
frequency in disguise: $f = \\varepsilon / (\\varepsilon / f)$."""),
    ("code", """from swimoc.atlas import RunOptions, open_atlas, parse_definition, run_sweep

defn = parse_definition({
    "atlas": {"name": "tutorial", "swimmer": "external", "evaluators": ["first_order", "orbit"]},
    "physics": {"rho": p.rho, "rf_over_L": swimmer.filament_radius / swimmer.tail_length},
    "gait": {"family": "sinusoid"},
    "axes": {"eps": [0.1, 0.4, 1.0], "amplitude": {"start": 0.25, "stop": 5.0, "num": 20}},
})
with tempfile.TemporaryDirectory() as tmp:
    run_sweep(defn, Path(tmp) / "tutorial.nc", RunOptions(workers=0, progress=False))
    atlas = open_atlas(Path(tmp) / "tutorial.nc")
# the Machin-number axis read as a beat-frequency sweep of this swimmer: speeds in um/s
from swimoc.dimensional import dimensionalise_atlas

atlas = dimensionalise_atlas(atlas, swimmer)
atlas[["dQ_x", "dQ_x_fo", "speed", "peak_torque"]]"""),
    ("code", """fig, ax = plt.subplots(figsize=(6, 3.5))
for i, eps in enumerate(atlas["eps"].values):
    f = float(atlas["frequency"][i])
    ax.plot(atlas["amplitude"], atlas["dQ_x"].sel(eps=eps) / eps, color=f"C{i}", label=f"eps = {eps:g} ({f:.0f} Hz)")
    ax.plot(atlas["amplitude"], atlas["dQ_x_fo"].sel(eps=eps) / eps, color=f"C{i}", ls="--")
ax.axhline(0, color="0.5", lw=0.8)
ax.set_xlabel("amplitude A [rad]")
ax.set_ylabel("dQ . e1 / eps  [L]")
ax.set_title("numerical (solid) and first order (dashed): direction switches")
ax.legend(fontsize=8);"""),
    ("code", """fig, ax = plt.subplots(figsize=(6, 3.5))
for i, eps in enumerate(atlas["eps"].values):
    ax.semilogy(atlas["amplitude"], atlas["speed"].sel(eps=eps), color=f"C{i}",
                label=f"f = {float(atlas['frequency'][i]):.0f} Hz")
ax.set_xlabel("amplitude A [rad]")
ax.set_ylabel(f"speed [{atlas['speed'].attrs['units']}]")
ax.legend(fontsize=8);"""),
    ("md", """The first-order curves collapse (the displacement is $\\varepsilon C (2\\pi)^2 A J_1(A)$); the numerical
ones leave them as $\\varepsilon$ grows, which is where the small-$\\varepsilon$ model, and this swimmer's
frequency range, end.  See the *Physical units* and *Theory* pages for the details."""),
]


def build() -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.metadata["language_info"] = {"name": "python"}
    for kind, text in CELLS:
        nb.cells.append(nbformat.v4.new_markdown_cell(text) if kind == "md" else nbformat.v4.new_code_cell(text))
    return nb


def main() -> None:
    nb = build()
    path = DOCS / "tutorial.ipynb"
    if "--execute" in sys.argv:
        from nbclient import NotebookClient

        NotebookClient(nb, timeout=300, kernel_name="python3",
                       resources={"metadata": {"path": str(DOCS.parent)}}).execute()
    nbformat.write(nb, path)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
