"""The products layer: the one store (npz/netCDF + JSON side-car, one provenance block), the script framework,
and atlas figures drawn without pyplot."""

import subprocess
import sys

import numpy as np
import pytest

from swimoc import Sinusoid
from swimoc.products import ProblemScript, Step, StepFailed, load_arrays, read_sidecar, save_arrays
from swimoc.provenance import provenance

PROV_KEYS = set(provenance())


def test_store_roundtrip_with_one_provenance_block(tmp_path):
    t = np.linspace(0.0, 1.0, 7)
    path = save_arrays(tmp_path / "orbit", {"t": t, "name": np.array("phi")}, {"rho": 0.15, "nested": {"a": np.int64(3)}})
    assert path.suffix == ".npz" and path.with_suffix(".json").exists()
    arrays, meta = load_arrays(path)
    np.testing.assert_array_equal(arrays["t"], t)
    assert arrays["name"].item() == "phi" and meta["rho"] == 0.15 and meta["nested"] == {"a": 3}
    text = path.with_suffix(".json").read_text()
    assert text.count('"provenance"') == 1 and set(meta["provenance"]) == PROV_KEYS
    assert list(meta)[0] == "provenance"


def test_store_refuses_what_only_pickle_could_store(tmp_path):
    with pytest.raises(ValueError, match="'bad'.*object"):
        save_arrays(tmp_path / "x", {"bad": np.array([{"a": 1}], dtype=object)})
    assert not (tmp_path / "x.npz").exists()


def test_atlas_netcdf_has_a_json_sidecar_with_the_same_provenance(tiny_toml, tmp_path):
    from swimoc.atlas import load_definition, open_atlas, run_sweep
    from swimoc.atlas.runner import RunOptions
    from swimoc.theory.external import dQ_first_order

    defn = load_definition(tiny_toml)
    nc = tmp_path / "tiny.nc"
    assert run_sweep(defn, nc, RunOptions(workers=0, progress=False)).complete
    ds = open_atlas(nc)
    side = read_sidecar(nc)
    assert side["definition_hash"] == defn.hash == ds.attrs["definition_hash"]
    assert side["points"]["ok"] == 6 and side["provenance"]["git_commit"] == ds.attrs["provenance_git_commit"]
    assert set(side["provenance"]) == PROV_KEYS
    # the stored numbers against an independent quadrature (Stokes area formula, not the closed form stored)
    from swimoc.params import Params

    p = Params.paper(0.15, 0.4)
    for off in (0.0, 0.5):
        for a in (0.5, 1.0, 1.5):
            ref = dQ_first_order(p, Sinusoid(a, off), method="area", n=4096)
            got = float(ds["dQ_x_fo"].sel(offset=off, amplitude=a))
            assert got == pytest.approx(ref[0], rel=1e-6)


def test_atlas_figures_use_no_pyplot_and_keep_the_backend(tiny_toml, tmp_path):
    code = f"""
import sys, matplotlib
raw = lambda: dict.__getitem__(matplotlib.rcParams, 'backend')  # get_backend() would import pyplot
backend = raw()
from swimoc.atlas import load_definition, open_atlas, run_sweep
from swimoc.atlas.runner import RunOptions
from swimoc.plotting.atlas import plot_default
defn = load_definition({str(tiny_toml)!r})
run_sweep(defn, {str(tmp_path / 'a.nc')!r}, RunOptions(workers=0, progress=False))
paths = plot_default(open_atlas({str(tmp_path / 'a.nc')!r}), defn, {str(tmp_path)!r}, 'a')
print(len(paths), 'matplotlib.pyplot' in sys.modules, raw() == backend)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    n, pyplot, same = out.stdout.split()
    assert int(n) >= 2 and pyplot == "False" and same == "True"
    assert all(p.stat().st_size > 1000 for p in tmp_path.glob("a_*.png"))


def _script(tmp_path, calls, fail=None):
    def compute(opts):
        calls.append(("compute", opts.scale))
        if fail == "solver":
            raise StepFailed("IPOPT: Infeasible_Problem_Detected")
        if opts.scale <= 0:
            raise ValueError("scale must be > 0, got -1.0")
        return save_arrays(opts.out / "data", {"y": opts.scale * np.arange(3.0)}, {"scale": opts.scale})

    def plot(opts):
        arrays, meta = load_arrays(opts.out / "data")
        calls.append(("plot", float(arrays["y"][-1]), meta["scale"]))
        return opts.out / "data.png"

    return ProblemScript(name="demo", description="a test script", steps=(Step("data", compute, plot),
                                                                           Step("table", compute=None, plot=None)),
                         default_out=tmp_path, add_arguments=lambda ap: ap.add_argument("--scale", type=float,
                                                                                         default=2.0))


def test_script_framework_compute_store_plot(tmp_path, capsys):
    calls = []
    s = _script(tmp_path, calls)
    assert s.main(["--out", str(tmp_path)]) == 0
    assert calls == [("compute", 2.0), ("plot", 4.0, 2.0)]
    calls.clear()
    assert s.main(["--out", str(tmp_path), "--plot-only", "--scale", "9"]) == 0  # drawn from the store only
    assert calls == [("plot", 4.0, 2.0)]
    err = capsys.readouterr().err
    assert "[demo] data: computed ->" in err and "[demo] data: drawn ->" in err


def test_script_framework_exit_statuses(tmp_path, capsys):
    calls = []
    assert _script(tmp_path, calls, fail="solver").main(["--out", str(tmp_path)]) == 1
    assert _script(tmp_path, calls).main(["--out", str(tmp_path), "--scale", "-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-2] == "demo: failed: IPOPT: Infeasible_Problem_Detected"
    assert err[-1] == "demo: error: scale must be > 0, got -1.0"
    with pytest.raises(SystemExit) as exc:
        _script(tmp_path, calls).main(["--only", "nope"])
    assert exc.value.code == 2
    with pytest.raises(ValueError, match="distinct"):
        ProblemScript(name="x", description="", steps=(Step("a"), Step("a")), default_out=tmp_path)


def test_stored_text_report_prints_the_table_a_step_wrote(tmp_path, capsys):
    from swimoc.products import stored_text_report

    def compute(opts):
        (opts.out / "table.md").write_text("| a | b |\n|---|---|\n| 1 | 2 |\n")
        return opts.out / "table.md"

    script = ProblemScript(name="tab", description="", steps=(Step("table", compute, None),), default_out=tmp_path,
                           report=stored_text_report("table.md"))
    assert stored_text_report("table.md")(type("O", (), {"out": tmp_path})()) == ""  # nothing stored yet
    assert script.main(["--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out.strip().splitlines() == ["| a | b |", "|---|---|", "| 1 | 2 |"]
