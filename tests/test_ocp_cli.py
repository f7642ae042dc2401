"""``swimoc optimize`` through :func:`swimoc.products.ocp_cli.run_optimize` (JSON keys, exit codes)."""

from __future__ import annotations

import argparse
import json

import pytest

from swimoc.products.ocp_cli import add_optimize_parser, run_optimize


@pytest.fixture(scope="module")
def parser():
    ap = argparse.ArgumentParser(prog="swimoc")
    sub = ap.add_subparsers(dest="command", required=True)
    add_optimize_parser(sub)
    return ap


def _run(parser, argv, capsys):
    args = parser.parse_args(["optimize"] + argv)
    code = run_optimize(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_json_success(parser, capsys, tmp_path):
    code, out, err = _run(parser, ["external", "--objective", "thrust", "--rho", "0.15", "--eps", "0.4",
                                   "--torque-max", "2.468", "--ramp", "0.05", "--intervals", "20", "--nodes", "4",
                                   "--start", "square2", "--json", "--out", str(tmp_path), "--no-figures"], capsys)
    assert code == 0, err
    d = json.loads(out)  # exactly one JSON object on stdout
    assert out.strip().count("\n") == 0
    for key in ("success", "return_status", "objective_value", "dQ", "dphi", "torque_max", "resimulated",
                "first_order", "baseline", "ratio_vs_baseline", "iterations", "wall_s"):
        assert key in d
    for key in ("dQ", "dphi"):
        assert key in d["resimulated"] and key in d["first_order"] and key in d["baseline"]
    assert "gait" in d["baseline"]
    assert d["success"] is True and d["ratio_vs_baseline"] > 1.2
    assert (tmp_path / "summary.json").exists() and (tmp_path / "optimal_gait.npz").exists()
    from swimoc.provenance import provenance

    commit = provenance()["git_commit"]  # the same block in stdout, summary.json and the npz side-car
    assert d["provenance"]["git_commit"] == commit
    assert json.loads((tmp_path / "summary.json").read_text())["provenance"]["git_commit"] == commit
    assert json.loads((tmp_path / "optimal_gait.json").read_text())["provenance"]["git_commit"] == commit


def test_failed_solve_exit_1(parser, capsys):
    code, out, err = _run(parser, ["external", "--torque-max", "2", "--phi-max", "0.05", "--phi-mean", "0.3",
                                   "--ramp", "0.05", "--intervals", "16", "--nodes", "4", "--start", "square1",
                                   "--json"], capsys)
    assert code == 1
    d = json.loads(out)
    assert d["success"] is False
    assert "Infeasible" in d["return_status"]
    assert d["return_status"] in err


@pytest.mark.parametrize("argv", [
    ["external", "--rho", "0"],
    ["external", "--rho", "-1"],
    ["external", "--eps", "0"],
    ["external", "--torque-max", "0"],
    ["external", "--torque-max", "-2"],
    ["external", "--rho", "nan"],
    ["internal", "--objective", "lateral"],
    ["external", "--objective", "turn"],
    ["internal", "--alpha-max", "1.5708"],
    ["internal", "--alpha-max", "2"],
    ["external", "--alpha-max", "1.0"],
    ["internal", "--phi-max", "1.0"],
    ["external", "--start", "nonsense"],
])
def test_bad_input_exit_2(parser, capsys, argv):
    code, out, err = _run(parser, argv + ["--torque-max", "1"] if "--torque-max" not in argv else argv, capsys)
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and "error" in err


def test_tiny_tau_bound_default_problem(parser, capsys):
    """``--tau-bound 1e-9`` on the default (physical) problem: success, and the reported and re-simulated
    torque peaks hold the bound (this command once reported success with 11x the bound and a ratio of
    99.8); the ratio to the best sinusoid is the O(1) small-torque limit."""
    code, out, err = _run(parser, ["external", "--objective", "thrust", "--tau-bound", "1e-9", "--strokes", "2",
                                   "--per-phase", "4", "--modes", "3", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["success"] is True and d["return_status"] == "Solve_Succeeded"
    assert d["tau_bound"] == 1e-9 and "no regularisation" in d["problem_solved"]
    assert d["torque_peak"] <= 1e-9 * (1 + 1e-9)
    assert d["resimulated"]["torque_peak"] <= 1e-9 * (1 + 1e-3) and d["resimulated"]["bound_excess"] <= 1e-3
    assert 1.8 < d["ratio_vs_baseline"] < 2.1 and 1.8 < d["ratio_vs_baseline_resimulated"] < 2.1


def test_angle_formulation_selects_the_physical_problem(parser, capsys):
    """``optimize internal --formulation angle`` solves the physical problem in the angle formulation (it
    once fell back silently to the rate-limited torque transcription); with --ramp or --start it is refused."""
    from swimoc.ocp.options import PhaseCollocation
    from swimoc.products.ocp_cli import _build

    problem, method = _build(parser.parse_args(["optimize", "internal", "--formulation", "angle"]))
    assert isinstance(method, PhaseCollocation) and method.formulation == "angle"
    assert problem.torque_rate is None
    for extra in (["--ramp", "0.05"], ["--start", "square1"]):
        code, out, err = _run(parser, ["internal", "--formulation", "angle"] + extra, capsys)
        assert code == 2 and out == "" and "--formulation angle" in err and len(err.strip().splitlines()) == 1
