"""Results as xarray Datasets (round trips through netCDF, units) and their HTML summaries."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from swimoc import ExternalSwimmer, InternalSwimmer, Params, Sinusoid, periodic_orbit
from swimoc.units import DimensionalSwimmer, unit_registry

ROOT = Path(__file__).resolve().parents[1]
MICRO = ROOT / "problems/swimmers/magnetic_microswimmer.toml"


@pytest.fixture(scope="module")
def orbit():
    return periodic_orbit(ExternalSwimmer(Params.paper(0.15, 0.4), "angle"), Sinusoid(1.0))


@pytest.fixture(scope="module")
def ocp_result():
    from swimoc.ocp import DirectCollocation, GaitOCP

    ocp = GaitOCP(swimmer="external", params=Params.paper(0.15, 0.4), objective="thrust", tau_max=2.468, nodes=6)
    return ocp.solve(DirectCollocation(intervals=12, degree=3), start="auto").raise_for_status()


def test_orbit_dataset_values_and_netcdf_round_trip(orbit, tmp_path):
    ds = orbit.to_xarray()
    assert set(ds.coords) >= {"t", "s", "component"} and ds["y"].dims == ("s", "t")
    np.testing.assert_array_equal(ds["t"].values, orbit.t)
    np.testing.assert_array_equal(ds["torque"].values, orbit.torque)
    np.testing.assert_array_equal(ds["Qdot"].values, orbit.sample("Qdot"))
    np.testing.assert_allclose(ds["y"].values, orbit.tail_shape(ds["s"].values), rtol=0, atol=1e-15)
    # the tail is clamped at the cargo and its free end is the model's 'tip' output
    assert np.abs(ds["y"].sel(s=0.0).values).max() < 1e-14
    np.testing.assert_allclose(ds["y"].sel(s=1.0).values, orbit.sample("tip"), rtol=1e-12, atol=1e-14)
    for name in ("Qx", "torque", "y", "t", "s"):
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs
    path = tmp_path / "orbit.nc"
    ds.to_netcdf(path)
    import xarray as xr

    with xr.open_dataset(path) as back:
        back.load()
    xr.testing.assert_identical(back.drop_vars("component"), ds.drop_vars("component"))
    assert json.loads(back.attrs["model"]) == json.loads(json.dumps(dict(orbit.model)))
    assert json.loads(back.attrs["dQ"]) == pytest.approx(list(orbit.dQ), abs=1e-16)


def test_orbit_dataset_in_physical_units(orbit):
    sw = DimensionalSwimmer.from_toml(MICRO).replace(frequency=sw_freq(orbit))
    nd, ds = orbit.to_xarray(), orbit.to_xarray(sw)
    L_um, f = sw.tail_length * 1e6, sw.frequency
    np.testing.assert_allclose(ds["Qx"].values, nd["Qx"].values * L_um, rtol=1e-14)
    np.testing.assert_allclose(ds["t"].values, nd["t"].values / f, rtol=1e-14)
    np.testing.assert_allclose(ds["s"].values[-1], L_um, rtol=1e-14)
    np.testing.assert_allclose(ds["phidot"].values, nd["phidot"].values * f, rtol=1e-14)
    np.testing.assert_allclose(ds["torque"].values, nd["torque"].values * sw.xi_perp * f * sw.tail_length**3 * 1e18,
                               rtol=1e-12)
    ureg = unit_registry()
    assert ureg.Quantity(1.0, ds["torque"].attrs["units"]).to("N*m").magnitude == pytest.approx(1e-18)
    assert ds["Qdot"].attrs["units"] == "um/s" and ds["t"].attrs["units"] == "s"
    block = json.loads(ds.attrs["dimensional"])
    assert block["speed"]["value"] == pytest.approx(np.linalg.norm(orbit.dQ) * L_um * f, rel=1e-12)


def sw_freq(orbit):
    """The frequency at which the micro swimmer has the orbit's eps (0.4)."""
    sw = DimensionalSwimmer.from_toml(MICRO)
    return sw.frequency * orbit.model["params"]["eps"] / sw.machin


def test_internal_orbit_dataset(tmp_path):
    orbit = periodic_orbit(InternalSwimmer(Params.paper(0.2, 0.7), "angle"), Sinusoid(0.8, 0.3), intervals=16)
    ds = orbit.to_xarray()
    np.testing.assert_array_equal(ds["alpha"].values, orbit.sample("alpha"))
    np.testing.assert_allclose(ds["y"].sel(s=1.0).values, orbit.sample("tip"), rtol=1e-12, atol=1e-14)
    ds.to_netcdf(tmp_path / "internal.nc")


def test_ocp_dataset_round_trip(ocp_result, tmp_path):
    res = ocp_result
    ds = res.to_xarray()
    np.testing.assert_array_equal(ds["tau"].values, res.samples["tau"])
    np.testing.assert_array_equal(ds["tau_knots"].values, res.tau_knots)
    np.testing.assert_allclose(ds["y"].sel(s=1.0).values, res.samples["tip"], rtol=1e-10, atol=1e-12)
    assert ds.attrs["return_status"] == res.return_status and ds.attrs["success"] == 1
    assert json.loads(ds.attrs["problem"])["tau_max"] == pytest.approx(2.468)
    path = tmp_path / "ocp.nc"
    ds.to_netcdf(path)
    import xarray as xr

    with xr.open_dataset(path) as back:
        back.load()
    xr.testing.assert_identical(back.drop_vars("component"), ds.drop_vars("component"))
    micro = DimensionalSwimmer.from_toml(MICRO)
    dim = res.to_xarray(micro.replace(frequency=micro.frequency * 0.4 / micro.machin))
    assert dim["tau"].attrs["units"] == "pN um" and "dimensional" in dim.attrs


def test_html_summaries(orbit, ocp_result):
    h = orbit._repr_html_()
    assert h.startswith("<div>") and "external swimmer" in h and f"{orbit.dQ[0]:.6g}" in h
    h = ocp_result._repr_html_()
    assert "objective thrust" in h and "success" in h and f"{ocp_result.objective_value:.6g}" in h
    assert "<script" not in h


def test_import_swimoc_stays_light():
    code = "import sys, swimoc; print(int('xarray' in sys.modules), int('pint' in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         env={"PYTHONPATH": str(ROOT), "PATH": ""}, check=True)
    assert out.stdout.split() == ["0", "0"]


def test_plan_dataset_and_html(tmp_path):
    from swimoc.planning import orbit_cycle_map, plan

    P = Params.paper(0.2, 0.7)
    pl = plan("internal", P, (-1.5, 0.4), cycle_map=orbit_cycle_map(P, "internal", sizes=(5, 7), check_points=0))
    ds = pl.to_xarray()
    np.testing.assert_array_equal(np.column_stack([ds["x"], ds["y"], ds["phi"]]), pl.predicted_path)
    assert ds.sizes["t"] == pl.cycles + 1 and ds.sizes["cycle"] == pl.cycles
    np.testing.assert_array_equal(ds["gait"].values, pl.gait_per_cycle())
    assert [int((ds["run"] == i).sum()) for i in range(len(pl.runs))] == [r.cycles for r in pl.runs]
    assert json.loads(ds.attrs["schedule"]) == json.loads(json.dumps(pl.schedule))
    ds.to_netcdf(tmp_path / "plan.nc")
    with pytest.raises(ValueError, match="computed with eps"):
        pl.to_xarray(DimensionalSwimmer.from_toml(MICRO))  # another swimmer's scales: refused
    micro = DimensionalSwimmer.from_toml(MICRO)
    sw = micro.replace(cargo_radius=0.2 * micro.tail_length, frequency=micro.frequency * 0.7 / micro.machin)
    dim = pl.to_xarray(sw)
    np.testing.assert_allclose(dim["x"].values, ds["x"].values * sw.tail_length * 1e6, rtol=1e-14)
    np.testing.assert_allclose(dim["t"].values[1], 1.0 / sw.frequency, rtol=1e-14)
    assert dim["x"].attrs["units"] == "um" and dim["t"].attrs["units"] == "s"
    h = pl._repr_html_()
    assert "Plan: internal swimmer" in h and str(pl.cycles) in h
