"""Physical units in and out: pint parsing, the paper's worked example, the dimensional block."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from swimoc import ExternalSwimmer, InternalSwimmer, Params, Sinusoid, periodic_orbit
from swimoc.dimensional import UNITS, dimensional_block, mean_actuation_power
from swimoc.physics import brownian
from swimoc.theory import external as fo
from swimoc.units import DimensionalSwimmer, parse_quantity, resolve_swimmer_table, unit_registry

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = {"micro": ROOT / "problems/swimmers/magnetic_microswimmer.toml",
            "robot": ROOT / "problems/swimmers/glycerol_robot.toml"}
KT20 = 1.380649e-23 * 293.15

MICRO = dict(tail_length="20 um", cargo_radius="3 um", filament_radius="20 nm", youngs_modulus="100 GPa",
             viscosity="1 mPa*s", frequency="10 Hz", temperature="20 degC")


@pytest.mark.parametrize("key, text, si", [
    ("tail_length", "20 um", 2e-5),
    ("tail_length", "20 µm", 2e-5),
    ("tail_length", "1.5 mm", 1.5e-3),
    ("viscosity", "1 mPa*s", 1e-3),
    ("viscosity", "1 cP", 1e-3),
    ("viscosity", "1.41 Pa s", 1.41),
    ("bending_stiffness", "1 pN*um^2", 1e-24),
    ("youngs_modulus", "100 GPa", 1e11),
    ("frequency", "10 Hz", 10.0),
    ("frequency", "600 rpm", 10.0),                # 600 revolutions per minute = 10 cycles per second
    ("frequency", f"{20 * math.pi} rad/s", 10.0),  # angular units -> cycles per second, not 2 pi f
    ("temperature", "20 degC", 293.15),
    ("temperature", "300 K", 300.0),
])
def test_parse_quantity_against_hand_values(key, text, si):
    assert parse_quantity(key, text) == pytest.approx(si, rel=1e-12)


def test_parse_quantity_accepts_pint_quantities():
    q = unit_registry().Quantity(20, "micrometer")
    assert parse_quantity("tail_length", q) == pytest.approx(2e-5, rel=1e-12)


@pytest.mark.parametrize("change, match", [
    ({"viscosity": "1 mm"}, r"\[swimmer\]\.viscosity: '1 mm' has dimension \[length\]"),
    ({"frequency": "10 s"}, r"\[swimmer\]\.frequency: .* has dimension \[time\]"),
    ({"tail_length": "3"}, r"\[swimmer\]\.tail_length: '3' has dimension dimensionless"),
    ({"viscosity": 1e-3}, r"\[swimmer\]\.viscosity needs a unit"),
    ({"frequency": "10 flurbs"}, r"\[swimmer\]\.frequency: cannot read"),
    ({"tail_length": "-20 um"}, r"\[swimmer\]\.tail_length must be > 0"),
    ({"tail_lenght": "20 um"}, r"unknown key 'tail_lenght'"),
    ({"bending_stiffness": "1e-20 N*m^2"}, r"exactly one of bending_stiffness"),
    ({"lambda_perp": "0.5"}, r"\[swimmer\]\.lambda_perp must be a finite plain number"),
    ({"filament_radius": "30 um"}, r"filament_radius .* must be smaller than tail_length"),
])
def test_bad_tables_give_one_line_errors_naming_the_key(change, match):
    table = {**MICRO, **change}
    with pytest.raises(ValueError, match=match) as info:
        DimensionalSwimmer.from_mapping(table)
    assert "\n" not in str(info.value)


def test_missing_keys_named():
    for key in ("tail_length", "viscosity", "frequency"):
        table = {k: v for k, v in MICRO.items() if k != key}
        with pytest.raises(ValueError, match=rf"\[swimmer\]\.{key} is required"):
            DimensionalSwimmer.from_mapping(table)
    table = {k: v for k, v in MICRO.items() if k != "filament_radius"}
    with pytest.raises(ValueError, match="youngs_modulus needs"):
        DimensionalSwimmer.from_mapping(table)


def test_paper_worked_example_and_its_factor_two():
    """Permalloy flagellum, L/r_f = 1e3, E = 1e11 Pa, water mu = 8.90e-4 Pa s (paper, after eq. Machin).

    The paper prints eps = 8 mu omega (L/r_f)^4 / ((log(L/r_f) + lambda_perp) E) <~ omega x 1e-2 s.
    eq. (Machin) with eq. (xi) and B = pi E r_f^4 / 4 gives 16 instead of 8: eps/f = 1.92e-2 s.
    """
    table = dict(tail_length="20 um", cargo_radius="3 um", filament_radius="20 nm", youngs_modulus="1e11 N/m^2",
                 viscosity="8.90e-4 N/m^2*s", frequency="1 Hz")
    sw = DimensionalSwimmer.from_mapping(table)
    f_perp = math.log(1e3) + 0.5
    printed = 8 * 8.90e-4 * 1e12 / (f_perp * 1e11)  # per Hz
    assert printed == pytest.approx(9.611e-3, rel=1e-3) and printed < 1e-2  # the paper's "<~ omega x 1e-2 s"
    assert sw.machin == pytest.approx(2 * printed, rel=1e-12)
    assert sw.machin == pytest.approx(1.9222e-2, rel=1e-4)
    # independent of the length at fixed L/r_f: eps depends on (L/r_f)^4 only
    big = DimensionalSwimmer.from_mapping({**table, "tail_length": "200 um", "filament_radius": "200 nm"})
    assert big.machin == pytest.approx(sw.machin, rel=1e-12)


def test_params_and_scales_by_hand():
    sw = DimensionalSwimmer.from_mapping(MICRO)
    L, a, rf, mu, f, E = 20e-6, 3e-6, 20e-9, 1e-3, 10.0, 1e11
    B = math.pi * E * rf**4 / 4
    xi_perp = 4 * math.pi * mu / (math.log(L / rf) + 0.5)
    eps = xi_perp * f * L**4 / B
    assert sw.bending_stiffness == pytest.approx(B, rel=1e-12)
    ref = Params.from_dimensional(L=L, a=a, r_f=rf, mu=mu, omega=f, E=E)
    assert sw.params.to_dict() == pytest.approx(ref.to_dict(), rel=1e-12)
    assert sw.params.eps == pytest.approx(eps, rel=1e-12) and sw.params.rho == pytest.approx(0.15)
    assert sw.sperm == pytest.approx(L * (xi_perp * 2 * math.pi * f / B) ** 0.25, rel=1e-12)
    sc = sw.scales()
    assert sc["torque"] == pytest.approx(xi_perp * f * L**3, rel=1e-12)  # = eps B / L
    assert sc["power"] == pytest.approx(xi_perp * f**2 * L**3, rel=1e-12)
    # Params.from_dimensional reads the same strings
    q = Params.from_dimensional(L="20 um", a="3 um", r_f="20 nm", mu="1 mPa*s", omega="10 Hz", E="100 GPa")
    assert q.eps == pytest.approx(eps, rel=1e-12)
    with pytest.raises(ValueError, match="mu: '1 mPa' has dimension"):
        Params.from_dimensional(L="20 um", a="3 um", r_f="20 nm", mu="1 mPa", omega="10 Hz", E="100 GPa")


def test_drag_coefficients_instead_of_cox():
    table = {k: v for k, v in MICRO.items() if k not in ("filament_radius", "youngs_modulus")}
    table.update(bending_stiffness="1.2566e-20 N*m^2", drag_par="1e-3 Pa*s", drag_perp="2e-3 Pa*s")
    p = DimensionalSwimmer.from_mapping(table).params
    assert p.gamma == pytest.approx(0.5)
    assert p.eta == pytest.approx(6 * math.pi * 1e-3 * 3e-6 / (2e-3 * 20e-6), rel=1e-12)
    assert p.eta_rot == pytest.approx(8 * math.pi * 1e-3 * 27e-18 / (2e-3 * 8e-15), rel=1e-12)
    assert p.eps == pytest.approx(2e-3 * 10 * (20e-6) ** 4 / 1.2566e-20, rel=1e-12)


def test_brownian_diffusion_by_hand():
    sw = DimensionalSwimmer.from_mapping(MICRO)
    d = sw.diffusion()
    assert d["rotational"] == pytest.approx(KT20 / (8 * math.pi * 1e-3 * (3e-6) ** 3), rel=1e-12)
    assert d["translational"] == pytest.approx(KT20 / (6 * math.pi * 1e-3 * 3e-6), rel=1e-12)
    assert brownian.rotational_diffusion(293.15, 1e-3, 3e-6) == pytest.approx(0.005964, rel=1e-3)
    with pytest.raises(ValueError, match="temperature"):
        brownian.rotational_diffusion(-1.0, 1e-3, 3e-6)
    no_t = DimensionalSwimmer.from_mapping({k: v for k, v in MICRO.items() if k != "temperature"})
    assert no_t.diffusion() is None and "rotational_diffusion" not in dimensional_block(no_t)


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_worked_examples_speed_is_dQ_L_f(name):
    """Done-when: speed = |dQ| L f to rounding; the torque is max|tau~| xi_perp f L^3, by hand."""
    sw = DimensionalSwimmer.from_toml(EXAMPLES[name])
    orbit = periodic_orbit(ExternalSwimmer(sw.params, "angle"), Sinusoid(1.0))
    block = dimensional_block(sw, orbit)
    L, f = sw.tail_length, sw.frequency
    assert block["speed"]["unit"] == "um/s"
    assert block["speed"]["value"] == pytest.approx(np.linalg.norm(orbit.dQ) * L * f * 1e6, rel=1e-12)
    assert block["distance_per_cycle"]["value"] == pytest.approx(np.linalg.norm(orbit.dQ) * L * 1e6, rel=1e-12)
    xi_perp = 4 * math.pi * sw.viscosity / (math.log(L / sw.filament_radius) + 0.5)
    assert block["peak_torque"]["value"] == pytest.approx(orbit.torque_max * xi_perp * f * L**3 * 1e18, rel=1e-12)
    assert block["machin"]["value"] == pytest.approx(sw.machin) and block["machin"]["unit"] == "1"
    # physically sensible: the swimmer moves head-first at a fraction of a tail length per cycle
    assert block["velocity"]["value"][0] < 0 and 1e-3 < np.linalg.norm(orbit.dQ) < 0.1
    # every entry is {value, unit}, and every unit parses with pint
    ureg = unit_registry()
    for key, e in block.items():
        assert set(e) == {"value", "unit"}, key
        ureg.Quantity(1.0, e["unit"] if e["unit"] != "1" else "")
    json.dumps(block)


def test_examples_machin_numbers_and_validity():
    micro = DimensionalSwimmer.from_toml(EXAMPLES["micro"])
    robot = DimensionalSwimmer.from_toml(EXAMPLES["robot"])
    # micro swimmer: eps/f = 16 mu (L/r_f)^4 / ((log 1000 + 0.5) E), mu = 1.0016 mPa s
    assert micro.machin == pytest.approx(10 * 16 * 1.0016e-3 * 1e12 / ((math.log(1e3) + 0.5) * 1e11), rel=1e-12)
    assert micro.validity_warnings() == []
    # robot: 1 Hz in glycerol, eps ~ 0.46; at 3 Hz eps > 1 and Re > 0.1
    assert 0.3 < robot.machin < 0.6 and robot.validity_warnings() == []
    fast = DimensionalSwimmer.from_mapping({**robot.to_table(), "frequency": "3 Hz"})
    w = fast.validity_warnings()
    assert any("Machin number" in s for s in w) and any("Reynolds" in s for s in w)


def test_mean_power_matches_leading_order():
    """<tau~ phidot> -> T0 <phidot^2> = T0 2 pi^2 for phi = sin 2 pi t as eps -> 0 (rigid tail)."""
    p = Params.paper(0.15, 1e-3)
    orbit = periodic_orbit(ExternalSwimmer(p, "angle"), Sinusoid(1.0))
    assert mean_actuation_power(orbit) == pytest.approx(fo.T0(p) * 2 * math.pi**2, rel=1e-3)
    # internal swimmer on its collocation grid: positive (dissipation), and the periodic mean is
    # converged against a finer grid
    q = Params.paper(0.2, 0.7)
    coarse = periodic_orbit(InternalSwimmer(q, "angle"), Sinusoid(0.8, 0.3), intervals=32)
    fine = periodic_orbit(InternalSwimmer(q, "angle"), Sinusoid(0.8, 0.3), intervals=64)
    assert mean_actuation_power(coarse) > 0
    assert mean_actuation_power(coarse) == pytest.approx(mean_actuation_power(fine), rel=1e-3)


def test_resolve_swimmer_table_for_definitions():
    r = resolve_swimmer_table(MICRO)
    assert r["rho"] == pytest.approx(0.15) and r["rf_over_L"] == pytest.approx(1e-3)
    assert r["eps"] == pytest.approx(r["swimmer"].machin)
    assert set(UNITS) >= set(dimensional_block(r["swimmer"]))


def test_cli_simulate_with_swimmer_file(capsys, tmp_path):
    from swimoc.cli import main

    rc = main(["simulate", "external", "--swimmer", str(EXAMPLES["micro"]), "--gait", "sine:amplitude=1", "--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    d = json.loads(out)
    sw = DimensionalSwimmer.from_toml(EXAMPLES["micro"])
    assert d["params"]["eps"] == pytest.approx(sw.machin)
    assert d["dimensional"]["speed"]["value"] == pytest.approx(
        np.linalg.norm(d["dQ"]) * sw.tail_length * sw.frequency * 1e6, rel=1e-12)
    assert d["dimensional_warnings"] == []
    # conflicts and bad files: one line, exit status 2
    assert main(["simulate", "external", "--swimmer", str(EXAMPLES["micro"]), "--eps", "0.4",
                 "--gait", "sine:amplitude=1"]) == 2
    assert "drop --eps" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text("[swimmer]\n" + "".join(f'{k} = "{v}"\n' for k, v in {**MICRO, "tail_length": "20 s"}.items()))
    assert main(["simulate", "external", "--swimmer", str(bad), "--gait", "sine:amplitude=1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "tail_length" in err and "has dimension [time]" in err and len(err.splitlines()) == 1
    assert main(["simulate", "external", "--gait", "sine:amplitude=1"]) == 2
    assert "--rho is required" in capsys.readouterr().err


def test_dimensionalise_atlas_matches_orbit_block(tmp_path):
    """An atlas over eps read as a frequency sweep: its speed at the swimmer's eps is the orbit's block speed."""
    from swimoc.atlas import RunOptions, open_atlas, parse_definition, run_sweep
    from swimoc.dimensional import dimensionalise_atlas

    sw = DimensionalSwimmer.from_toml(EXAMPLES["micro"])
    p = sw.params
    defn = parse_definition({"atlas": {"name": "t", "swimmer": "external", "evaluators": ["orbit"]},
                             "physics": {"rho": p.rho, "rf_over_L": sw.filament_radius / sw.tail_length},
                             "gait": {"family": "sinusoid", "amplitude": 1.0},
                             "axes": {"eps": [p.eps, 2 * p.eps]}})
    run_sweep(defn, tmp_path / "t.nc", RunOptions(workers=0, progress=False))
    ds = dimensionalise_atlas(open_atlas(tmp_path / "t.nc"), sw)
    assert ds["frequency"].values == pytest.approx([sw.frequency, 2 * sw.frequency], rel=1e-12)
    block = dimensional_block(sw, periodic_orbit(ExternalSwimmer(p, "angle"), Sinusoid(1.0)))
    assert float(ds["speed"][0]) == pytest.approx(block["speed"]["value"], rel=1e-9)
    assert float(ds["peak_torque"][0]) == pytest.approx(block["peak_torque"]["value"], rel=1e-9)
    # at twice the frequency the same swimmer has twice the Machin number: speed = |dQ(2 eps)| L (2 f)
    twice = sw.replace(frequency=2 * sw.frequency)
    b2 = dimensional_block(twice, periodic_orbit(ExternalSwimmer(twice.params, "angle"), Sinusoid(1.0)))
    assert float(ds["speed"][1]) == pytest.approx(b2["speed"]["value"], rel=1e-9)
    assert ds["speed"].attrs["units"] == "um/s" and ds["frequency"].attrs["units"] == "Hz"
    other = DimensionalSwimmer.from_toml(EXAMPLES["robot"])  # rf_over_L = 1/400, not the atlas's 1e-3
    with pytest.raises(ValueError, match="rf_over_L"):
        dimensionalise_atlas(open_atlas(tmp_path / "t.nc"), other)


def test_swimmer_html_summary_and_table_round_trip():
    sw = DimensionalSwimmer.from_mapping(MICRO)
    h = sw._repr_html_()
    assert "Machin number" in h and f"{sw.machin:.4g}" in h
    again = DimensionalSwimmer.from_mapping(sw.to_table())
    assert again.params.to_dict() == pytest.approx(sw.params.to_dict(), rel=1e-12)


def test_physics_from_swimmer_table():
    from swimoc.units import physics_from_swimmer

    sw = DimensionalSwimmer.from_mapping(MICRO)
    phys = physics_from_swimmer(MICRO)
    assert phys == pytest.approx({"rho": 0.15, "eps": sw.machin, "rf_over_L": 1e-3}, rel=1e-12)
    assert "eps" not in physics_from_swimmer(MICRO, {}, ("eps", "amplitude"))  # eps axis = frequency sweep
    with pytest.raises(ValueError, match=r"\[physics\]\.rho = 0.2 is fixed by \[swimmer\] to 0.15"):
        physics_from_swimmer(MICRO, {"rho": 0.2})
    assert physics_from_swimmer(MICRO, {"rho": 0.15})["rho"] == pytest.approx(0.15)  # the same value: accepted
    with pytest.raises(ValueError, match=r"\[axes\]\.rho"):
        physics_from_swimmer(MICRO, {}, ("rho",))
    with pytest.raises(ValueError, match="Cox constants"):
        physics_from_swimmer({**MICRO, "lambda_perp": 0.0})


def test_converting_another_swimmers_result_is_refused():
    sw = DimensionalSwimmer.from_mapping(MICRO)
    orbit = periodic_orbit(ExternalSwimmer(Params.paper(0.15, 0.4), "angle"), Sinusoid(1.0))  # eps 0.4, not 0.216
    with pytest.raises(ValueError, match="computed with eps = 0.4"):
        dimensional_block(sw, orbit)
    with pytest.raises(ValueError, match="computed with eps = 0.4"):
        orbit.to_xarray(sw)


ATLAS_TOML = """[atlas]
name = "micro_freq"
swimmer = "external"
evaluators = ["first_order", "orbit"]

[gait]
family = "sinusoid"
amplitude = 1.0

[axes]
eps = [{eps}, {eps2}]
"""


def test_atlas_swimmer_table_and_cli_flag(tmp_path, capsys):
    """[swimmer] in an atlas definition (or --swimmer) fixes rho, r_f/L; the eps axis is a frequency sweep."""
    from swimoc.atlas import load_definition, open_atlas, parse_definition
    from swimoc.cli import main
    from swimoc.dimensional import dimensionalise_atlas

    sw = DimensionalSwimmer.from_toml(EXAMPLES["micro"])
    text = ATLAS_TOML.format(eps=sw.machin, eps2=2 * sw.machin)
    table = "".join(f'{k} = "{v}"\n' for k, v in MICRO.items())
    (tmp_path / "a.toml").write_text(text + "\n[swimmer]\n" + table)
    defn = load_definition(tmp_path / "a.toml")
    assert defn.physics.rho == pytest.approx(0.15) and defn.physics.rf_over_L == pytest.approx(1e-3)
    assert parse_definition(defn.to_dict()).hash == defn.hash  # canonical form: plain physics numbers
    with pytest.raises(ValueError, match=r"\[physics\]\.rho = 0.2 is fixed by \[swimmer\]"):
        parse_definition({**__import__("tomllib").loads(text), "physics": {"rho": 0.2}, "swimmer": MICRO})
    # the same through the CLI flag, then physical units from the stored definition alone
    (tmp_path / "b.toml").write_text(text)
    out = tmp_path / "b.nc"
    rc = main(["atlas", "run", str(tmp_path / "b.toml"), "--swimmer", str(EXAMPLES["micro"]), "--workers", "0",
               "--no-progress", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    ds = dimensionalise_atlas(open_atlas(out))  # reads the stored [swimmer] table
    block = dimensional_block(sw, periodic_orbit(ExternalSwimmer(sw.params, "angle"), Sinusoid(1.0)))
    assert ds["frequency"].values == pytest.approx([sw.frequency, 2 * sw.frequency], rel=1e-12)
    assert float(ds["speed"][0]) == pytest.approx(block["speed"]["value"], rel=1e-9)
    assert main(["atlas", "run", str(tmp_path / "a.toml"), "--swimmer", str(EXAMPLES["micro"]),
                 "--workers", "0", "--no-progress", "--out", str(tmp_path / "c.nc")]) == 2
    assert "has a [swimmer] table already" in capsys.readouterr().err
