"""Optimal control reads the swimmer registry: a family registered under a new name is solved like the original."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from swimoc import registry
from swimoc.ocp import DirectCollocation, GaitOCP
from swimoc.ocp.rate_candidate import StartCandidate
from swimoc.params import Params

P = Params.paper(0.15, 0.4)
METHOD = DirectCollocation(intervals=20, degree=3)


@pytest.fixture()
def twin():
    """The external family registered again as 'external_twin' (removed afterwards)."""
    fam = dataclasses.replace(registry.swimmer("external"), name="external_twin",
                              models=dict(registry.swimmer("external").models))
    registry.register_swimmer(fam)
    try:
        yield fam
    finally:
        registry.swimmers.unregister("external_twin")


def _solve(name):
    return GaitOCP(name, P, "thrust", tau_max=2.468, nodes=4, torque_rate=0.05).solve(METHOD, start="square2")


def test_a_registered_family_is_optimised_like_the_one_it_copies(twin):
    ref, res = _solve("external"), _solve("external_twin")
    assert ref.success and res.success
    # no swimmer-name branch anywhere on the way: the same NLP, baseline, re-simulation and first order
    assert res.objective_value == ref.objective_value
    assert res.baseline.objective == ref.baseline.objective
    assert res.resimulated["objective"] == ref.resimulated["objective"]
    assert res.first_order["objective"] == ref.first_order["objective"]
    assert res.leading_order_bound == ref.leading_order_bound
    # the bound is the first-order thrust bound eps |C| (tau / T0)^2, above what the optimum reaches
    from swimoc.theory.external import C, T0

    assert ref.leading_order_bound == pytest.approx(P.eps * abs(C(P)) * (2.468 / T0(P)) ** 2, rel=1e-12)
    assert ref.objective_value < ref.leading_order_bound


def test_unknown_families_and_objectives_are_refused_by_the_registry(twin):
    with pytest.raises(ValueError, match="swimmer must be one of"):
        GaitOCP("nonesuch", P)
    with pytest.raises(ValueError, match="not valid for the external_twin swimmer"):
        GaitOCP("external_twin", P, "turn")
    with pytest.raises(ValueError, match="alpha_max applies to the internal swimmer only"):
        GaitOCP("external_twin", P, alpha_max=1.0)
    # defaults come from the family: tail modes, angle bound, anchor
    wide = dataclasses.replace(twin, name="wide_twin", ocp_modes=6, ocp_angle_max=0.9, rotation_objectives=(),
                               models=dict(twin.models))
    registry.register_swimmer(wide)
    try:
        pr = GaitOCP("wide_twin", P)
        assert (pr.nodes, pr.angle_bound, pr.phi_anchor) == (6, 0.9, "mean")
        assert GaitOCP("wide_twin", P, phi_max=0.5).angle_bound == 0.5
    finally:
        registry.swimmers.unregister("wide_twin")
    assert GaitOCP("internal", P, "turn").phi_anchor == "start" and GaitOCP("internal", P).alpha_limit == 1.2


def test_start_candidates_are_typed_with_one_failure_convention():
    res = _solve("external")
    cands = res.starts
    assert all(isinstance(c, StartCandidate) for c in cands)
    won = next(c for c in cands if c.start == res.start_used)
    assert won.success and won.raise_for_status() is won and won.status == 0
    assert won.objective == pytest.approx(res.objective_value, rel=0, abs=0)
    assert won.to_dict().keys() == {"start", "description", "success", "return_status", "ipopt_status",
                                    "objective", "iterations", "wall_s", "torque_max", "max_violation"}
    assert won["return_status"] == won.return_status  # the mapping access of the former dicts
    bad = StartCandidate("square9", message="cannot build")
    assert not bad.success and bad.status == 1 and set(bad.to_dict()) == {
        "start", "success", "return_status", "message", "iterations", "wall_s"}
    from swimoc.ocp.result import OCPError

    with pytest.raises(OCPError, match="cannot build"):
        bad.raise_for_status()
    trivial = dataclasses.replace(won, success=False, return_status="trivial_solution")
    assert trivial.status == 2
    assert np.isfinite(res.to_dict()["starts"][0]["objective"])  # JSON still carries them


def test_checks_are_typed_records_that_still_read_as_mappings():
    from swimoc import ExternalSwimmer, periodic_orbit
    from swimoc.ocp.checks import FirstOrderCheck, Resimulation

    res = _solve("external")
    rs, fo = res.resimulated, res.first_order
    assert isinstance(rs, Resimulation) and isinstance(fo, FirstOrderCheck)
    assert rs.success and rs.raise_for_status() is rs and fo.success
    assert rs["objective"] == rs.objective and rs.get("orbit") is rs.orbit and "orbit" not in rs.to_dict()
    # the re-simulated objective, recomputed here from the optimal torque alone (spectral orbit, 12 modes,
    # zero-mean torque as the re-simulation uses): the head-first displacement -dQ . e1
    g = res.gait
    orbit = periodic_orbit(ExternalSwimmer(P, "torque", modes=12), g.plus(-g.mean()), n_time=4096)
    assert rs.objective == pytest.approx(-orbit.dQ[0], rel=1e-6)
    assert fo.to_dict()["ratio_to_resimulated"] == pytest.approx(fo.objective / rs.objective, rel=1e-12)
    d = res.to_dict()  # JSON keys shipped before stay
    assert {"dQ", "dphi", "objective", "objective_error", "ok", "method"} <= set(d["resimulated"])
    assert {"dQ", "dphi", "objective", "energy", "theory", "bound"} <= set(d["first_order"])
    failed = Resimulation(ok=False, status="solver failed")
    from swimoc.ocp.result import OCPError

    with pytest.raises(OCPError, match="solver failed"):
        failed.raise_for_status()


def test_phase_records_follow_the_same_failure_convention():
    from swimoc.ocp.records import Candidate, Validation
    from swimoc.ocp.result import OCPError

    nan = float("nan")
    cand = Candidate("square1", "one stroke", "screen", 4, 24, False, "trivial_solution", "Solve_Succeeded", 0.0, 10,
                     0.1, 0.0, 0)
    assert cand.status == 2 and not cand.success
    with pytest.raises(OCPError, match="trivial_solution"):
        cand.raise_for_status()
    val = Validation(objective=nan, dQ=(nan, nan), dphi=nan, energy=nan, objective_error=float("inf"),
                     torque_peak=nan, bound_excess=nan, angle_peak=None, angle_excess=nan, ok=False, stable=False,
                     floquet_multipliers=(), neutral_multipliers={}, newton_iterations=0, periodicity_residual=nan,
                     modes=8, method="shooting", wall_s=0.0, status="re-simulation failed: CVODES")
    assert not val.success
    with pytest.raises(OCPError, match="CVODES"):
        val.raise_for_status()


def test_first_order_check_of_a_sinusoidal_torque_is_the_papers_closed_form():
    """Unit test of validate.first_order, no IPOPT: tau~ = T sin 2 pi t drives phi0 = -(T / 2 pi T0) cos 2 pi t at
    leading order, so dQ . e1 = eps C (2 pi)^2 A J1(A) with A = T / (2 pi T0) (paper, eq. Horiz), and the
    actuation work is mean(tau~^2) / T0 = T^2 / (2 T0)."""
    from scipy.special import j1

    from swimoc import Sinusoid
    from swimoc.ocp.validate import first_order
    from swimoc.theory.external import C, T0

    T = 2.0
    fo = first_order(GaitOCP("external", P, "thrust", tau_max=T), Sinusoid(T), {}, np.zeros(1))
    A = T / (2 * np.pi * T0(P))
    assert fo.success and fo.dQ[0] == pytest.approx(P.eps * C(P) * (2 * np.pi) ** 2 * A * j1(A), rel=1e-9)
    assert abs(fo.dQ[1]) < 1e-12 and fo.objective == pytest.approx(-fo.dQ[0], rel=1e-12)
    assert fo.energy == pytest.approx(T**2 / (2 * T0(P)), rel=1e-9)
    assert fo.bound == pytest.approx(P.eps * abs(C(P)) * (T / T0(P)) ** 2, rel=1e-12) and fo.objective < fo.bound
