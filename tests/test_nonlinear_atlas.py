"""Atlas hook for the tail model (issue #12): `model` fixed or as a string axis; nonlinear points carry an error estimate."""

import numpy as np
import pytest

from swimoc.atlas import RunOptions, parse_definition, run_sweep

BASE = {
    "atlas": {"name": "nl", "swimmer": "external", "evaluators": ["orbit"]},
    "physics": {"rho": 0.15, "eps": 2.0},
    "gait": {"family": "sinusoid", "amplitude": 1.0},
    "resolution": {"nodes": 5, "intervals": 12},
}


def test_model_axis_runs_both_models_and_keeps_linear_hashes():
    linear = parse_definition(BASE)
    explicit = parse_definition({**BASE, "atlas": {**BASE["atlas"], "model": "linear"}})
    assert linear.hash == explicit.hash and "model" not in linear.to_dict()["atlas"]
    defn = parse_definition({**BASE, "gait": {"family": "sinusoid"},
                             "axes": {"model": ["linear", "nonlinear"], "amplitude": [0.5, 1.0]}})
    assert defn.model is None and defn.axis("model").is_string


def test_model_axis_sweep(tmp_path):
    defn = parse_definition({**BASE, "gait": {"family": "sinusoid"},
                             "axes": {"model": ["linear", "nonlinear"], "amplitude": [0.5, 1.0]}})
    run_sweep(defn, tmp_path / "nl.nc", RunOptions(workers=0, progress=False))
    import xarray as xr

    ds = xr.open_dataset(tmp_path / "nl.nc")
    assert list(ds["model"].values) == ["linear", "nonlinear"]
    assert int((ds["status"] != 1).sum()) == 0
    lin, nl = ds["dQ_x"].sel(model="linear").values, ds["dQ_x"].sel(model="nonlinear").values
    assert np.all(np.abs(nl - lin) < 0.3 * np.abs(lin))  # eps = 2: close but different
    assert np.all(np.isnan(ds["error_estimate"].sel(model="linear").values))
    est = ds["error_estimate"].sel(model="nonlinear").values
    assert np.all((est > 0) & (est < 1e-2))  # 5 modes, 12 intervals (vs 3 modes, 8 intervals)
    ds.close()


@pytest.mark.parametrize("bad, match", [({"model": "nonlinear", "evaluators": ["first_order"]}, "evaluator 'orbit'"),
                                        ({"model": "quadratic"}, "model")])
def test_bad_model_is_rejected(bad, match):
    with pytest.raises(ValueError, match=match):
        parse_definition({**BASE, "atlas": {**BASE["atlas"], **bad}})
