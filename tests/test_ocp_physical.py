"""The physical OCP (|tau~| <= tau_bound and nothing else) by the phase transcription.

Small resolutions (3 tail modes, 3 stroke families, 4 intervals per phase) keep
the module short; the acceptance numbers at the default resolution are in
results/ocp_table.md.  rho = 0.15, eps = 0.4, tau_bound from phi = sin 2 pi t.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest

from swimoc import ExternalSwimmer, Params, Sinusoid, periodic_orbit
from swimoc.gaits import PiecewiseConstant, gait_from_dict, parse_gait_spec
from swimoc.ocp import GaitOCP
from swimoc.ocp.objectives import OBJECTIVES_BY_NAME, CycleValues, get_objective
from swimoc.ocp.options import PhaseCollocation
from swimoc.ocp.phase_starts import start_names, stroke_pattern
from swimoc.ocp.records import Candidate
from swimoc.ocp.search import grading_for, rank
from swimoc.ocp.shooting import merge_pieces

SMALL = PhaseCollocation(strokes=3, per_phase=4, keep=1)
MODES = 3


@pytest.fixture(scope="module")
def params():
    return Params.paper(0.15, 0.4)


@pytest.fixture(scope="module")
def tau_bound(params):
    return periodic_orbit(ExternalSwimmer(params, "angle"), Sinusoid(1.0)).torque_max


@pytest.fixture(scope="module")
def thrust(params, tau_bound):
    return GaitOCP("external", params, "thrust", tau_max=tau_bound, nodes=MODES).solve(SMALL)


def test_physical_thrust_optimum(thrust, tau_bound):
    res = thrust
    assert res.success and res.status == 0, res.message
    res.raise_for_status()
    # the best known optimum (three strokes with short pauses at the switches): >= 1.93x the best sinusoid,
    # judged on the re-simulated (exact) objective, not the optimiser's own
    assert res.baseline_ratio_resimulated >= 1.93
    assert res.resimulated["objective_error"] < 5e-3
    assert res.resimulated["ok"]
    # the bound holds on the re-simulated gait and is used
    assert res.resimulated["torque_peak"] <= tau_bound * (1 + 1e-3)
    assert res.torque_peak > 0.99 * tau_bound
    # which problem was solved, and how to realise it
    assert "no torque-rate limit" in res.problem_solved and "|tau~(t)| <=" in res.problem_solved
    assert res.stable is True and "open-loop torque" in res.realisation
    # the external tail relaxes: every non-neutral multiplier inside the unit circle, phi neutral
    mu = np.abs(res.floquet_multipliers)
    assert mu.size == res.resimulated["modes"] and np.all(mu < 1)
    assert res.resimulated["neutral_multipliers"]["orientation (phi)"] == pytest.approx(1.0)
    # a convergence table: screening, then the final level
    assert len(res.convergence) >= 2 and res.convergence[-1].regularisation == "none"
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert d["stable"] is True and d["tau_bound"] == d["tau_max"] and d["torque_peak"] == d["torque_max"]
    assert d["gait"]["kind"] == "steps"


def test_optimal_gait_refed_into_the_spectral_orbit(thrust, params):
    """Independent check: the stored piecewise-constant torque, through periodic_orbit with more modes."""
    g = gait_from_dict(thrust.to_dict()["gait"])
    orbit = periodic_orbit(ExternalSwimmer(params, "torque", 10), g, n_time=1 << 14)
    assert -orbit.dQ[0] == pytest.approx(thrust.objective_value, rel=5e-3)
    assert np.max(np.abs(g(np.linspace(0, 1, 1001)))) <= thrust.problem.tau_max * (1 + 1e-9)


#: Torque bounds of the small-torque checks: the issue's range 1e-6..1e-1 and the 1e-9 that once
#: reported success with 11x the bound.
SMALL_BOUNDS = (1e-9, 1e-6, 1e-1)


@pytest.fixture(scope="module")
def small_torque(params):
    return {tb: GaitOCP("external", params, "thrust", tau_max=tb, nodes=MODES).solve(SMALL) for tb in SMALL_BOUNDS}


def test_small_torque_bounds_succeed_and_hold(small_torque):
    """tau_bound = 1e-9, 1e-6, 1e-1: success, the bound holds on the re-simulated gait (1e-3 relative) and is
    used, and the re-simulation agrees (the NLP is scaled by the bound: the old transcription returned 11x
    the bound at 1e-9 and called it a success)."""
    for tb, res in small_torque.items():
        assert res.success, (tb, res.return_status, res.message)
        rs = res.resimulated
        assert rs["torque_peak"] <= tb * (1 + 1e-3) and rs["bound_excess"] <= 1e-3, tb
        assert res.torque_peak <= tb * (1 + 1e-9) and res.torque_peak > 0.99 * tb, tb
        assert rs["objective_error"] < 5e-3, tb
        # below the leading-order upper bound on the thrust at this torque bound
        assert 0 < res.objective_value <= res.leading_order_bound, tb


def test_small_torque_limit_of_the_ratio(small_torque):
    """Thrust ~ tau_bound^2 at small torque (the tail is linear and phi ~ tau): the optimum divided by
    tau_bound^2 is the same at 1e-9 and 1e-6 (a scale-invariant NLP), and the ratio to the best sinusoid at
    1e-6 and 1e-1 stays within 2 % of that small-torque limit (optimiser's and re-simulated ratios)."""
    lo, mid = small_torque[1e-9], small_torque[1e-6]
    assert mid.objective_value / 1e-12 == pytest.approx(lo.objective_value / 1e-18, rel=1e-4)
    assert mid.baseline.objective / 1e-12 == pytest.approx(lo.baseline.objective / 1e-18, rel=1e-6)
    limit, limit_rs = lo.ratio_vs_baseline, lo.baseline_ratio_resimulated
    assert 1.8 < limit_rs < 2.1  # an O(1) limit, not the old 99.8
    for tb in (1e-6, 1e-1):
        res = small_torque[tb]
        assert abs(res.ratio_vs_baseline / limit - 1) <= 0.02, (tb, res.ratio_vs_baseline, limit)
        assert abs(res.baseline_ratio_resimulated / limit_rs - 1) <= 0.02, (tb, res.baseline_ratio_resimulated)


def test_same_objective_with_one_thread(thrust, params, tau_bound):
    """OMP_NUM_THREADS=1 (a fresh process) gives the same objective to 1e-4 relative."""
    code = ("import json,sys;from swimoc import Params;from swimoc.ocp import GaitOCP;"
            "from swimoc.ocp.options import PhaseCollocation as P;"
            f"r=GaitOCP('external',Params.paper(0.15,0.4),'thrust',tau_max={tau_bound!r},nodes={MODES})"
            ".solve(P(strokes=3,per_phase=4,keep=1));print(json.dumps(r.objective_value))")
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join([os.getcwd(), env.get("PYTHONPATH", "")])
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert json.loads(out.stdout.strip().splitlines()[-1]) == pytest.approx(thrust.objective_value, rel=1e-4)


# ---------------------------------------------------------------------- units (no IPOPT)
def test_piecewise_constant_gait():
    g = PiecewiseConstant([0.0, 0.3, 1.0], [1.0, -3.0 / 7.0])
    assert g.mean() == pytest.approx(0.0, abs=1e-15)
    assert g(np.array([0.0, 0.29, 0.3, 0.99])) == pytest.approx([1, 1, -3 / 7, -3 / 7])
    assert g(0.5, 1) == 0.0
    assert gait_from_dict(g.to_dict())(0.5) == g(0.5)
    assert parse_gait_spec(g.spec())(0.1) == g(0.1)
    with pytest.raises(ValueError, match="edges"):
        PiecewiseConstant([0.0, 0.5, 0.4, 1.0], [1, 2, 3])


def test_merge_pieces_drops_empty_intervals_and_merges_levels():
    e, v = merge_pieces(np.array([0.0, 0.0, 0.2, 0.5, 0.5, 1.0]), np.array([9.0, 1.0, 1.0, 7.0, -1.0]))
    assert e.tolist() == [0.0, 0.5, 1.0] and v.tolist() == [1.0, -1.0]


def test_objectives_written_once_for_numpy_and_casadi():
    vals = (-0.05, 0.01, 0.3, 2.0)
    x = ca.SX.sym("x", 4)
    for name, obj in OBJECTIVES_BY_NAME.items():
        num = obj.value(CycleValues(*vals, axis=(0.8, 0.6), sense=-1))
        sym = obj.value(CycleValues(x[0], x[1], x[2], x[3], axis=(0.8, 0.6), sense=-1))
        assert float(ca.Function("f", [x], [sym])(vals)) == pytest.approx(num), name
    q = CycleValues(-0.05, 0.01, 0.3, 2.0, axis=(1.0, 0.0), sense=1)
    assert get_objective("thrust").value(q) == pytest.approx(0.05)      # head-first = -dQ_x
    assert get_objective("lateral").value(q) == pytest.approx(0.01)
    assert get_objective("efficiency").value(q) == pytest.approx(0.025)
    with pytest.raises(ValueError, match="unknown objective"):
        get_objective("speed")


def test_start_families_and_patterns():
    assert start_names(3) == ("square1", "square2", "square3", "mixed2", "mixed3")
    st = stroke_pattern("mixed3")
    assert st.H.sum() == pytest.approx(1.0) and st.H.size == 6
    assert st.H[:2].tolist() == pytest.approx([0.25, 0.25])  # the long stroke: half the period
    assert np.dot(st.H, st.signs) == pytest.approx(0.0)      # zero mean torque
    tr = stroke_pattern("square2", transitions=True)
    assert tr.H.size == 8 and tr.signs.tolist() == [1, 0, -1, 0, 1, 0, -1, 0]
    with pytest.raises(ValueError):
        stroke_pattern("triangle2")


def test_ranking_is_deterministic():
    def cand(name, order, obj, ok=True):
        return Candidate(name, "", "screen", 3, 12, ok, "Solve_Succeeded", "Solve_Succeeded", obj, 5, 0.1, 0.0,
                         order, exact_objective=obj)
    cs = [cand("square3", 2, 1.00000), cand("mixed3", 4, 1.000001), cand("square2", 1, 0.9), cand("x", 0, 5, False)]
    for perm in (cs, cs[::-1], cs[1:] + cs[:1]):
        r = rank(perm)
        assert [c.start for c in r] == ["square3", "square2"]  # ties within 1e-4: the earlier start stands


def test_grading_resolves_the_relaxation():
    for phase in (0.5, 1 / 6):
        for m in (4, 6):
            g = grading_for(phase, m, 1.0)
            f0 = (g - 1) / (g**m - 1)
            assert f0 * phase == pytest.approx(0.004 * 6 / m, rel=1e-6) or g == 4.0


def test_more_torque_never_hurts(params):
    """The optimum does not decrease as tau_bound grows (tau_bound in {0.5, 1, 2, 4}), each re-simulated."""
    method = PhaseCollocation(strokes=2, per_phase=4, keep=1)
    vals = []
    for tb in (0.5, 1.0, 2.0, 4.0):
        res = GaitOCP("external", params, "thrust", tau_max=tb, nodes=MODES).solve(method)
        assert res.success, (tb, res.message)
        vals.append(res.resimulated["objective"])
    assert np.all(np.diff(vals) > 0), vals


def test_efficiency_default_is_the_physical_problem_and_converges(params, tau_bound):
    """External efficiency: the default solves |tau~| <= tau_bound with no rate limit (mesh continuation of the
    torque-rate collocation, rate unbounded).  The optimum is smooth: the objective converges as the mesh is
    refined (each doubling changes it less, by more than 2x: measured order ~3) while the peak torque rate stays
    bounded, and it equals the rate-limited optimum (the 5 % ramp is inactive: ramp 0.05 solves the same
    problem).  3 tail modes, K = 10, 20, 40."""
    from dataclasses import replace

    from swimoc.ocp.options import DirectCollocation, TorqueRate
    from swimoc.ocp.unregularised import CONVERGED_RTOL, MeshContinuation

    prob = GaitOCP("external", params, "efficiency", tau_max=tau_bound, nodes=MODES)
    assert prob.physical_default
    res = prob.solve(MeshContinuation((10, 20, 40)))
    assert res.success, res.message
    d = res.to_dict()
    assert d["problem"]["torque_rate"] is None or d["problem"]["torque_rate"]["ramp"] is None
    assert "no torque-rate limit and no regularisation (physical)" in d["problem_solved"]
    rows = d["convergence"]
    assert [r["intervals"] for r in rows] == [10, 20, 40] and all(r["regularisation"] == "none" for r in rows)
    J = np.array([r["objective"] for r in rows])
    steps = np.abs(np.diff(J))
    assert steps[1] < 0.5 * steps[0], J  # converging
    assert steps[1] / J[-1] < CONVERGED_RTOL
    rates = np.array([r["peak_rate"] for r in rows])
    assert rates[-1] < 1.2 * rates[-2] and rates[-1] < 2 * tau_bound / 0.05  # smooth, rate bound inactive
    assert res.resimulated["ok"] and res.resimulated["objective_error"] < 1e-3
    assert isinstance(d["stable"], bool) and len(d["floquet_multipliers"]) > 1
    assert res.ratio_vs_baseline > 1.0
    # the rate-limited problem at the same mesh has the same optimum (its rate bound is inactive)
    rl = replace(prob, torque_rate=TorqueRate(ramp=0.05)).solve(DirectCollocation(intervals=40),
                                                                start=str(res.start_used).split("+")[0]
                                                                if res.start_used != "warm" else "auto", refine=False)
    assert rl.success and rl.objective_value == pytest.approx(res.objective_value, rel=1e-4)


def test_cli_efficiency_default_is_the_physical_mesh_continuation(capsys):
    """``swimoc optimize external --objective efficiency --json`` (no --ramp): the physical problem by the mesh
    continuation K/2, K, 2K, no rate limit, stated; one JSON object on stdout (3 modes, K = 16)."""
    import argparse

    from swimoc.products.ocp_cli import add_optimize_parser, run_optimize

    ap = argparse.ArgumentParser(prog="swimoc")
    add_optimize_parser(ap.add_subparsers(dest="command", required=True))
    args = ap.parse_args(["optimize", "external", "--objective", "efficiency", "--nodes", "3", "--intervals", "16",
                          "--json"])
    code = run_optimize(args)
    out, err = capsys.readouterr()
    assert code == 0, err
    d = json.loads(out)
    assert d["success"] and d["problem"]["torque_rate"]["ramp"] is None and "(physical)" in d["problem_solved"]
    assert [r["intervals"] for r in d["convergence"]] == [8, 16, 32]
    assert isinstance(d["stable"], bool) and "ramp = 0.05" not in err
