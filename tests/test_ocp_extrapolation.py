"""The extrapolated limit of a doubling sequence (swimoc.ocp.extrapolation) and its use by the continuation
over the pieces."""

import json
import math

import numpy as np
import pytest

from swimoc.ocp.continuation import pieces_limit
from swimoc.ocp.extrapolation import RATIO_AGREEMENT, LimitEstimate, doubling_limit
from swimoc.ocp.records import ConvergenceRow


@pytest.mark.parametrize("p", [0.5, 1.0, 2.0, 3.0])
def test_an_algebraic_rate_is_measured_and_its_limit_recovered(p):
    """J(P) = L - C P^-p on P = 8, 16, 32, 64: the measured order is p and the limit L, to round-off; the
    error estimate is the last level's true distance from L."""
    L, C = 1.1e-3, 3e-3
    P = np.array([8, 16, 32, 64])
    J = L - C * P ** (-p)
    est = doubling_limit(P, J)
    assert est.order == pytest.approx(p, rel=1e-9)
    assert est.ratio == pytest.approx(2.0 ** -p, rel=1e-9)
    assert est.limit == pytest.approx(L, rel=1e-12)
    assert est.error == pytest.approx(L - J[-1], rel=1e-9)
    assert est.asymptotic and len(est.ratios) == 2 and est.levels == (16, 32, 64)


def test_a_sequence_off_its_asymptotic_regime_is_flagged_and_the_error_is_no_bound():
    """The internal turn's piece continuation shape: a jump, then shrinking differences.  The ratios
    disagree (13 then 0.13), so the estimate is flagged as indicative only."""
    J = [9.351e-4, 9.461e-4, 1.0896e-3, 1.1085e-3]
    est = doubling_limit([8, 16, 32, 64], J)
    r = (J[3] - J[2]) / (J[2] - J[1])
    assert est.ratio == pytest.approx(r)
    assert est.limit == pytest.approx(J[3] + (J[3] - J[2]) * r / (1 - r))
    assert not est.asymptotic
    assert "only indicative" in est.phrase()
    assert max(est.ratios[-2:]) > RATIO_AGREEMENT * min(est.ratios[-2:])


def test_no_estimate_without_a_measured_contraction():
    assert doubling_limit([8, 16], [1.0, 2.0]) is None  # two values: no rate
    assert doubling_limit([8, 16, 32], [1.0, 2.0, 3.0]) is None  # not shrinking
    assert doubling_limit([8, 16, 32], [1.0, 2.0, 1.5]) is None  # oscillating
    assert doubling_limit([8, 16, 32], [1.0, 1.0, 1.5]) is None  # a zero difference before the last
    est = doubling_limit([8, 16, 32], [1.0, 2.0, 2.0])  # converged
    assert est.limit == 2.0 and est.error == 0.0


@pytest.mark.parametrize("levels, values, name", [
    ([8, 16], [1.0, 2.0, 3.0], "same length"),
    ([8, 16, 24], [1.0, 2.0, 3.0], "double"),
    ([8, 16, 32], [1.0, float("nan"), 3.0], "finite"),
])
def test_bad_input_names_the_problem(levels, values, name):
    with pytest.raises(ValueError, match=name):
        doubling_limit(levels, values)


def test_the_continuation_table_feeds_the_estimate_and_it_serialises():
    """pieces_limit reads the pieces rows' exact objectives (not the NLP values, not the screening rows)."""
    L = 2.0e-3

    def row(P, nlp_value, exact):
        return ConvergenceRow("none", 4, 4, 4 * P, nlp_value, 10, pieces=P, exact_objective=exact)

    table = [ConvergenceRow("none", 4, 2, 16, 5.0, 10)] + [row(P, 9.9, L - 1e-3 / P) for P in (8, 16, 32)]
    est = pieces_limit(table)
    assert isinstance(est, LimitEstimate)
    assert est.limit == pytest.approx(L, rel=1e-12) and est.order == pytest.approx(1.0)
    assert est.asymptotic is None and "unconfirmed" in est.phrase()  # three levels: one ratio
    d = json.loads(json.dumps(est.to_dict()))
    assert set(d) == {"limit", "error", "ratio", "order", "ratios", "asymptotic", "levels"}
    assert d["levels"] == [8, 16, 32] and math.isclose(d["limit"], L)
    assert pieces_limit(table[:3]) is None
