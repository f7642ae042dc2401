"""The command line: JSON contract, readable output, errors and exit codes."""

import json
import subprocess
import sys

import numpy as np
import pytest

from swimoc.cli import main

EXTERNAL_KEYS = {"dQ", "dphi", "dQ_first_order", "torque_max", "nodes"}


def _run_json(capsys, argv):
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 0, err
    lines = [ln for ln in out.splitlines() if ln.strip()]
    assert len(lines) == 1  # exactly one JSON object on stdout
    return json.loads(lines[0])


def test_simulate_external_json(capsys):
    d = _run_json(capsys, ["simulate", "external", "--rho", "0.15", "--eps", "0.4",
                           "--gait", "sine:amplitude=1", "--json"])
    assert EXTERNAL_KEYS <= set(d)
    assert d["nodes"] == 10 and d["dphi"] == 0.0
    assert d["dQ"][0] < 0 and abs(d["dQ"][1]) < 1e-14
    assert d["dQ"][0] == pytest.approx(d["dQ_first_order"][0], rel=0.05)
    assert d["torque_max"] > 0


def test_simulate_external_torque_and_nodes(capsys):
    d = _run_json(capsys, ["simulate", "external", "--rho", "0.15", "--eps", "0.4", "--drive", "torque",
                           "--gait", "sine:amplitude=2.5", "--nodes", "12", "--json"])
    assert d["nodes"] == d["modes"] == 12
    assert d["torque_max"] == pytest.approx(2.5, rel=1e-6)  # of the given tau~
    new = _run_json(capsys, ["simulate", "external", "--rho", "0.15", "--eps", "0.4", "--drive", "torque",
                             "--gait", "sine:amplitude=2.5", "--modes", "12", "--json"])
    assert new["dQ"] == d["dQ"]  # --nodes is an alias of --modes
    assert d["dQ"][0] == pytest.approx(d["dQ_first_order"][0], rel=0.05)


def test_refining_nodes_converges(capsys):
    vals = []
    for n in ("4", "8", "12"):
        d = _run_json(capsys, ["simulate", "external", "--rho", "0.15", "--eps", "0.4",
                               "--gait", "expr:1.5*sin(2*pi*t + 0.5*cos(2*pi*t))", "--nodes", n, "--json"])
        vals.append(np.array(d["dQ"]))
    assert np.linalg.norm(vals[2] - vals[1]) < 0.01 * np.linalg.norm(vals[1] - vals[0])


def test_simulate_readable_summary(capsys):
    assert main(["simulate", "external", "--rho", "0.15", "--eps", "0.4", "--gait", "sine:amplitude=1"]) == 0
    out = capsys.readouterr().out
    assert "dQ" in out and "first order" in out and "{" not in out.splitlines()[0]


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--rho", "0", "--eps", "0.4", "--gait", "sine:amplitude=1"], "rho"),
        (["--rho", "0.1", "--eps", "-1", "--gait", "sine:amplitude=1"], "eps"),
        (["--rho", "0.1", "--eps", "0.4", "--gait", "expr:t"], "periodic"),
        (["--rho", "0.1", "--eps", "0.4", "--gait", "expr:__import__('os')"], "not allowed"),
        (["--rho", "0.1", "--eps", "0.4", "--gait", "wave:amplitude=1"], "kind"),
        (["--rho", "0.1", "--eps", "0.4", "--gait", "file:/nonexistent.csv"], "nonexistent"),
        (["--rho", "0.1", "--eps", "0.4", "--gait", "sine:amplitude=1", "--nodes", "1"], "nodes"),
        (["--rho", "0.1", "--eps", "0.4", "--drive", "torque", "--gait", "sine:amplitude=1,offset=1"], "tau"),
    ],
)
def test_bad_input_one_line_error_exit_2(capsys, argv, match):
    rc = main(["simulate", "external", *argv])
    out, err = capsys.readouterr()
    assert rc == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and match in err


def test_python_dash_m_entry_point():
    r = subprocess.run([sys.executable, "-m", "swimoc", "simulate", "external", "--rho", "0.15", "--eps", "0.4",
                        "--gait", "sine:amplitude=1", "--json"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert set(json.loads(r.stdout)) >= EXTERNAL_KEYS
