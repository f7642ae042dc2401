"""Validity of the linear model: refusals, indicators, warnings (issue #10, items 2 and 7)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from swimoc import ExternalSwimmer, InternalSwimmer, Params, Sinusoid, periodic_orbit
from swimoc.cli import main
from swimoc.params import EPS_MAX, RHO_MAX
from swimoc.validity import (THRESHOLDS, Indicators, estimate, indicators, linear_model_estimate, orbit_warnings,
                             params_warnings, use_estimator)


# ------------------------------------------------------------------ refusals (params.py)
@pytest.mark.parametrize("kw, name", [({"rho": 1e9, "eps": 0.4}, "rho"), ({"rho": 101.0, "eps": 0.4}, "rho"),
                                      ({"rho": 0.15, "eps": 1e5}, "eps")])
def test_far_outside_physics_is_refused_with_the_reason(kw, name):
    with pytest.raises(ValueError, match=rf"{name} = .* far outside the model"):
        Params.paper(**kw)
    with pytest.raises(ValueError, match=name):
        Params(eps=kw["eps"], rho=kw["rho"], gamma=0.5, eta=1.0, eta_rot=1.0)


def test_limits_themselves_are_accepted_with_warnings():
    p = Params.paper(rho=RHO_MAX, eps=EPS_MAX)
    ws = params_warnings(p)
    assert any("rho = 100" in w for w in ws) and any("wrong sign" in w for w in ws)


def test_cli_refuses_rho_1e9(capsys):
    rc = main(["simulate", "external", "--rho", "1e9", "--eps", "0.4", "--gait", "sine:amplitude=1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("swimoc: error: rho = 1e+09 is far outside")


# ------------------------------------------------------------------ indicators
def test_deflection_indicator_matches_the_first_order_tail_shape():
    """eps -> 0: y = -eps p1(x) phidot, so max |y| = eps |p1(1)| 2 pi A (p1 grows along the tail)."""
    from swimoc.theory.external import p1

    eps, A = 0.01, 1.0
    p = Params.paper(0.15, eps)
    orbit = periodic_orbit(ExternalSwimmer(p, "angle"), Sinusoid(A))
    poly = p1(p)
    x = np.linspace(0, 1, 201)
    assert np.all(np.diff(np.abs(poly(x))) >= 0)
    expected = eps * abs(poly(1.0)) * 2 * math.pi * A
    assert indicators(orbit).max_deflection == pytest.approx(expected, rel=2e-2)


def test_thresholds_against_the_documented_cases():
    """No warning for the paper's reference case; the issue's bad cases are flagged."""
    p = Params.paper(0.15, 0.4)
    ref = periodic_orbit(ExternalSwimmer(p, "angle"), Sinusoid(1.0))  # ~2 % off a nonlinear tail
    assert orbit_warnings(ref) == []
    big = periodic_orbit(ExternalSwimmer(p, "angle"), Sinusoid(4.0))  # tip > 0.5 L, > 50 % off
    ind = indicators(big)
    assert ind.max_deflection > 0.5
    assert any("tail deflection" in w and "> 0.5" in w for w in orbit_warnings(big))
    for eps, word in ((2.0, "10-20 %"), (8.0, "20-40 %"), (20.0, "wrong sign")):
        assert any(word in w for w in params_warnings(Params.paper(0.15, eps))), eps
    assert any("cargo is larger than the tail" in w for w in params_warnings(Params.paper(2.0, 0.4)))
    assert params_warnings(Params.paper(0.15, 1.0)) == []  # thresholds are strict ">"


def test_one_function_plugs_a_better_estimator():
    seen = []

    def better(ind: Indicators) -> list[str]:
        seen.append(ind)
        return ["from a nonlinear validity map"]

    prev = use_estimator(better)
    try:
        assert params_warnings(Params.paper(0.15, 0.4)) == ["from a nonlinear validity map"]
        assert seen[0].eps == 0.4
    finally:
        use_estimator(prev)
    assert estimate(Indicators(eps=0.4, rho=0.15)) == linear_model_estimate(Indicators(eps=0.4, rho=0.15)) == []


class _FakeOrbit:
    """A straight tail hinged at alpha(t) (y = curvature x^2 / 2), to test the cargo-penetration geometry."""

    def __init__(self, rho, alpha, curvature):
        self.model = {"swimmer": "internal", "params": {"eps": 0.5, "rho": rho}}
        self._alpha = np.asarray(alpha, float)
        self.kappa = curvature
        self.basis = True

    def sample(self, name):
        assert name == "alpha"
        return self._alpha

    def tail_shape(self, x):
        return np.multiply.outer(0.5 * self.kappa * np.asarray(x) ** 2, np.ones_like(self._alpha))


def test_penetration_geometry():
    """At alpha = pi/2 the tail is tangent to the cargo: it enters the sphere iff it bends towards it
    with curvature > 1/rho (|r|^2 = x^2 + y^2 - 2 rho y near the hinge)."""
    rho = 0.2
    assert indicators(_FakeOrbit(rho, [0.0, math.pi / 2], 0.0)).penetration == 0.0
    assert indicators(_FakeOrbit(rho, [math.pi / 2], -3.0)).penetration == 0.0  # bends away
    assert indicators(_FakeOrbit(rho, [math.pi / 2], 4.0)).penetration == 0.0  # kappa < 1/rho = 5
    deep = indicators(_FakeOrbit(rho, [math.pi / 2], 8.0))
    assert deep.penetration > THRESHOLDS["penetration"]
    assert any("inside the cargo" in w for w in linear_model_estimate(deep))


# ------------------------------------------------------------------ Fig. 5: the closed bound |alpha| <= pi/2
def test_touching_tail_gait_is_accepted_and_behaves():
    """alpha = (pi/2) sin 2 pi t (the paper's Fig. 5): accepted, converged in the intervals, tail outside the
    cargo, first order within 1 %, flagged as the touching-tail limit case; beyond pi/2 still refused."""
    from swimoc.theory.internal import InternalTheory

    p = Params.paper(0.2, 0.7)
    model = InternalSwimmer(p, "angle", modes=8)
    gait = Sinusoid(math.pi / 2)
    a = periodic_orbit(model, gait, method="collocation", intervals=32)
    b = periodic_orbit(model, gait, method="collocation", intervals=64)
    np.testing.assert_allclose(a.dQ, b.dQ, rtol=0, atol=1e-8)
    assert abs(b.dphi) < 1e-10  # symmetric Omega: no rotation
    fo = InternalTheory(p).dQ_first_order(gait)
    assert b.dQ[0] == pytest.approx(fo[0], rel=1e-2)
    ind = indicators(b)
    assert ind.max_angle == pytest.approx(math.pi / 2, abs=1e-12) and ind.penetration == 0.0
    assert any("touches the cargo" in w for w in orbit_warnings(b))
    with pytest.raises(ValueError, match=r"\|alpha\| <= pi/2"):
        periodic_orbit(model, Sinusoid(math.pi / 2 + 1e-6))


def test_ocp_keeps_the_strict_bound(capsys):
    rc = main(["optimize", "internal", "--alpha-max", str(math.pi / 2), "--torque-max", "0.3"])
    assert rc == 2 and "alpha-max" in capsys.readouterr().err


# ------------------------------------------------------------------ the CLI: JSON list, one stderr line each
def test_cli_warnings_json_and_text(capsys):
    argv = ["simulate", "external", "--rho", "0.15", "--eps", "2", "--gait", "sine:amplitude=3"]
    assert main(argv + ["--json"]) == 0
    out, err = capsys.readouterr()
    d = json.loads(out)
    # the two threshold warnings, plus the nonlinear validity map's number (issue #12)
    assert len(d["warnings"]) == 3 and d["validity"]["max_deflection"] > 0.5 and err == ""
    assert sum("validity map" in w for w in d["warnings"]) == 1
    assert main(argv) == 0
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 3 and all(line.startswith("swimoc: warning: ") for line in lines)
    assert main(["simulate", "external", "--rho", "0.15", "--eps", "0.4", "--gait", "sine:amplitude=1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["warnings"] == []


def test_atlas_flag_variable(tmp_path):
    """Atlases carry the bitmask ``validity_flags`` (and ``max_deflection``) per point."""
    import tomllib

    from swimoc.atlas.definition import parse_definition
    from swimoc.atlas.runner import RunOptions, run_sweep
    from swimoc.atlas.store import open_atlas
    from swimoc.validity import FLAG_BITS

    defn = parse_definition(tomllib.loads("""
[atlas]
name = "flags"
swimmer = "external"
evaluators = ["first_order", "orbit"]
[physics]
rho = 0.15
[gait]
family = "sinusoid"
[resolution]
nodes = 6
n_time = 128  # every point within the 1e-6 error estimate
[axes]
eps = [0.4, 2.0]
amplitude = [1.0, 4.0]
"""))
    run_sweep(defn, tmp_path / "flags.nc", RunOptions(workers=0, progress=False))
    ds = open_atlas(tmp_path / "flags.nc")
    f = ds["validity_flags"].values.astype(int)
    assert f[0, 0] == 0  # eps = 0.4, A = 1: the reference case
    assert f[0, 1] & ~FLAG_BITS["validity_map"] == FLAG_BITS["deflection_severe"]  # A = 4: tip 0.8 L
    assert f[0, 1] & FLAG_BITS["validity_map"]  # and the nonlinear validity map (issue #12) puts it > 10 % off
    assert f[1, 0] & FLAG_BITS["eps"] and f[1, 1] & FLAG_BITS["eps"]
    assert ds["max_deflection"].values[0, 1] > 0.5 > ds["max_deflection"].values[0, 0]
    assert "bitmask" in ds["validity_flags"].attrs["long_name"]
