"""Nonlinear tail vs the paper's linear model: the small-deflection limits and their rates (issue #12).

Measured, not assumed:
* eps -> 0 at fixed amplitude (phi = sin 2 pi t): |dQ_nl - dQ_lin| ~ eps^3 (relative eps^2);
* amplitude -> 0 at fixed eps: the relative difference tends to a *constant* (~1e-3 at eps = 0.4),
  because the linear longitudinal balance drops (gamma-1) y_t y_x (swimoc.physics.nonlinear.limits);
  with that term restored the difference vanishes like A^2;
* a gait without time symmetry: the lateral dQ differs at O(eps^2) (relative O(eps)).
"""

import numpy as np
import pytest

from swimoc.gaits import parse_gait_spec
from swimoc.gaits.sinusoid import Sinusoid
from swimoc.params import Params
from swimoc.physics.external import ExternalSwimmer
from swimoc.physics.nonlinear import NonlinearExternalSwimmer
from swimoc.physics.nonlinear.limits import longitudinal_defect
from swimoc.physics.nonlinear.orbit import mapped_collocation_orbit
from swimoc.solvers import periodic_orbit

ASYM = "expr:sin(2*pi*t)+0.5*sin(4*pi*t+1)"


def _pair(eps, gait, K=16):
    p = Params.paper(0.15, eps)
    lin_model = ExternalSwimmer(p)
    nl = mapped_collocation_orbit(NonlinearExternalSwimmer(p, modes=6), gait, intervals=K)
    lin = periodic_orbit(lin_model, gait)
    return nl, lin, lin_model


def test_eps_to_zero_difference_is_third_order():
    d = {}
    for eps in (0.1, 0.05):
        nl, lin, _ = _pair(eps, Sinusoid(1.0))
        d[eps] = abs(nl.dQ[0] - lin.dQ[0])
    order = np.log2(d[0.1] / d[0.05])
    assert 2.8 < order < 3.2, order


def test_amplitude_to_zero_needs_the_dropped_longitudinal_term():
    rel, rel_fixed = {}, {}
    for A in (0.1, 0.05):
        nl, lin, lin_model = _pair(0.4, Sinusoid(A))
        ddq, _ = longitudinal_defect(lin, lin_model)
        rel[A] = (nl.dQ[0] - lin.dQ[0]) / nl.dQ[0]
        rel_fixed[A] = (nl.dQ[0] - lin.dQ[0] - ddq[0]) / nl.dQ[0]
    # the linear model's own error does not vanish with the amplitude ...
    assert rel[0.05] == pytest.approx(rel[0.1], rel=0.25) and abs(rel[0.05]) > 5e-4
    # ... the restored term accounts for it, leaving an O(A^2) difference
    order = np.log2(rel_fixed[0.1] / rel_fixed[0.05])
    assert 1.8 < order < 2.2, order
    assert abs(rel_fixed[0.05]) < 0.05 * abs(rel[0.05])


def test_lateral_displacement_of_an_asymmetric_gait_differs_at_second_order():
    gait = parse_gait_spec(ASYM)
    d = {}
    for eps in (0.2, 0.1):
        nl, lin, _ = _pair(eps, gait, K=24)
        d[eps] = abs(nl.dQ[1] - lin.dQ[1])
        assert abs(nl.dQ[1]) > abs(lin.dQ[1])  # the linear lateral dQ is low
    order = np.log2(d[0.2] / d[0.1])
    assert 1.8 < order < 2.3, order
