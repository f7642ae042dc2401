"""Validity estimator of the linear model (issue #12): the tabulated map against a direct computation."""

import math

import pytest

from swimoc.gaits.sinusoid import Sinusoid
from swimoc.params import Params
from swimoc.physics.nonlinear.compare import compare_models
from swimoc.physics.nonlinear.validity import linear_model_error, linear_model_error_from_deflection


def test_map_agrees_with_a_direct_computation_off_the_grid():
    eps, amp = 0.7, 0.8  # between grid nodes of results/nonlinear/validity_external
    direct = compare_models("external", Params.paper(0.15, eps), Sinusoid(amp), modes=8, intervals=24)
    assert direct["error_estimate"] < 1e-4
    est = linear_model_error("external", eps, amp)
    assert est == pytest.approx(direct["rel_dQ"], rel=0.35)


def test_known_regimes():
    # a couple of % at the paper's eps = 0.4, A = 1; past 10 % at eps = 10; far off (wrong sign) at eps = 30
    assert 0.01 < linear_model_error("external", 0.4, 1.0) < 0.04
    assert linear_model_error("external", 10.0, 1.0) > 0.1
    assert linear_model_error("external", 30.0, 1.0) > 1.0
    # below the map: the measured eps^2 law
    a, b = linear_model_error("external", 0.01, 1.0), linear_model_error("external", 0.02, 1.0)
    assert b / a == pytest.approx(4.0, rel=1e-9)
    assert math.isfinite(linear_model_error("internal", 0.7, 0.8, "dphi"))


@pytest.mark.parametrize("args, match", [(("external", -1.0, 1.0), "eps"), (("external", 1.0, float("nan")), "amplitude"),
                                         (("mid", 1.0, 1.0), "swimmer"), (("external", 1.0, 1.0, "dphi"), "quantity")])
def test_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        linear_model_error(*args)


def test_deflection_reading_and_warning():
    from swimoc.physics.external import ExternalSwimmer
    from swimoc.solvers import periodic_orbit
    from swimoc.validity import indicators, orbit_warnings

    # the reference gait itself: reading by its linear deflection gives back the map value
    for eps, amp in ((0.4, 1.0), (5.0, 0.5)):
        orbit = periodic_orbit(ExternalSwimmer(Params.paper(0.15, eps)), Sinusoid(amp))
        ind = indicators(orbit)
        assert linear_model_error_from_deflection("external", eps, ind.max_deflection) == pytest.approx(
            linear_model_error("external", eps, amp), rel=0.05)
    ok = periodic_orbit(ExternalSwimmer(Params.paper(0.15, 0.4)), Sinusoid(1.0))
    bad = periodic_orbit(ExternalSwimmer(Params.paper(0.15, 10.0)), Sinusoid(1.0))  # ~40 % off
    assert not any("validity map" in w for w in orbit_warnings(ok))
    assert any("validity map" in w for w in orbit_warnings(bad))
