"""``swimoc atlas run | info | plot``: through a parser built here (as the main CLI wires it)."""

from __future__ import annotations

import argparse
import json

import pytest

from swimoc.atlas.cli import add_atlas_parser, run_atlas

TOML = """
[atlas]
name = "cli_tiny"
description = "tiny CLI test sweep"
swimmer = "external"
evaluators = ["first_order", "orbit"]

[physics]
rho = 0.15

[gait]
family = "sinusoid"

[axes]
eps = [0.2, 0.8]
amplitude = { start = 1.0, stop = 5.0, num = 5 }

[resolution]
nodes = 6
n_time = 128  # every point within the 1e-6 error estimate

[run]
chunk_points = 5

[[plot.figures]]
kind = "switch"
var = "dQ_x"
x = "amplitude"
y = "eps"
"""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="swimoc")
    sub = parser.add_subparsers(dest="command", required=True)
    add_atlas_parser(sub)
    return parser


def _run(argv: list[str]) -> int:
    args = _parser().parse_args(argv)
    assert args.func is run_atlas
    return args.func(args)


@pytest.fixture(scope="module")
def atlas(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    toml = d / "tiny.toml"
    toml.write_text(TOML)
    out = d / "tiny.nc"
    assert _run(["atlas", "run", str(toml), "--workers", "0", "--out", str(out), "--no-progress"]) == 0
    return toml, out


def test_info_reports_axes_variables_and_points(atlas, capsys):
    toml, out = atlas
    capsys.readouterr()
    assert _run(["atlas", "info", str(out)]) == 0
    text = capsys.readouterr().out
    assert "cli_tiny: external swimmer, angle drive, sinusoid gaits" in text
    assert "eps" in text and "amplitude" in text and "5 values" in text
    assert "10 total, 10 done (10 ok, 0 failed), 0 left" in text
    assert "dQ_x_fo" in text and "status_orbit" in text
    assert _run(["atlas", "info", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["points"] == {"total": 10, "done": 10, "ok": 10, "failed": 0, "left": 10 - 10}
    assert [a["name"] for a in d["axes"]] == ["eps", "amplitude"]
    # the .toml form reports the same sweep (and a sweep not started yet)
    assert _run(["atlas", "info", str(toml), "--out", str(out)]) == 0
    assert "0 left" in capsys.readouterr().out
    assert _run(["atlas", "info", str(toml), "--out", str(out.with_name("none.nc"))]) == 0
    text = capsys.readouterr().out
    assert "10 total, 0 done (0 ok, 0 failed), 10 left" in text and "not started" in text


def test_plot_writes_pngs_from_the_stored_file(atlas, tmp_path, capsys):
    _, out = atlas
    capsys.readouterr()
    assert _run(["atlas", "plot", str(out), "--out", str(tmp_path / "default")]) == 0
    paths = capsys.readouterr().out.split()
    assert paths and all(p.endswith(".png") for p in paths)
    assert (tmp_path / "default" / "tiny_switch_dQ_x_amplitude_eps.png").stat().st_size > 10_000
    assert _run(["atlas", "plot", str(out), "--var", "ratio_dQ_x", "--x", "amplitude", "--y", "eps",
                 "--out", str(tmp_path)]) == 0
    assert (tmp_path / "tiny_heatmap_ratio_dQ_x_amplitude_eps.png").exists()
    assert _run(["atlas", "plot", str(out), "--kind", "lines", "--var", "dQ_x", "--fo-var", "dQ_x_fo",
                 "--x", "amplitude", "--sel", "eps=0.8", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "tiny_lines_dQ_x_amplitude.png").exists()
    # bad requests: one-line errors, status 2
    assert _run(["atlas", "plot", str(out), "--var", "nope", "--x", "amplitude", "--y", "eps"]) == 2
    assert "'nope' is not in the atlas" in capsys.readouterr().err
    assert _run(["atlas", "plot", str(out), "--var", "dQ_x", "--x", "amplitude", "--y", "rho"]) == 2
    assert "'rho' is not an axis" in capsys.readouterr().err


def test_run_errors(atlas, tmp_path, capsys):
    toml, out = atlas
    bad = tmp_path / "bad.toml"
    bad.write_text(TOML.replace("chunk_points = 5", "chunk_pionts = 5"))
    assert _run(["atlas", "run", str(bad), "--out", str(tmp_path / "x.nc")]) == 2
    assert "unknown key '[run].chunk_pionts'" in capsys.readouterr().err
    changed = tmp_path / "changed.toml"
    changed.write_text(TOML.replace("num = 5", "num = 6"))
    assert _run(["atlas", "run", str(changed), "--workers", "0", "--out", str(out), "--no-progress"]) == 2
    assert "different sweep definition" in capsys.readouterr().err
    # rerunning the same sweep does nothing
    assert _run(["atlas", "run", str(toml), "--workers", "0", "--out", str(out), "--no-progress"]) == 0
    assert "0 chunks computed now, 2 already done" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        _parser().parse_args(["atlas", "run", str(toml), "--workers", "-1"])
