"""Error estimates and adaptive resolution: converged answers or refusals that name the resolution needed."""

import json

import numpy as np
import pytest

from swimoc import ExternalSwimmer, InternalSwimmer, Params, PeriodicSpline, Sinusoid, SolverError, periodic_orbit, simulate
from swimoc.cli import main
from swimoc.solvers import periodic_orbits
from swimoc.solvers.orbit_collocation import collocation_orbit

P = Params.paper(0.15, 0.4)


@pytest.fixture(scope="module")
def angle_model():
    return ExternalSwimmer(P, "angle")


def test_large_amplitude_is_refined_to_the_converged_value(angle_model):
    """The issue's case: amplitude 300 gave +1797 at 256 samples; auto refines to the converged value."""
    gait = Sinusoid(300.0)
    auto = periodic_orbit(angle_model, gait)
    fine = periodic_orbit(angle_model, gait, n_time=8192)
    assert auto.success and auto.discretisation["n_time"] > 256
    assert np.linalg.norm(auto.dQ - fine.dQ) < 1e-6 * np.linalg.norm(fine.dQ)
    assert auto.error_estimate <= 1e-6
    coarse = periodic_orbit(angle_model, gait, n_time=256)  # a fixed resolution is checked, not trusted
    assert coarse.status == "not_converged" and not coarse.success
    assert "n_time=256" in coarse.message and "needs n_time >=" in coarse.message
    with pytest.raises(SolverError, match="needs n_time"):
        coarse.raise_for_status()


@pytest.mark.parametrize("drive", ["angle", "torque"])
def test_huge_amplitude_is_refused_with_the_resolution_needed(drive, capsys):
    rc = main(["simulate", "external", "--rho", "0.15", "--eps", "0.4", "--drive", drive,
               "--gait", "sine:amplitude=1e6", "--json"])
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert rc == 1 and out["status"] == "not_converged" and out["dQ"] is None
    assert "needs n_time >=" in out["message"] and "n_time=65536" in out["message"]
    needed = int(out["message"].split("needs n_time >= ")[1].split()[0])
    assert needed > 65536
    assert len(cap.err.strip().splitlines()) == 1 and cap.err.startswith("swimoc: error: not converged")


def test_spectral_estimate_bounds_the_actual_error_for_a_c2_gait(angle_model):
    """Algebraic spectral decay (C2 spline): auto stops where the actual error is within the tolerance."""
    t = np.linspace(0, 1, 9)[:-1]
    gait = PeriodicSpline(t, np.sin(2 * np.pi * t) + 0.3 * np.cos(4 * np.pi * t))
    ref = periodic_orbit(angle_model, gait, n_time=2**15).dQ
    for rtol in (1e-4, 1e-6):
        o = periodic_orbit(angle_model, gait, rtol=rtol)
        assert o.success
        assert np.linalg.norm(o.dQ - ref) <= rtol * np.linalg.norm(ref)
        assert np.linalg.norm(o.dQ - ref) <= o.error_detail["dQ"] + 1e-12 * np.linalg.norm(ref)


def test_batched_orbits_equal_single_orbits(angle_model):
    gaits = [Sinusoid(a, offset=o) for a, o in ((0.5, 0.0), (3.0, 0.3), (7.0, -1.0), (300.0, 0.0))]
    batch = periodic_orbits(angle_model, gaits)
    for i, g in enumerate(gaits):
        one = periodic_orbit(angle_model, g)
        assert batch.n_time[i] == one.discretisation["n_time"]
        assert np.allclose(batch.dQ[i], one.dQ, rtol=0, atol=1e-13 * max(1.0, np.linalg.norm(one.dQ)))
        assert batch.torque_max[i] == pytest.approx(one.torque_max, rel=1e-12)
    assert batch.success.all() and batch.stable


@pytest.mark.parametrize("drive", ["angle", "torque"])
def test_numpy_outputs_match_the_symbolic_model(drive):
    m = ExternalSwimmer(P, drive, 6)
    rng = np.random.default_rng(1)
    c, u, phi = rng.normal(size=(6, 7)), rng.normal(size=(m.dae.nu, 7)), rng.normal(size=7)
    z = m.numpy_algebraic(c, u)
    x = np.vstack([c, phi[None]] if drive == "torque" else [c]) if drive == "torque" else c
    x = np.vstack([x, np.zeros((2, 7))])
    if drive == "angle":
        u = u.copy()
        u[0] = phi
    z_ref = m.dae.algebraic_solution()(x, u)
    assert np.allclose(z, z_ref, rtol=1e-13, atol=1e-13)
    out, ref = m.numpy_outputs(c, z, u, phi), m.dae.evaluate_outputs(x, z_ref, u)
    stiff = float(np.max(m.basis.lam) / P.eps)  # the torque sums terms of size lam_N / eps: round-off scale
    for k in ref:
        assert np.allclose(out[k], ref[k], rtol=1e-12, atol=1e-14 * stiff), k


def test_collocation_auto_meets_its_tolerance():
    """Internal swimmer, intervals='auto': actual error against a fine reference within rtol."""
    model = InternalSwimmer(Params.paper(0.2, 0.7), "angle", 6)
    gait = Sinusoid(1.0, offset=-0.4)
    ref = collocation_orbit(model, gait, intervals=128)
    o = periodic_orbit(model, gait)
    assert o.success and o.error_estimate <= 1e-6
    scale = max(np.linalg.norm(ref.dQ), abs(ref.dphi))
    assert max(np.linalg.norm(o.dQ - ref.dQ), abs(o.dphi - ref.dphi)) <= 1e-6 * scale
    loose = periodic_orbit(model, gait, intervals=4)
    assert loose.status == "not_converged" and "needs intervals >=" in loose.message


def test_second_parameter_value_costs_no_rebuild():
    from swimoc.solvers import orbit_collocation as oc

    gait = Sinusoid(0.8, offset=-0.3)
    periodic_orbit(InternalSwimmer(Params.paper(0.2, 0.7), "angle", 5), gait, intervals=16)
    n = len(oc._SHARED)
    o = periodic_orbit(InternalSwimmer(Params.paper(0.3, 1.3), "angle", 5), gait, intervals=16)
    assert len(oc._SHARED) == n
    fresh = InternalSwimmer(Params.paper(0.3, 1.3), "angle", 5)
    fresh.parametric_dae = lambda: None  # the numeric (per-model) build
    ref = periodic_orbit(fresh, gait, intervals=16)
    assert np.allclose(o.dQ, ref.dQ, rtol=1e-12, atol=0) and o.dphi == pytest.approx(ref.dphi, rel=1e-10)


def test_time_stepping_carries_an_estimate(angle_model):
    gait = Sinusoid(2.0)
    sim = simulate(angle_model, gait, periods=2, steps_per_period=40)
    fine = simulate(angle_model, gait, periods=2, steps_per_period=320)
    err = np.linalg.norm(sim.dQ_per_cycle[-1] - fine.dQ_per_cycle[-1])
    assert err <= sim.error_detail["dQ"] and sim.error_detail["dQ"] < 100 * err
    coarse = simulate(angle_model, gait, periods=2, steps_per_period=4)
    assert coarse.status == "not_converged" and "needs steps_per_period >=" in coarse.message


def test_batched_atlas_chunk_equals_point_by_point(monkeypatch):
    import tomllib

    from swimoc.atlas import fast
    from swimoc.atlas.definition import parse_definition
    from swimoc.atlas.evaluate import evaluate_chunk

    defn = parse_definition(tomllib.loads("""
[atlas]
name = "b"
swimmer = "external"
drive = "angle"
evaluators = ["first_order", "orbit"]
[physics]
rho = 0.15
[gait]
family = "sinusoid"
offset = 0.2
[resolution]
nodes = 6
n_time = 64
[axes]
eps = [0.3, 1.0]
amplitude = [0.5, 2.0, 9.0]
"""))
    task = {"definition": defn.to_dict(), "chunk": 0, "indices": list(range(6))}
    batched = evaluate_chunk(task)
    monkeypatch.setattr(fast, "external_sinusoid_orbit_chunk", lambda *a: None)
    single = evaluate_chunk(task)
    assert batched["status"] == single["status"]
    assert "not converged" in batched["message"][2] and "not converged" in single["message"][2]  # A = 9 at 64
    for k, v in single["values"].items():
        if k != "wall_s":
            assert np.allclose(np.array(batched["values"][k], dtype=float), np.array(v, dtype=float), rtol=1e-12,
                               atol=1e-15, equal_nan=True), k
