"""The optimisation products: ocp_script (solve -> store -> draw -> table), failures, redraw, the moved CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.products import Step, load_arrays
from swimoc.products.ocp_report import ocp_script

P = Params.paper(0.15, 0.4)
TINY = ["--ramp", "0.05", "--intervals", "20", "--modes", "4", "--start", "square2"]
FIGURES = ("gait.png", "motility.png", "trajectory.png", "snapshots.png")


def _thrust(modes: int) -> GaitOCP:
    return GaitOCP("external", P, "thrust", tau_max=2.468, nodes=modes)


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """One tiny rate-limited thrust optimum run through the script framework."""
    root = tmp_path_factory.mktemp("results")
    calls = []

    def study(opts):
        calls.append(opts.out)
        return opts.out / "study.json"

    script = ocp_script("external_thrust", _thrust, "test", results_root=root,
                        studies=(Step("study", study, None),))
    code = script.main(TINY + ["--no-study"])
    return root, code, calls


def test_script_stores_draws_and_tabulates(solved):
    root, code, calls = solved
    assert code == 0
    assert calls == []  # --no-study skipped the study
    out = root / "external_thrust"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["name"] == "external_thrust"
    assert summary["problem"]["torque_rate"]["ramp"] == 0.05  # the stated rate limit is part of the result
    for f in FIGURES:
        assert (out / f).stat().st_size > 10_000, f
    arrays, meta = load_arrays(out / "optimal_gait.npz")
    # the stored map is the first-order velocity field of the external swimmer at phi = 0: V = (V1, 0)
    # by the mirror symmetry phi -> -phi (V2 odd in phi)
    i0 = int(np.argmin(abs(arrays["map_y"])))
    assert arrays["map_y"][i0] == pytest.approx(0.0, abs=1e-12)
    V = arrays["map_V"]  # (2, samples)
    assert V[1, i0] == pytest.approx(0.0, abs=1e-12) and abs(V[0, i0]) > 1e-3
    assert np.allclose(V[1, ::-1], -V[1], atol=1e-12) and np.allclose(V[0, ::-1], V[0], atol=1e-12)
    assert "map_W" not in arrays  # the external swimmer has no rotation map
    # the stored re-simulated optimum is a periodic orbit whose displacement is the summary's
    dq = arrays["opt_Q"][:, -1] - arrays["opt_Q"][:, 0]
    assert np.allclose(dq, summary["resimulated"]["dQ"], rtol=1e-6, atol=1e-9)
    table = (root / "ocp_table.md").read_text()
    row = next(line for line in table.splitlines() if line.startswith("| external_thrust |"))
    assert f"{summary['objective_value']:.4g}" in row and "rate limit" in row


def test_plot_only_redraws_from_the_store(solved):
    root, _, _ = solved
    out = root / "external_thrust"
    for f in FIGURES:
        (out / f).unlink()
    assert ocp_script("external_thrust", _thrust, "test", results_root=root).main(["--plot-only"]) == 0
    assert all((out / f).exists() for f in FIGURES)


def test_failed_solve_exits_1_and_is_tabulated_as_a_failure(tmp_path, capsys):
    def infeasible(modes):
        return GaitOCP("external", P, "thrust", tau_max=2.0, phi_max=0.05, phi_mean=0.3, nodes=modes)

    script = ocp_script("external_thrust", infeasible, "test", results_root=tmp_path)
    code = script.main(["--ramp", "0.05", "--intervals", "16", "--modes", "4", "--start", "square1"])
    assert code == 1
    assert "failed" in capsys.readouterr().err
    out = tmp_path / "external_thrust"
    assert json.loads((out / "summary.json").read_text())["success"] is False
    assert not (out / "optimal_gait.npz").exists()  # no answer stored for a failure
    assert "FAILED" in (tmp_path / "ocp_table.md").read_text()


def test_old_cli_module_forwards_with_a_deprecation_warning():
    import swimoc.ocp.cli as old
    from swimoc.products import ocp_cli

    with pytest.warns(DeprecationWarning, match="swimoc.products.ocp_cli"):
        assert old.run_optimize is ocp_cli.run_optimize
    from swimoc.registry import reference_torque

    assert old.reference_torque is reference_torque


def test_table_row_of_the_angle_formulation_says_how_it_is_realised():
    """The internal (angle-formulation) rows: stable under the servo, the open-loop verdict beside it."""
    from pathlib import Path

    from swimoc.products.ocp_table import table_row
    from swimoc.products.store import read_json

    s = read_json(Path(__file__).resolve().parents[1] / "results" / "internal_turn" / "summary.json")
    row = table_row(s)
    ol = s["open_loop_stability"]
    assert row[15].startswith(f"{s['stable']} (servo); open-loop torque: {ol['stable']}")
    assert "|alpha| <= 1.2" in row[16] and "pieces" in row[8]


def test_script_options_change_only_the_physical_method_fields_they_name(tmp_path):
    """``--strokes``/``--pieces``/``--max-pieces`` of a problems/ OCP script replace those fields of the
    swimmer family's physical method and nothing else; without them the family default (None) is used, and a
    stated torque-rate limit keeps the rate-limited transcription."""
    from dataclasses import replace

    from swimoc import Params
    from swimoc.ocp import GaitOCP
    from swimoc.ocp.options import DirectCollocation, TorqueRate
    from swimoc.products.ocp_report import OCPScriptOptions
    from swimoc.registry import reference_torque

    p = Params.paper(0.2, 0.7)

    def build(modes):
        return GaitOCP("internal", p, "turn", tau_max=reference_torque("internal", p), nodes=modes)

    opts = OCPScriptOptions(out=tmp_path, name="x", build=build, modes=4)
    pr = opts.problem()
    assert opts.method(pr) is None
    m = replace(opts, strokes=2, pieces=8, max_pieces=96).method(pr)
    assert (m.strokes, m.pieces, m.max_pieces) == (2, 8, 96)
    d = pr.physical_method()
    assert replace(m, strokes=d.strokes, pieces=d.pieces, max_pieces=d.max_pieces) == d
    assert replace(opts, pieces=6).method(pr) == replace(pr.physical_method(), pieces=6)
    rl = replace(opts, ramp=0.05, strokes=3)
    assert rl.problem().torque_rate == TorqueRate(ramp=0.05)
    assert isinstance(rl.method(rl.problem()), DirectCollocation)
