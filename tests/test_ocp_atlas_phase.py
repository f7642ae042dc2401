"""The optimal-gain atlas on the physical default (``[ocp].method = "phase"``) and the lateral statement.

Cheap checks only (no NLP): the definition keys, the monotonicity flags and
notes along a line, and that every rate-limited external lateral result says
the unregularised lateral problem has no optimum.  The NLP invariant "more
torque never hurts" is tests/test_ocp_physical.py::test_more_torque_never_hurts.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from swimoc import Params
from swimoc.atlas.definition import parse_definition
from swimoc.atlas.optimal import _monotone, _note
from swimoc.ocp import GaitOCP
from swimoc.ocp.options import DirectCollocation, TorqueRate
from swimoc.ocp.result import LATERAL_ILL_POSED, _rate_limited_statement

ROOT = Path(__file__).resolve().parents[1]


def test_shipped_definition_uses_the_physical_method():
    d = parse_definition(tomllib.loads((ROOT / "problems/atlases/external_optimal_gain.toml").read_text()))
    assert d.ocp.method == "phase" and d.ocp.strokes >= 2 and d.ocp.per_phase >= 4


def test_unknown_method_names_the_key():
    data = tomllib.loads((ROOT / "problems/atlases/external_optimal_gain.toml").read_text())
    data["ocp"]["method"] = "shooting"
    with pytest.raises(ValueError, match=r"\[ocp\]\.method"):
        parse_definition(data)


def test_monotone_flags_and_notes():
    first = {"opt_objective": 1.0, "gain": 2.0}
    flags = _monotone({"tau_max": 1.0}, first, None)
    assert math.isnan(flags["opt_monotone"]) and math.isnan(flags["gain_monotone"])
    prev = {"tau_max": 1.0, "objective": 1.0, "gain": 2.0}
    up = {"opt_objective": 1.5, "gain": 1.8}
    up.update(_monotone({"tau_max": 2.0}, up, prev))
    assert up["opt_monotone"] == 1.0 and up["gain_monotone"] == 0.0
    note = _note(up)
    assert "best sinusoid grew faster" in note and "_prev_gain" not in up
    down = {"opt_objective": 0.9, "gain": 1.9}
    down.update(_monotone({"tau_max": 2.0}, down, prev))
    assert down["opt_monotone"] == 0.0 and "poorer local optimum" in _note(down)
    # a neighbour at a *larger* bound is not compared
    assert math.isnan(_monotone({"tau_max": 0.5}, dict(first), prev)["opt_monotone"])


def test_rate_limited_lateral_says_the_unregularised_problem_has_no_optimum():
    p = Params.paper(0.15, 0.4)
    lat = GaitOCP("external", p, "lateral", tau_max=2.0, nodes=3, torque_rate=TorqueRate(ramp=0.05))
    assert LATERAL_ILL_POSED in _rate_limited_statement(lat, DirectCollocation())
    thrust = GaitOCP("external", p, "thrust", tau_max=2.0, nodes=3, torque_rate=TorqueRate(ramp=0.05))
    assert LATERAL_ILL_POSED not in _rate_limited_statement(thrust, DirectCollocation())


def test_lateral_headline_is_the_stated_bandwidth_problem_with_its_convergence_table(tmp_path):
    """The lateral product: solved at an explicitly stated actuator limit, its convergence table the bandwidth
    study (objective against the limit), its statement says BANDWIDTH-LIMITED and quotes the growth; the table
    row says 'bandwidth limit'.  The shipped study grows at every step (no unregularised optimum)."""
    import json

    from swimoc.products.ocp_bandwidth import attach_bandwidth
    from swimoc.products.ocp_table import table_row

    shipped = json.loads((ROOT / "results/external_lateral/bandwidth.json").read_text())
    J = [r["objective"] for r in shipped["rows"] if r["success"]]
    assert len(J) >= 4 and all(b > a for a, b in zip(J, J[1:])) and shipped["unregularised_well_posed"] is False
    study = {"rows": [{"ramp": 0.1, "intervals": 40, "success": True, "objective": 0.009, "iterations": 11},
                      {"ramp": 0.05, "intervals": 40, "success": True, "objective": 0.011, "iterations": 12},
                      {"ramp": 0.02, "intervals": 100, "success": False, "objective": float("nan"), "iterations": 1}],
             "unregularised_well_posed": False}
    (tmp_path / "bandwidth.json").write_text(json.dumps(study))
    p = Params.paper(0.15, 0.4)
    prob = GaitOCP("external", p, "lateral", tau_max=2.0, nodes=3, sense=1, torque_rate=TorqueRate(ramp=0.05))
    res = prob.solve(DirectCollocation(intervals=16), start="modulated", refine=False)
    assert res.success, res.message
    out = attach_bandwidth(res, tmp_path / "bandwidth.json")
    d = out.to_dict()
    assert "BANDWIDTH-LIMITED" in d["problem_solved"] and "no optimum" in d["problem_solved"]
    assert "+22.2 %" in d["problem_solved"] and ">= 0.05 of the period" in d["problem_solved"]
    assert [(r["regularisation"], r["intervals"]) for r in d["convergence"]] == [
        ("ramp 0.1 (actuator)", 40), ("ramp 0.05 (actuator)", 40)]
    assert isinstance(d["stable"], bool)
    assert table_row(d)[-1].startswith("bandwidth limit (actuator)")
    # no study: unchanged, with a warning
    assert "no bandwidth study" in attach_bandwidth(res, tmp_path / "missing.json").warnings[-1]


def test_shipped_optimal_gain_atlas_is_monotone_in_the_torque_bound():
    """The regenerated atlas covers tau_max in {0.5, 1, 2, 4}, every point solved, and along every eps line
    the optimum (and its re-simulation) does not decrease as the bound grows; where the gain falls, opt_note
    says the best sinusoid grew faster (issue #8)."""
    import numpy as np
    import xarray as xr

    with xr.open_dataset(ROOT / "results/atlases/external_optimal_gain.nc") as d:
        assert set([0.5, 1.0, 2.0, 4.0]) <= set(float(v) for v in d["tau_max"].values)
        assert int(d.attrs["points_failed"]) == 0 and np.all(d["status"].values == 1)
        for var in ("opt_objective", "opt_resim_objective"):
            v = d[var].transpose("eps", "tau_max").values
            assert np.all(np.diff(v, axis=1) > 0), (var, v)
        mono = d["opt_monotone"].values
        assert np.all(mono[np.isfinite(mono)] == 1.0)
        g, notes = d["gain_monotone"].values, d["opt_note"].values
        for flag, note in zip(g.ravel(), notes.ravel()):
            assert (flag == 0.0) == ("best sinusoid grew faster" in str(note))
        assert "no torque-rate limit and no regularisation" in str(d["opt_problem"].values.ravel()[0])
