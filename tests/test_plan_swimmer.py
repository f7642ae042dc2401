"""``swimoc plan --swimmer FILE.toml``: physical parameters from a [swimmer] table (issue #14)."""

from pathlib import Path

import pytest

from swimoc.cli import main

SWIMMER = Path(__file__).resolve().parents[1] / "problems" / "swimmers" / "magnetic_microswimmer.toml"


def test_plan_swimmer_file_fixes_the_parameters(capsys):
    assert main(["plan", "internal", "--swimmer", str(SWIMMER), "--rho", "0.2", "--target=1,0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["swimoc: error: --swimmer fixes the physical parameters; drop --rho"]


def test_thermal_noise_needs_a_swimmer_with_temperature(capsys):
    assert main(["plan", "internal", "--thermal-noise", "--target=1,0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["swimoc: error: --thermal-noise needs --swimmer FILE.toml with a temperature"]


@pytest.mark.parametrize("flag", ["--swimmer", "--thermal-noise"])
def test_plan_help_lists_the_physical_options(flag, capsys):
    assert main(["plan", "--help"]) == 0
    assert flag in capsys.readouterr().out
