"""One error format for every subcommand (issue #10, item 5).

Every usage error -- argparse's included -- is exactly one stderr line
``swimoc: error: <message>`` with exit status 2 and nothing on stdout; a
solver failure exits with 1 (``swimoc: solver failed: ...``).
"""

from __future__ import annotations

import pytest

from swimoc.cli import build_parser, main

TINY = """
[atlas]
name = "err_tiny"
swimmer = "external"
evaluators = ["first_order"]
[physics]
rho = 0.15
[gait]
family = "sinusoid"
[axes]
amplitude = [0.5, 1.0]
"""


def _subcommands(parser) -> set[str]:
    """Every (nested) subcommand path of the parser, e.g. {'simulate', 'atlas run', ...}."""
    import argparse

    out = set()

    def walk(p, prefix):
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sp in action.choices.items():
                    path = f"{prefix} {name}".strip()
                    has_sub = any(isinstance(a, argparse._SubParsersAction) for a in sp._actions)
                    if not has_sub:
                        out.add(path)
                    walk(sp, path)

    walk(parser, "")
    return out


def _bad_inputs(tmp_path):
    toml = tmp_path / "tiny.toml"
    toml.write_text(TINY)
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("[atlas]\nname = 'x'\nswimmer = 'nope'\n")
    not_nc = tmp_path / "not.nc"
    not_nc.write_text("not a netCDF file")
    sim = ["simulate", "external", "--rho", "0.15", "--eps", "0.4"]
    return {
        "": [[], ["--bogus"], ["nosuch"]],
        "simulate": [["simulate"], ["simulate", "external"], sim, sim + ["--gait", "sine:amplitude=1", "--zzz"],
                     ["simulate", "external", "--rho", "abc", "--eps", "1", "--gait", "sine:amplitude=1"],
                     ["simulate", "external", "--rho", "nan", "--eps", "1", "--gait", "sine:amplitude=1"],
                     ["simulate", "martian", "--rho", "1", "--eps", "1", "--gait", "sine:amplitude=1"],
                     sim + ["--gait", "bogus:1"], sim + ["--gait", "expr:__import__('os')"],
                     sim + ["--gait", "file:/no/such/file.csv"], sim + ["--gait", "sine:amplitude=1", "--nodes", "x"],
                     sim + ["--gait", "sine:amplitude=1", "--nodes", "-3"],
                     sim + ["--gait", "sine:amplitude=1", "--cycles", "-1"],
                     ["simulate", "external", "--rho", "-1", "--eps", "1", "--gait", "sine:amplitude=1"],
                     ["simulate", "internal", "--rho", "0.2", "--eps", "0.7", "--gait", "sine:amplitude=2"]],
        "optimize": [["optimize"], ["optimize", "martian"], ["optimize", "external", "--rho", "-1"],
                     ["optimize", "external", "--objective", "turn"], ["optimize", "external", "--rho", "x"],
                     ["optimize", "internal", "--alpha-max", "3"], ["optimize", "external", "--start", "nope"]],
        "atlas": [["atlas"], ["atlas", "nosuch"]],
        "atlas run": [["atlas", "run"], ["atlas", "run", str(tmp_path / "missing.toml")],
                      ["atlas", "run", str(bad_toml)], ["atlas", "run", str(toml), "--workers", "-2"]],
        "atlas info": [["atlas", "info"], ["atlas", "info", str(tmp_path / "missing.nc")],
                       ["atlas", "info", str(not_nc)]],
        "atlas plot": [["atlas", "plot"], ["atlas", "plot", str(tmp_path / "missing.nc")],
                       ["atlas", "plot", str(not_nc)], ["atlas", "plot", str(not_nc), "--kind", "pie"]],
        "atlas assemble": [["atlas", "assemble"], ["atlas", "assemble", str(tmp_path / "missing.nc")]],
        "plan": [["plan"], ["plan", "martian", "--target=-1,0"], ["plan", "internal"],
                 ["plan", "internal", "--target", "1"], ["plan", "internal", "--target=-1,0", "--rho", "x"],
                 ["plan", "internal", "--target=-1,0", "--rho", "-1"],
                 ["plan", "internal", "--target=-1,0", "--obstacle", "1,2"],
                 ["plan", "internal", "--target=-1,0", "--closed-loop", "0"],
                 ["plan", "internal", "--target=-1,0", "--trials", "0"],
                 ["plan", "internal", "--target=-1,0", "--obstacle=0,0,0.5"]],
    }


def _check_usage_error(argv, capsys):
    rc = main(argv)
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert rc == 2, (argv, rc, err)
    assert out == "", argv
    assert len(lines) == 1 and lines[0].startswith("swimoc: error: "), (argv, err)
    assert "Traceback" not in err and "usage:" not in err


def test_every_subcommand_has_one_line_usage_errors(tmp_path, capsys):
    cases = _bad_inputs(tmp_path)
    # the test must follow the CLI: a new subcommand needs its bad-input cases here
    assert _subcommands(build_parser()) <= set(cases), _subcommands(build_parser()) - set(cases)
    for argvs in cases.values():
        for argv in argvs:
            _check_usage_error(argv, capsys)


def test_help_and_version_exit_zero(capsys):
    assert main(["--version"]) == 0
    assert main(["simulate", "--help"]) == 0
    assert "usage" in capsys.readouterr().out


def test_solver_failure_exits_one(capsys):
    rc = main(["optimize", "external", "--torque-max", "2", "--intervals", "6", "--nodes", "3", "--start", "sine",
               "--max-iter", "1"])
    out, err = capsys.readouterr()
    assert rc == 1, err
    assert err.strip().splitlines()[-1].startswith("swimoc: solver failed: ")


def test_standalone_atlas_entry_point_same_format(capsys):
    from swimoc.atlas.cli import main as atlas_main

    assert atlas_main(["run"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("swimoc: error: ")


@pytest.mark.parametrize("argv", [["simulate", "external", "--rho", "0.15", "--eps", "0.4", "--gait",
                                   "sine:amplitude=1"]])
def test_internal_errors_are_one_line_too(argv, capsys, monkeypatch):
    """An unexpected exception (a bug) is reported in one line, exit 1 -- not a traceback."""
    import swimoc.cli as cli

    def boom(*a, **k):
        raise RuntimeError("boom\nsecond line")

    monkeypatch.setattr(cli, "simulate_summary", boom)
    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["swimoc: error: internal error (RuntimeError): boom second line"]
