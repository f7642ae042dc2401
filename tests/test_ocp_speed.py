"""The cheap parts of the phase-transcription search (issue #11) keep its answers.

* **Screening cap.** A screening start that reaches ``screen_max_iter`` IPOPT iterations is stopped and
  listed (status ``'screen_iteration_cap'``), and solved again without the cap only if it may still
  compete (:func:`swimoc.ocp.screening._to_resume`: a rule on values only, whatever the order of the
  starts).  With every start capped (so every start solved again) the search returns the uncapped
  search's answer exactly; the default external thrust problem never reaches the default cap, so its
  answer is the uncapped one.
* **Open-loop stability of a servo orbit** (:mod:`swimoc.ocp.open_loop`, the torque drive linearised along
  the servo orbit) against the periodic shooting of the torque drive itself: a servo orbit that follows
  the angle of a known open-loop orbit (a piecewise-constant joint torque; its multipliers by CVODES
  shooting, checked against the collocation solver in ``test_ocp_internal_phase``) has that orbit's
  open-loop multiplier: measured 2e-6 on 16 graded pieces per torque piece, 8e-5 on 8 (asserted: 2e-5,
  and a 4x gain).
* **Open-loop monodromy against finite differences**: the torque drive, driven by the servo's joint torque
  (integrated beside the servo orbit, no linearisation), reproduces the servo orbit, and central
  differences of its period map give the linearisation's monodromy.
* **Shooting's variational block.** The monodromy block the periodic shooting integrates (the periodic
  states and those they depend on) equals central finite differences of its own period map.
"""

from __future__ import annotations

import random
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.ocp.formulation import Formulation
from swimoc.ocp.open_loop import OpenLoopLinearisation
from swimoc.ocp.options import PhaseCollocation
from swimoc.ocp.records import Candidate
from swimoc.ocp.screening import PRUNE_GAP, SCREEN_CAP_STATUS, _to_resume
from swimoc.ocp.shooting import Shooting, merge_pieces
from swimoc.registry import reference_torque

SMALL = PhaseCollocation(strokes=2, per_phase=4, keep=1, max_refinements=0)


@pytest.fixture(scope="module")
def internal():
    return GaitOCP("internal", Params.paper(0.2, 0.7), "turn", tau_max=0.3, nodes=4)


@pytest.fixture(scope="module")
def external():
    p = Params.paper(0.15, 0.4)
    return GaitOCP("external", p, "thrust", tau_max=reference_torque("external", p))


def _cand(name, order, objective, success=True, status="Solve_Succeeded"):
    return Candidate(start=name, description="", level="screen", modes=4, intervals=8, success=success,
                     return_status=status, ipopt_status=status, objective=objective, iterations=5, wall_s=0.0,
                     max_violation=0.0, order=order, exact_objective=objective if success else float("nan"),
                     w=np.zeros(3))


def test_resume_rule_depends_on_values_only():
    best = _cand("a", 0, 1.0)
    near = _cand("b", 1, 1.0 - 0.5 * PRUNE_GAP, False, SCREEN_CAP_STATUS)
    far = _cand("c", 2, 1.0 - 2.0 * PRUNE_GAP, False, SCREEN_CAP_STATUS)
    failed = _cand("d", 3, 0.5, False, "Infeasible_Problem_Detected")
    cands = [best, near, far, failed]
    capped = [(near, "st_b", "w0_b"), (far, "st_c", "w0_c")]
    assert [c.start for c, *_ in _to_resume(cands, capped)] == ["b"]
    for seed in range(4):  # the order the starts are listed in changes nothing
        rng = random.Random(seed)
        shuffled = rng.sample(cands, len(cands))
        assert [c.start for c, *_ in _to_resume(shuffled, capped)] == ["b"]
    # no start converged: every capped start is solved again, in start order
    assert [c.start for c, *_ in _to_resume([near, far, failed], capped)] == ["b", "c"]


def test_every_start_capped_gives_the_uncapped_answer(external):
    free = external.solve(replace(SMALL, screen_max_iter=None))
    capped = external.solve(replace(SMALL, screen_max_iter=3))
    assert free.success and capped.success
    stopped = [c for c in capped.starts if c.return_status == SCREEN_CAP_STATUS]
    screened = {c.start for c in capped.starts if c.level == "screen"}
    # listed, never silent: every start hit the 3-iteration cap, none counts as a success ...
    assert {c.start for c in stopped} == screened and all(c.iterations == 3 and not c.success for c in stopped)
    # ... and, since none converged, each was solved again without the cap: the uncapped run's result
    again = [c for c in capped.starts if c.level == "screen" and c.return_status != SCREEN_CAP_STATUS]
    first = {c.start: c for c in free.starts if c.level == "screen"}
    assert sorted(c.start for c in again) == sorted(first)
    for c in again:
        assert (c.objective, c.iterations, c.return_status) == (first[c.start].objective,
                                                                first[c.start].iterations, first[c.start].return_status)
    assert capped.start_used == free.start_used
    assert capped.objective_value == pytest.approx(free.objective_value, rel=1e-12)
    assert capped.to_dict()["method"]["screen_max_iter"] == 3


def test_default_external_thrust_never_reaches_the_default_cap(external):
    method = PhaseCollocation()
    assert method.screen_max_iter is not None and method.screen_max_iter < method.ipopt.max_iter
    res = external.solve(method)
    screen = [c for c in res.starts if c.level == "screen"]
    assert res.success and screen
    # no screening start stopped: every IPOPT run is the uncapped one, so the answer is the uncapped answer
    assert all(c.return_status != SCREEN_CAP_STATUS and c.iterations < method.screen_max_iter for c in screen)
    assert res.ratio_vs_baseline >= 1.93 and res.resimulated["objective_error"] < 5e-3


def test_open_loop_multiplier_of_a_servo_orbit_against_torque_shooting(internal):
    """The servo follows alpha(t) of the torque drive's periodic orbit under a two-level joint torque
    (knots graded towards each torque switch, where alpha bends fast); its open-loop multiplier tends to
    that orbit's own (the torque drive's monodromy by shooting)."""
    edges, torque = np.array([0.0, 0.4, 1.0]), np.array([0.3, -0.2])
    sht = Shooting(internal, "torque", 4, {"alpha": 1.0}, 1.0)
    ref = sht.orbit(edges, torque, {})
    assert ref.periodicity_residual < 1e-8 and ref.stable is False
    mu_ref = ref.floquet_multipliers[0]
    ia = sht.form.index("alpha")
    errs = []
    for n in (8, 16):
        x = np.array([ref.samples[k][0] for k in sht.form.names]) / sht.S
        knots, alpha = [0.0], [float(ref.samples["alpha"][0])]
        for k in range(2):  # the torque orbit's alpha at knots t_j = t_k + T (j / n)^2
            prev = edges[k]
            for tj in edges[k] + (edges[k + 1] - edges[k]) * (np.arange(1, n + 1) / n) ** 2:
                xf, _ = sht.step(x, [torque[k] / sht.c_scale, tj - prev])
                x, prev = np.array(xf)[:, -1], tj
                knots.append(float(tj))
                alpha.append(float(x[ia] * sht.S[ia]))
        knots, alpha = np.array(knots), np.array(alpha)
        alpha[-1] = alpha[0]
        rates = np.diff(alpha) / np.diff(knots)
        sha = Shooting(internal, "angle", 4, {"alpha": 1.0}, float(np.max(np.abs(rates))))
        servo = sha.orbit(knots, rates, {k: float(ref.samples[k][0]) for k in sha.form.names if k in ref.samples},
                          tol=1e-9)
        assert servo.periodicity_residual < 1e-8 and servo.stable  # the servo loop itself relaxes
        out = OpenLoopLinearisation(sha).period(knots, rates, {k: float(servo.samples[k][0]) for k in sha.form.names})
        # one period from the servo orbit's state reproduces it
        assert out["periodicity_residual"] < 1e-8 and out["pieces"] == 2 * n
        assert out["stable"] is False
        errs.append(abs(out["floquet_multipliers"][0] - mu_ref))
    assert errs[1] < 2e-5 and errs[1] < errs[0] / 4


def test_shooting_monodromy_block_against_finite_differences(internal):
    edges, rates = np.array([0.0, 0.3, 1.0]), np.array([6.0, -6.0 * 0.3 / 0.7])
    sh = Shooting(internal, "angle", 4, {"alpha": 1.0}, 6.0)
    orb = sh.orbit(edges, rates, {"alpha": -0.9})
    x0 = np.array([orb.samples[n][0] for n in sh.form.names]) / sh.S
    pieces = merge_pieces(edges, rates)
    _, M, _, _ = sh._period(x0, pieces)
    var = sh.var
    assert set(sh.periodic) <= set(var) and np.all(np.isfinite(M[np.ix_(var, var)]))
    fd = np.zeros((len(var), len(var)))
    for j, i in enumerate(var):
        d = 1e-5
        xp, xm = x0.copy(), x0.copy()
        xp[i] += d
        xm[i] -= d
        fd[:, j] = (sh._period(xp, pieces)[0][var] - sh._period(xm, pieces)[0][var]) / (2 * d)
    assert np.max(np.abs(M[np.ix_(var, var)] - fd)) < 1e-7 * max(1.0, np.max(np.abs(fd)))  # measured 2e-9


def test_open_loop_monodromy_against_finite_differences_of_the_torque_drive(internal):
    edges, rates = np.array([0.0, 0.3, 1.0]), np.array([6.0, -6.0 * 0.3 / 0.7])
    sh = Shooting(internal, "angle", 4, {"alpha": 1.0}, 6.0)
    servo = sh.orbit(edges, rates, {"alpha": -0.9})
    x0 = {n: float(servo.samples[n][0]) for n in sh.form.names}
    lin = OpenLoopLinearisation(sh).period(edges, rates, x0)
    # the nonlinear torque drive (algebraic unknowns eliminated), its torque the servo's at every instant
    xh, ch, h, _, rhs, tau_expr = sh._sym
    ft = Formulation.build(internal, "torque", 4)
    y, z = ca.SX.sym("y", ft.na), ca.SX.sym("z", ft.nz)
    g = ft.alg(y, z, tau_expr)
    f = ca.substitute(ft.ode(y, z, tau_expr), z, -ca.solve(ca.jacobian(g, z), ca.substitute(g, z, ca.DM.zeros(ft.nz))))
    F = ca.integrator("pair", "cvodes", {"x": ca.vertcat(xh, y), "p": ca.vertcat(ch, h), "ode": h * ca.vertcat(rhs, f)},
                      0.0, 1.0, {"abstol": 1e-12, "reltol": 1e-12, "max_num_steps": 200000})
    xs0 = np.array([x0[n] for n in sh.form.names]) / sh.S
    per = [i for i, p in enumerate(ft.periodic) if p]

    def period(y0):
        X = np.concatenate([xs0, y0])
        for k in range(rates.size):
            X = np.array(F(x0=X, p=[rates[k] / sh.c_scale, edges[k + 1] - edges[k]])["xf"]).ravel()
        return X[xs0.size:]
    y0 = np.array([x0[n] for n in ft.names])
    y1 = period(y0)
    assert np.max(np.abs(y1[per] - y0[per])) < 1e-8  # the servo orbit is an open-loop orbit of its torque
    s = np.array([sh.S[sh.form.index(n)] for n in ft.names])[per]  # the linearisation's (scaled) states
    fd = np.zeros((len(per), len(per)))
    for j, i in enumerate(per):
        d = 1e-6 * s[j]
        yp, ym = y0.copy(), y0.copy()
        yp[i] += d
        ym[i] -= d
        fd[:, j] = (period(yp)[per] - period(ym)[per]) / (2 * d) * s[j] / s
    assert np.max(np.abs(lin["monodromy"] - fd)) < 1e-6 * np.max(np.abs(fd))
    mu = np.linalg.eigvals(fd)
    assert abs(lin["floquet_multipliers"][0] - mu[np.argmax(np.abs(mu))]) < 1e-6
