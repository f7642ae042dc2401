"""The stochastic-DP reachability bound (swimoc.planning.reachability): closed forms, convergence, policies."""

import math

import numpy as np
import pytest

from swimoc.planning.execute import Noise
from swimoc.planning.feedback import PursuitOptions, cycle_map_plant, pursuit
from swimoc.planning.library import GaitLibrary
from swimoc.planning.problem import Target
from swimoc.planning.reachability import Controls, ReachOptions, policy_monte_carlo, solve_reachability

IDLE = Controls(("idle",), np.zeros((1, 2)), np.zeros(1))


A, RMAX, DT = 0.2, 0.8, 1e-4  # absorbing disc, killing circle, D_t per cycle (step sigma 0.014)


def _diffusion_hit(h):
    """Pure diffusion (no control), absorbing disc A, V = 0 beyond RMAX, a budget long enough for equilibrium."""
    o = ReachOptions(tol=A, radius=RMAX, h=h, step=1, budget=2500, boundary=0.0)
    return solve_reachability(IDLE, Noise(D_r=0.0, D_t=DT), o)


def test_pure_diffusion_matches_the_annulus_hitting_probability():
    # 2-D Brownian motion from |r| = d between an absorbing disc A and a killing circle RMAX:
    # P(hit A first) = ln(RMAX / d) / ln(RMAX / A) (harmonic in the annulus).  The DP looks once per
    # step (Gaussian steps of sigma = sqrt(2 D_t)): the overshoot moves each boundary outwards by
    # 0.5826 sigma (Siegmund's correction, zeta(1/2) / sqrt(2 pi)), A -> A - 0.58 sigma, RMAX -> RMAX + 0.58 sigma.
    # The slowest mode decays like exp(-(pi / (RMAX - A))^2 D_t t): 2500 cycles leave ~1e-3.
    d = np.array([0.3, 0.5, 0.7])
    sh = 0.5826 * math.sqrt(2 * DT)
    exact = np.log((RMAX + sh) / d) / np.log((RMAX + sh) / (A - sh))
    errs = []
    for h in (0.05, 0.025):
        R = _diffusion_hit(h)
        got = R.probability(np.column_stack([d, np.zeros_like(d)]))
        errs.append(float(np.max(np.abs(got - exact))))
    assert errs[1] < 0.01
    # halving h shrinks the error (not at a clean rate: the discs are grid staircases)
    assert errs[1] < errs[0]


def test_pure_rotational_noise_never_reaches_a_target_outside_the_disc():
    # idle with heading noise only: the target circles the swimmer at fixed distance
    o = ReachOptions(tol=0.05, radius=0.6, h=0.02, step=4, budget=400)
    R = solve_reachability(IDLE, Noise(D_r=1e-2, D_t=0.0), o)
    assert float(R.probability(np.array([0.2, 0.1]))) < 1e-3
    assert float(R.probability(np.array([0.02, 0.01]))) == pytest.approx(1.0)


def test_turn_sense_and_travel_time_noise_free():
    # forward is body -x; a target at body +y needs a clockwise quarter turn (dphi < 0) then 0.45 L of travel
    v, w = 2e-3, math.pi / 2 / 200
    straight = Controls(("straight",), np.array([[-v, 0.0]]), np.zeros(1))
    cw = straight.union(Controls(("cw",), np.zeros((1, 2)), np.array([-w])))
    ccw = straight.union(Controls(("ccw",), np.zeros((1, 2)), np.array([w])))
    o = ReachOptions(tol=0.05, radius=0.8, h=0.02, step=4, budget=200 + 260, record=(200 + 200,))
    start = np.array([0.0, 0.5])
    R_cw, R_ccw = solve_reachability(cw, Noise(), o), solve_reachability(ccw, Noise(), o)
    assert float(R_cw.probability(start)) > 0.9          # 200 turning + 225 travel cycles <= 460
    assert float(R_cw.probability(start, 400)) < 0.1      # ...but not within 400
    assert float(R_ccw.probability(start)) < 0.1          # the counter-clockwise way needs 3 quarter turns


def _small_case():
    v, u = 3e-3, 2e-3
    lib = GaitLibrary(swimmer="internal", names=("straight", "ccw", "cw"), specs=("s", "l", "r"),
                      dQ=np.array([[-v, 0.0], [-0.8 * v, 0.0], [-0.8 * v, 0.0]]), dphi=np.array([0.0, u, -u]),
                      torque=np.zeros(3), cruise=0, torque_max=1.0)
    noise = Noise(D_r=2e-3, D_t=2e-5)
    return lib, noise, (-0.4, 0.1)


def test_grid_convergence_and_the_policy_realises_its_value():
    lib, noise, target = _small_case()
    ctl = Controls.from_library(lib)
    vals = {}
    for h in (0.04, 0.02, 0.01):
        o = ReachOptions(tol=0.05, radius=0.7, h=h, step=8, budget=280, keep_policy=(h == 0.02))
        R = solve_reachability(ctl, noise, o)
        vals[h] = float(R.probability(np.array(target)))
        if h == 0.02:
            R02 = R
    d1, d2 = abs(vals[0.04] - vals[0.02]), abs(vals[0.02] - vals[0.01])
    assert d2 < 0.03 and d2 < d1 + 1e-3       # converging: the successive changes shrink
    # the DP value is the value of its own policy: Monte Carlo on the cycle-map plant agrees
    mc = policy_monte_carlo(R02, target, trials=3000, seed=1)
    assert abs(mc["success_rate"] - vals[0.02]) < 3 * mc["stderr"] + 0.03


def test_policy_is_no_worse_than_the_pursuit_law_on_the_cycle_map_plant():
    lib, noise, target = _small_case()
    o = ReachOptions(tol=0.05, radius=0.7, h=0.02, step=4, budget=280, keep_policy=True)
    R = solve_reachability(Controls.from_library(lib), noise, o)
    # the pursuit law with the same budget (its give-up limit max_factor * nominal + k = 280 cycles)
    nominal = math.hypot(*target) / lib.speed[0]
    popts = PursuitOptions(k=4, max_factor=(280 - 4) / nominal)
    seeds = range(40)
    runs = [pursuit(lib, None, Target(*target), noise, s, 0.05, popts, plant=cycle_map_plant(lib, noise))
            for s in seeds]
    p_pursuit = float(np.mean([r.success for r in runs]))
    se_p = math.sqrt(max(p_pursuit * (1 - p_pursuit), 0.05) / len(runs))
    mc = policy_monte_carlo(R, target, trials=2000, seed=2)
    bound = float(R.probability(np.array(target)))
    assert mc["success_rate"] + 2 * mc["stderr"] + 2 * se_p >= p_pursuit
    assert bound + 0.03 + 2 * se_p >= p_pursuit


def test_bad_options_name_the_parameter():
    with pytest.raises(ValueError, match="boundary"):
        ReachOptions(boundary=2.0)
    with pytest.raises(ValueError, match="step"):
        ReachOptions(step=0)
    with pytest.raises(ValueError, match="Controls"):
        Controls(("a", "b"), np.zeros((1, 2)), np.zeros(1))
