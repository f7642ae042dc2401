"""Bounded resources: atlas budget before allocation, bounded axes, chunks, specs (issue #10, item 3)."""

from __future__ import annotations

import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from swimoc.atlas.budget import (MAX_AXIS_VALUES, BudgetExceeded, Limits, check, default_limits, estimate)
from swimoc.atlas.definition import load_definition, parse_definition
from swimoc.cli import main

ROOT = Path(__file__).resolve().parents[1]

HUGE = """
[atlas]
name = "huge"
swimmer = "external"
evaluators = ["first_order", "orbit"]
[physics]
rho = 0.15
[gait]
family = "sinusoid"
[axes]
eps = { start = 0.05, stop = 5.0, num = 31623, spacing = "log" }
amplitude = { start = 0.05, stop = 10.5, num = NUM }
"""


def test_huge_atlas_refused_within_a_second(tmp_path, capsys):
    """The issue's 31623 x 31623 grid: refused with the estimate in well under a second, nothing written."""
    toml = tmp_path / "huge.toml"
    toml.write_text(HUGE.replace("NUM", "31623"))
    main(["atlas", "info", str(tmp_path / "none.nc")])  # warm the imports (the limit is on the check itself)
    capsys.readouterr()
    t0 = time.perf_counter()
    rc = main(["atlas", "run", str(toml), "--out", str(tmp_path / "out" / "huge.nc"), "--workers", "0"])
    wall = time.perf_counter() - t0
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and wall < 1.0, wall
    assert len(err) == 1 and err[0].startswith("swimoc: error: sweep 'huge' refused: memory ~")
    assert "1,000,014,129 points" in err[0] and "--force" in err[0]
    assert not (tmp_path / "out").exists()
    rc = main(["atlas", "info", str(toml), "--out", str(tmp_path / "huge.nc")])  # info would allocate too
    assert rc == 2 and "refused" in capsys.readouterr().err


def test_axis_typo_refused_before_allocation():
    for spec in ('{ start = 0.05, stop = 10.5, num = 1000000000000 }', '{ start = 0.0, stop = 1.0, step = 1e-300 }',
                 '{ start = 0.0, stop = 1.0, step = 5e-324 }'):
        data = tomllib.loads(HUGE.replace("{ start = 0.05, stop = 10.5, num = NUM }", spec))
        t0 = time.perf_counter()
        with pytest.raises(ValueError, match=f"more than {MAX_AXIS_VALUES:,}"):
            parse_definition(data)
        assert time.perf_counter() - t0 < 0.5


def test_force_and_limits():
    defn = parse_definition(tomllib.loads(HUGE.replace("31623", "40").replace("NUM", "50")))
    est = check(defn, 2)
    assert est.points == 2000 and est.chunks == len(defn.chunks())
    with pytest.raises(BudgetExceeded, match="memory") as info:
        check(defn, 2, limits=Limits(memory=1.0))
    assert info.value.estimate.points == 2000
    assert check(defn, 2, force=True, limits=Limits(memory=1.0)).points == 2000
    with pytest.raises(BudgetExceeded, match="time"):
        check(defn, 1, limits=Limits(memory=1e12, time=1.0))
    assert default_limits().memory <= 4 * 1024**3


def test_chunk_points_bounded():
    data = tomllib.loads(HUGE.replace("31623", "4").replace("NUM", "5"))
    data["run"] = {"chunk_points": 10_000_000}
    with pytest.raises(ValueError, match="chunk_points"):
        check(parse_definition(data), 1, force=True)


@pytest.mark.parametrize("name", ["external_sinusoid_eps", "external_modulated_lateral", "internal_offset_rotation",
                                  "external_optimal_gain"])
def test_estimate_errs_high_against_the_stored_atlases(name):
    """The time model is at or above the measured per-point wall time of each stored atlas (and the memory
    estimate above the assembled arrays), without being absurdly high; the shipped sweeps pass the budget."""
    from swimoc.atlas.store import open_atlas

    defn = load_definition(ROOT / "problems" / "atlases" / f"{name}.toml")
    nc = ROOT / "results" / "atlases" / f"{name}.nc"
    if not nc.exists():
        pytest.skip(f"{nc} not generated")
    ds = open_atlas(nc)
    if ds.attrs.get("definition_hash") != defn.hash:
        pytest.skip("stored atlas of another definition")
    est = check(defn, 1)
    wall = ds["wall_s"].values
    ok = ds["status"].values == 1
    measured = float(np.nanmean(wall[ok])) if ok.any() else float(np.nanmean(wall))
    per_point = est.time / est.points
    assert measured <= per_point <= 30 * measured, (measured, per_point)
    assert est.memory >= ds.nbytes


def test_spec_and_expression_sizes_bounded(capsys):
    from swimoc.gaits import parse_gait_spec

    group = "(" + "+".join(["t"] * 90) + ")"
    cases = {"expr:" + "*".join([group] * 30): "too large",  # 30 x 179 syntax nodes, depth ~ 120
             "expr:" + "-" * 300 + "t": "deeply nested",
             "fourier:cos=" + ";".join(["0.1"] * 20_000): "more than 10000",
             "sine:amplitude=" + "1" * 200_000: "too long",
             "transform:scale=2|" * 20 + "sine:amplitude=1": "nested transforms"}
    for spec, match in cases.items():
        with pytest.raises(ValueError, match=match):
            parse_gait_spec(spec)
        rc = main(["simulate", "external", "--rho", "0.15", "--eps", "0.4", "--gait", spec])
        err = capsys.readouterr().err
        assert rc == 2 and len(err.strip().splitlines()) == 1 and len(err) < 400, err[:500]


@pytest.mark.parametrize("arg, value", [("--n-time", "100000000"), ("--nodes", "100000"), ("--cycles", "10000000"),
                                        ("--intervals", "10000000")])
def test_resolution_arguments_bounded(arg, value, capsys):
    rc = main(["simulate", "external", "--rho", "0.15", "--eps", "0.4", "--gait", "sine:amplitude=1", arg, value])
    assert rc == 2 and "must be in" in capsys.readouterr().err
