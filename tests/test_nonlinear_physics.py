"""Nonlinear tail: energy balance, symmetries, convergence orders in s and t (issue #12)."""

import numpy as np
import pytest

from swimoc.gaits import parse_gait_spec
from swimoc.gaits.sinusoid import Sinusoid
from swimoc.params import Params
from swimoc.physics.nonlinear import NonlinearExternalSwimmer, NonlinearInternalSwimmer
from swimoc.physics.nonlinear.energy import energy_balance
from swimoc.physics.nonlinear.orbit import mapped_collocation_orbit

P = Params.paper(0.2, 2.0)


@pytest.mark.parametrize("cls, gait", [(NonlinearExternalSwimmer, Sinusoid(1.0)),
                                       (NonlinearInternalSwimmer, Sinusoid(0.8, offset=0.4))],
                         ids=["external", "internal"])
def test_drive_work_equals_dissipation_and_converges_in_time(cls, gait):
    m = cls(P, modes=6)
    imb = [energy_balance(mapped_collocation_orbit(m, gait, intervals=K), m)["imbalance"] for K in (8, 16)]
    assert imb[1] < 1e-5
    assert np.log2(imb[0] / imb[1]) > 4.0  # Radau IIA, d = 3


def test_mirror_symmetry_is_exact():
    m = NonlinearInternalSwimmer(P, modes=5)
    a = mapped_collocation_orbit(m, Sinusoid(0.9, offset=0.3), intervals=12)
    b = mapped_collocation_orbit(m, Sinusoid(-0.9, offset=-0.3), intervals=12)
    assert np.allclose([b.dQ[0], -b.dQ[1], -b.dphi], [a.dQ[0], a.dQ[1], a.dphi], rtol=1e-9, atol=1e-14)
    e = NonlinearExternalSwimmer(P, modes=5)
    gait = parse_gait_spec("expr:sin(2*pi*t)+0.5*sin(4*pi*t+1)")
    mirrored = parse_gait_spec("expr:-(sin(2*pi*t)+0.5*sin(4*pi*t+1))")
    a, b = (mapped_collocation_orbit(e, g, intervals=16) for g in (gait, mirrored))
    assert np.allclose([b.dQ[0], -b.dQ[1]], a.dQ, rtol=1e-9, atol=1e-14)
    # the sinusoid is its own mirror image half a period later: no lateral motion, no turning
    s = mapped_collocation_orbit(e, Sinusoid(1.0), intervals=12)
    assert abs(s.dQ[1]) < 1e-10 * abs(s.dQ[0])


def test_time_reversal_holds_at_first_order_only():
    """Reversing the gait leaves the first-order dQ (an area integral) unchanged; measured: O(eps^2) breaking."""
    fwd = parse_gait_spec("expr:sin(2*pi*t)+0.5*sin(4*pi*t+1)")
    rev = parse_gait_spec("expr:sin(-2*pi*t)+0.5*sin(-4*pi*t+1)")
    d, size = {}, {}
    for eps in (0.2, 0.1):
        m = NonlinearExternalSwimmer(Params.paper(0.15, eps), modes=5)
        a, b = (mapped_collocation_orbit(m, g, intervals=24) for g in (fwd, rev))
        d[eps], size[eps] = np.linalg.norm(a.dQ - b.dQ), np.linalg.norm(a.dQ)
    assert d[0.1] < 0.1 * size[0.1]
    order = np.log2(d[0.2] / d[0.1])
    assert 1.8 < order < 2.3, order


def test_convergence_orders_in_arc_length_and_time():
    """Spectral in the number of modes N, order 5 (Radau IIA d = 3) in the intervals K."""
    p = Params.paper(0.15, 10.0)
    gait = Sinusoid(1.0)
    ref = mapped_collocation_orbit(NonlinearExternalSwimmer(p, modes=9), gait, intervals=32).dQ[0]
    errs_n = [abs(mapped_collocation_orbit(NonlinearExternalSwimmer(p, modes=n), gait, intervals=32).dQ[0] - ref)
              for n in (3, 5)]
    assert errs_n[1] < 1e-2 * errs_n[0]  # two modes buy two decades at eps = 10
    m = NonlinearExternalSwimmer(p, modes=7)
    ref_t = mapped_collocation_orbit(m, gait, intervals=48).dQ[0]
    errs_k = [abs(mapped_collocation_orbit(m, gait, intervals=k).dQ[0] - ref_t) for k in (8, 12)]
    assert np.log(errs_k[0] / errs_k[1]) / np.log(1.5) > 4.0


def test_joint_moment_reaction_matches_the_curvature_at_the_joint():
    """Internal swimmer: the weak-form joint torque eps tau~ equals -theta_s(0) of the series, spectrally in N."""
    gait = Sinusoid(0.8, offset=0.3)
    errs = []
    for n in (4, 8):
        m = NonlinearInternalSwimmer(P, modes=n)
        o = mapped_collocation_orbit(m, gait, intervals=16)
        tau, k0 = np.asarray(o.torque), np.asarray(o.sample("moment0"))
        errs.append(np.max(np.abs(P.eps * tau + k0)) / np.max(np.abs(k0)))
    assert errs[1] < 1e-2 * errs[0] and errs[1] < 1e-3
