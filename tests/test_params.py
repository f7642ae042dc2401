"""Parameters: the paper's defaults, the NOTES corrections, dimensional inputs, validation."""

import math

import pytest

from swimoc import Params


def test_paper_defaults_match_notes():
    p = Params.paper(rho=0.15, eps=0.4)
    L = math.log(1000.0)
    # NOTES item 2: gamma = 0.5 (log 1000 + 0.5) / (log 1000 - 0.5) = 0.578..., not ~0.5
    assert p.gamma == pytest.approx(0.5 * (L + 0.5) / (L - 0.5), rel=1e-14)
    assert p.gamma == pytest.approx(0.57803, abs=1e-5)
    # NOTES item 1: eta = 1.5 rho (log + lambda_perp), eta_rot = 2 rho^3 (log + lambda_perp)
    assert p.eta == pytest.approx(1.5 * 0.15 * (L + 0.5), rel=1e-14)
    assert p.eta_rot == pytest.approx(2 * 0.15**3 * (L + 0.5), rel=1e-14)


def test_dimensional_machin_number():
    """eps = xi_perp omega L^4 / B (eq. Machin) with B = pi E r_f^4 / 4.

    The paper's worked example prints eps = 8 mu omega (L/r_f)^4 / ((log(L/r_f) + lambda_perp) E);
    eq. (Machin) with eq. (xi) gives 16 instead of 8 (xi_perp = 4 pi mu / (log + lambda_perp)).
    We follow the definition; this test pins the factor 2 between the two.
    """
    L, rf, mu, E, omega = 1e-4, 1e-7, 8.9e-4, 1e11, 10.0
    p = Params.from_dimensional(L=L, a=1.5e-5, r_f=rf, mu=mu, omega=omega, E=E)
    xi_perp = 4 * math.pi * mu / (math.log(L / rf) + 0.5)
    assert p.eps == pytest.approx(xi_perp * omega * L**4 / (math.pi * E * rf**4 / 4), rel=1e-12)
    printed = 8 * mu * omega * (L / rf) ** 4 / ((math.log(L / rf) + 0.5) * E)
    assert p.eps == pytest.approx(2 * printed, rel=1e-12)
    # the same through B = pi E r_f^4 / 4
    q = Params.from_dimensional(L=L, a=1.5e-5, r_f=rf, mu=mu, omega=omega, B=math.pi * E * rf**4 / 4)
    assert q == p


def test_other_slenderness():
    p = Params.from_slenderness(0.2, 0.1, rf_over_L=1e-2, lambda_par=0.0, lambda_perp=0.0)
    assert p.gamma == pytest.approx(0.5)
    assert p.eta == pytest.approx(1.5 * 0.2 * math.log(100.0))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(rho=0.0, eps=0.4), "rho"),
        (dict(rho=-0.1, eps=0.4), "rho"),
        (dict(rho=0.15, eps=0.0), "eps"),
        (dict(rho=0.15, eps=-1.0), "eps"),
        (dict(rho=float("nan"), eps=0.4), "rho"),
        (dict(rho=0.15, eps=float("inf")), "eps"),
        (dict(rho=0.15, eps=0.4, rf_over_L=2.0), "rf_over_L"),
        (dict(rho=0.15, eps=0.4, rf_over_L=0.9, lambda_par=-1.0), "lambda_par"),
    ],
)
def test_invalid_values_name_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Params.from_slenderness(**kwargs)


def test_direct_construction_validated_and_frozen():
    with pytest.raises(ValueError, match="eta_rot"):
        Params(eps=0.1, rho=0.1, gamma=0.5, eta=1.0, eta_rot=0.0)
    p = Params.paper(0.15, 0.4)
    with pytest.raises(AttributeError):
        p.eps = 1.0  # frozen
    assert p.with_eps(0.1).eps == 0.1 and p.with_eps(0.1).rho == p.rho


def test_dimensional_needs_exactly_one_stiffness():
    with pytest.raises(ValueError, match="exactly one"):
        Params.from_dimensional(L=1e-4, a=1e-5, r_f=1e-7, mu=1e-3, omega=1.0)
    with pytest.raises(ValueError, match="omega"):
        Params.from_dimensional(L=1e-4, a=1e-5, r_f=1e-7, mu=1e-3, omega=-1.0, E=1e9)
