"""Validity map of the paper's linear tail model against the geometrically nonlinear one.

Physics
    The linear model (swimoc.physics.external / internal) linearises the tail deflection about the
    straight configuration; swimoc.physics.nonlinear solves the same swimmer (resistive-force drag,
    cargo drags, inextensible Kirchhoff tail) with no small-deflection approximation.
Question
    Over (eps, amplitude), how far is the linear model's displacement per period from the nonlinear
    one?  For (a) the external swimmer with phi = A sin(2 pi t), rho = 0.15, and (b) the internal
    swimmer with the offset gait alpha = 0.3 + A sin(2 pi t), rho = 0.2 (dQ and dphi).
How to run
    PYTHONPATH=. python problems/nonlinear_validity.py [--workers 2]     (~10 min on 2 cores; resumable)
    PYTHONPATH=. python problems/nonlinear_validity.py --plot-only
Output (results/nonlinear/)
    validity_{external,internal}.nc   the atlases (model axis linear/nonlinear, swimoc atlas format)
    validity_{external,internal}_map.nc  the derived relative differences rel_dQ (and rel_dphi)
    validity_{external,internal}.png  maps with the 1 % and 10 % contours
    and swimoc/physics/nonlinear/validity_table.py, the table behind
    swimoc.physics.nonlinear.validity.linear_model_error.
What to expect
    Below 1 % only for eps < ~0.3 (external) at any amplitude: the difference does not vanish as
    A -> 0 (the linear longitudinal balance drops (gamma-1) y_t y_x, an O(A^2) term, so the relative
    error tends to ~0.007 eps^2 at small eps); 10 % is passed near eps ~ 1-2, and at large
    amplitudes earlier, where the tail tip deflects by a sizeable fraction of its length.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from swimoc.products import ProblemScript, Step

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "nonlinear"
DEFS = ROOT / "problems" / "nonlinear_atlases"
TABLE = ROOT / "swimoc" / "physics" / "nonlinear" / "validity_table.py"
CASES = ("external", "internal")


def run(case: str, workers: int, out_dir: Path = OUT):
    """Run (or resume) the atlas of ``case`` into ``out_dir``; returns the netCDF path."""
    from swimoc.atlas import RunOptions, load_definition, run_sweep

    defn = load_definition(DEFS / f"validity_{case}.toml")
    out = out_dir / f"validity_{case}.nc"
    run_sweep(defn, out, RunOptions(workers=workers, progress=False))
    return out


def derive(case: str, out_dir: Path = OUT):
    """Relative differences |lin - nl| / |nl| of dQ (and dphi for the internal swimmer) as a Dataset."""
    import xarray as xr

    ds = xr.open_dataset(out_dir / f"validity_{case}.nc")
    lin, nl = ds.sel(model="linear"), ds.sel(model="nonlinear")
    dq_l = np.hypot(lin["dQ_x"] - nl["dQ_x"], lin["dQ_y"] - nl["dQ_y"])
    rel = {"rel_dQ": dq_l / np.hypot(nl["dQ_x"], nl["dQ_y"])}
    if case == "internal":
        rel["rel_dphi"] = np.abs(lin["dphi"] - nl["dphi"]) / np.abs(nl["dphi"])
    out = xr.Dataset({k: v.drop_vars("model", errors="ignore") for k, v in rel.items()})
    out["error_estimate"] = nl["error_estimate"].drop_vars("model", errors="ignore")
    out["ok"] = ((lin["status"] == 1) & (nl["status"] == 1)).drop_vars("model", errors="ignore")
    out["deflection_linear"] = (("amplitude", "eps"), _linear_deflection(case, ds["eps"].values, ds["amplitude"].values),
                                {"long_name": "max |y(x, t)| of the linear model's tail (tail lengths)"})
    out["rel_dQ"].attrs["long_name"] = "|dQ_linear - dQ_nonlinear| / |dQ_nonlinear|"
    if "rel_dphi" in out:
        out["rel_dphi"].attrs["long_name"] = "|dphi_linear - dphi_nonlinear| / |dphi_nonlinear|"
    out["error_estimate"].attrs["long_name"] = "relative error estimate of the nonlinear orbit (two resolutions)"
    out.attrs.update({"source": f"validity_{case}.nc", "description": ds.attrs.get("description", ""),
                      "swimoc_provenance": ds.attrs.get("provenance", "")})
    ds.close()
    path = out_dir / f"validity_{case}_map.nc"
    out.to_netcdf(path)
    return out


def _linear_deflection(case: str, eps_grid, amp_grid) -> np.ndarray:
    """max |y| over tail and cycle of the linear model on the map's grid (rows: amplitude)."""
    from swimoc.gaits.sinusoid import Sinusoid
    from swimoc.params import Params
    from swimoc.physics.external import ExternalSwimmer
    from swimoc.physics.internal import InternalSwimmer
    from swimoc.solvers import periodic_orbit

    x = np.linspace(0.0, 1.0, 41)
    out = np.full((len(amp_grid), len(eps_grid)), np.nan)
    for j, eps in enumerate(eps_grid):
        if case == "external":
            model, kw, offset = ExternalSwimmer(Params.paper(0.15, float(eps)), modes=10), {}, 0.0
        else:
            model, kw, offset = InternalSwimmer(Params.paper(0.2, float(eps)), modes=8), {"intervals": 32}, 0.3
        for i, a in enumerate(amp_grid):
            orbit = periodic_orbit(model, Sinusoid(float(a), offset=offset), **kw)
            out[i, j] = float(np.max(np.abs(orbit.tail_shape(x))))
    return out


def plot(case: str, m, out_dir: Path = OUT) -> Path:
    """Maps of the relative differences with the 1 % and 10 % contours (an Agg figure, no pyplot)."""
    from matplotlib.colors import LogNorm

    from swimoc.plotting import new_figure, savefig

    names = ["rel_dQ"] + (["rel_dphi"] if "rel_dphi" in m else [])
    fig = new_figure(5.5 * len(names), 4.2)
    axes = fig.subplots(1, len(names), squeeze=False)
    gait = "phi = A sin 2 pi t, rho = 0.15" if case == "external" else "alpha = 0.3 + A sin 2 pi t, rho = 0.2"
    for ax, name in zip(axes[0], names):
        z = np.clip(m[name].transpose("amplitude", "eps").values, 1e-6, 10.0)
        E, A = np.meshgrid(m["eps"].values, m["amplitude"].values)
        pc = ax.pcolormesh(E, A, z, norm=LogNorm(1e-5, 10.0), cmap="viridis", shading="nearest")
        cs = ax.contour(E, A, z, levels=[0.01, 0.1], colors=["w", "r"], linewidths=1.5)
        ax.clabel(cs, fmt={0.01: "1 %", 0.1: "10 %"}, fontsize=8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("eps (Machin number)")
        ax.set_ylabel("amplitude A [rad]")
        ax.set_title(f"{case}: {name.replace('rel_', 'relative error of linear ')}\n{gait}", fontsize=9)
        fig.colorbar(pc, ax=ax)
    return savefig(fig, out_dir / f"validity_{case}.png")


def write_table(maps: dict) -> Path:
    """The maps as literals in swimoc/physics/nonlinear/validity_table.py (read by validity.linear_model_error)."""
    lines = ['"""Tables of the linear model\'s relative error against the nonlinear tail (generated).',
             "",
             "Written by problems/nonlinear_validity.py from results/nonlinear/validity_*_map.nc; do not edit.",
             "``TABLES[swimmer]``: ``eps`` and ``amplitude`` grids, ``rho``, ``offset``, and per quantity a",
             "list of rows (one per amplitude) of relative errors (NaN where a solve failed);",
             "``deflection``: the linear model's max tail deflection (tail lengths) on the same grid.",
             '"""', "", "nan = float(\"nan\")", "", "TABLES = {"]
    for case, m in maps.items():
        lines.append(f"    {case!r}: {{")
        lines.append(f"        'rho': {0.15 if case == 'external' else 0.2!r}, 'offset': {0.0 if case == 'external' else 0.3!r},")
        lines.append(f"        'eps': {[float(v) for v in m['eps'].values]!r},")
        lines.append(f"        'amplitude': {[float(v) for v in m['amplitude'].values]!r},")
        lines.append(f"        'deflection': {[[float(f'{v:.4g}') for v in row] for row in m['deflection_linear'].values]!r},")
        for name in ("rel_dQ", "rel_dphi"):
            if name not in m:
                continue
            z = m[name].where(m["ok"]).transpose("amplitude", "eps").values
            rows = [[float(f"{v:.4g}") if np.isfinite(v) else "nan" for v in row] for row in z]
            text = repr(rows).replace("'nan'", "nan")
            lines.append(f"        {name[4:]!r}: {text},")
        lines.append("    },")
    lines.append("}")
    TABLE.write_text("\n".join(lines) + "\n")
    return TABLE


_MAPS: dict = {}


def _derived(case: str, out_dir: Path):
    """:func:`derive` once per atlas and run (it rewrites ``validity_<case>_map.nc``)."""
    key = (case, str(out_dir))
    if key not in _MAPS:
        _MAPS[key] = derive(case, out_dir)
    return _MAPS[key]


def _compute(case: str, args) -> Path:
    _MAPS.pop((case, str(args.out)), None)
    return run(case, args.workers, args.out)


def _case_step(case: str) -> Step:
    return Step(case, lambda args: _compute(case, args), lambda args: plot(case, _derived(case, args.out), args.out))


def _table(args) -> Path:
    """The literal table of swimoc/physics/nonlinear/validity_table.py, from the stored atlases."""
    return write_table({case: _derived(case, args.out) for case in CASES})


def _report(args) -> str:
    lines = []
    for case in CASES:
        if not (args.out / f"validity_{case}.nc").exists():
            continue
        m = _derived(case, args.out)
        for name in ("rel_dQ", "rel_dphi"):
            if name in m:
                z = m[name]
                lines.append(f"{case} {name}: min {float(z.min()):.3g}, max {float(z.max()):.3g}; "
                             f"max nonlinear error estimate {float(m['error_estimate'].max()):.2g}")
    return "\n".join(lines)


#: The script: one atlas per swimmer (stored; its maps drawn from the store), then the validity table.
SCRIPT = ProblemScript(name="nonlinear_validity", description=__doc__.splitlines()[0],
                       steps=(*(_case_step(c) for c in CASES), Step("table", None, _table)), default_out=OUT,
                       add_arguments=lambda ap: ap.add_argument("--workers", type=int, default=1),
                       report=_report)


def main(argv=None) -> int:
    """Run both atlases, derive the maps, plot, write the table; returns the exit status."""
    return SCRIPT.main(argv)


if __name__ == "__main__":
    sys.exit(main())
