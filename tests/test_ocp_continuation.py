"""Continuation over the pieces of the angle formulation (issue #8, swimoc.ocp.continuation).

The restricted control space "joint-angle rate piecewise constant on P pieces" is made to vanish by
doubling P, every piece cut in two (the previous optimum stays feasible) and warm-started.  Checked: the
cut keeps the control; the exact split is a point of the independently assembled 2P-piece NLP with the
same objective and the same constraint residuals; the collocation polynomials reproduce the solution at
its own points; along the continuation the re-simulated objective never falls, the table says which
pieces each level had, and the final level passes the re-simulation checks.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.ocp.continuation import LOSS_RTOL, exact_split, piece_levels, resample, split_pieces
from swimoc.ocp.phase_nlp import PhaseNLP
from swimoc.registry import reference_torque

MODES = 4
ROOT = Path(__file__).resolve().parents[1]


def _step(H, levels, t):
    edges = np.concatenate([[0.0], np.cumsum(H)])
    return np.asarray(levels)[np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(levels) - 1)]


def test_split_pieces_keeps_the_control_and_the_shortest_piece():
    rng = np.random.default_rng(3)
    H = rng.uniform(0.5, 2.0, 7)
    H[2] = 0.0
    H = H / H.sum() * (1.0 - 0.0015)
    H[2] = 0.0015  # too short to be cut in two at min_phase 1e-3
    lev = rng.normal(size=7)
    H2, lev2 = split_pieces(H, lev, 14, min_phase=1e-3)
    assert H2.size == lev2.size == 14
    assert np.isclose(H2.sum(), 1.0, rtol=0, atol=1e-15)
    assert H2.min() >= 1e-3
    assert np.count_nonzero(H2 == H[2]) == 1  # the short piece is kept whole, a long one cut in three
    t = np.linspace(0.0, 1.0, 4001, endpoint=False) + 1.234e-5
    edges = np.cumsum(H)
    far = np.min(np.abs(t[:, None] - edges[None, :]), axis=1) > 1e-9
    np.testing.assert_array_equal(_step(H2, lev2, t)[far], _step(H, lev, t)[far])
    with pytest.raises(ValueError, match="pieces"):
        split_pieces(H, lev, 5)


def _problem():
    p = Params.paper(0.2, 0.7)
    return GaitOCP("internal", p, "turn", tau_max=reference_torque("internal", p), nodes=MODES)


#: The default method on a tiny resolution, continued once: 4 -> 8 pieces.
TINY = {"strokes": 1, "keep": 1, "pieces": 4, "per_phase": 4, "screen_per_phase": 2, "screen_modes": MODES,
        "max_refinements": 0, "max_pieces": 8, "pieces_rtol": 0.0}


@pytest.fixture(scope="module")
def continued():
    pr = _problem()
    return pr, pr.solve(replace(pr.physical_method(), **TINY))


def _fine(res, pieces):
    return [c for c in res.starts if c.success and c.nlp is not None and c.nlp.layout.phases == pieces
            and c.level in ("fine", f"pieces {pieces}")][-1]


def test_exact_split_is_the_same_point_of_the_doubled_nlp(continued):
    pr, res = continued
    c = _fine(res, 4)
    src = c.nlp
    g = float(src.frac[1] / src.frac[0])
    method = res.method
    nlp2 = PhaseNLP(pr, src.form, 8, src.layout.per_phase // 2, method.degree, g, src.scales, method.ipopt,
                    phase_controls=True)
    w2, lam = exact_split(src, c.w, nlp2)
    with pytest.raises(ValueError, match="nlp_to"):
        exact_split(src, c.w, src)  # not the doubled NLP
    assert lam is not None and lam[0].size == nlp2.n_w and lam[1].size == nlp2.n_g

    def residuals(nlp, w):
        d = nlp._nlp_def
        fg = ca.Function("fg", [d["x"], d["p"]], [d["f"], d["g"]])
        f, gv = fg(w, [res.objective_scale, 1.0, 0.0])
        gv = np.asarray(gv, float).ravel()
        viol = np.maximum(nlp.lbg - gv, 0.0) + np.maximum(gv - nlp.ubg, 0.0)
        return float(f), float(np.max(viol))

    f1, v1 = residuals(src, c.w)
    f2, v2 = residuals(nlp2, w2)
    assert f2 == pytest.approx(f1, rel=1e-12)
    assert v2 <= v1 + 1e-12
    def excess(nlp, w):  # bound excess (IPOPT holds bounds to its tolerance)
        return float(np.max(np.maximum(nlp.lbw - w, 0.0) + np.maximum(w - nlp.ubw, 0.0)))

    assert excess(nlp2, w2) <= excess(src, c.w) + 1e-15
    H, lev = piece_levels(src, c.w)
    H2, lev2 = piece_levels(nlp2, w2)
    np.testing.assert_allclose(H2.reshape(-1, 2).sum(axis=1), H, rtol=1e-13)
    np.testing.assert_array_equal(lev2, np.repeat(lev, 2))


def test_resample_reproduces_the_solution_at_its_own_points(continued):
    _, res = continued
    c = _fine(res, 4)
    nlp = c.nlp
    L = nlp.layout
    xs, X, Z, Z0, _, H = L.split(c.w)
    tg = nlp.grid(nlp.unscaled(c.w)["H"])
    ts = tg[:-1, None] + np.diff(tg)[:, None] * nlp.scheme.tau[None, 1:]
    x, z = resample(nlp, c.w, ts.ravel(), side="left")
    np.testing.assert_allclose(x / nlp.scales.x, X.reshape(-1, L.na), rtol=0, atol=1e-10)
    np.testing.assert_allclose(z / nlp.scales.z, Z.reshape(-1, L.nz), rtol=0, atol=1e-10)
    x0, z0 = resample(nlp, c.w, tg[:-1], side="right")
    np.testing.assert_allclose(x0 / nlp.scales.x, xs[:-1], rtol=0, atol=1e-10)
    np.testing.assert_allclose(z0 / nlp.scales.z, Z0, rtol=0, atol=1e-10)
    with pytest.raises(ValueError, match="side"):
        resample(nlp, c.w, tg[:2], side="middle")


def test_continuation_never_loses_and_states_its_levels(continued):
    _, res = continued
    assert res.success, res.message
    rows = [r for r in res.convergence if r.pieces is not None]
    assert [r.pieces for r in rows] == [4, 8]
    J = [r.exact_objective for r in rows]
    assert all(np.isfinite(J))
    assert J[1] >= J[0] * (1.0 - LOSS_RTOL)
    assert res.method.pieces == 8 and res.nlp_size["phases"] == 8
    assert "doubling" in res.problem_solved
    if J[1] > J[0]:  # pieces_rtol = 0: any gain at max_pieces means "not converged", and the result says so
        assert any("not converged" in w for w in res.warnings)
    rs = res.resimulated
    # the reported optimum is the last level (or, where the re-simulated torque exceeded the bound between
    # the collocation points, that level with its torque rows backed off: never more), re-simulated
    # independently (periodic shooting, more modes)
    assert res.objective_value <= J[1] * (1.0 + 1e-3)
    assert rs["objective"] == pytest.approx(res.objective_value, rel=5e-3)
    assert rs["bound_excess"] <= 1e-3


_CHILD = """
import json
from dataclasses import replace
from swimoc import Params
from swimoc.ocp import GaitOCP
from swimoc.registry import reference_torque
p = Params.paper(0.2, 0.7)
pr = GaitOCP("internal", p, "turn", tau_max=reference_torque("internal", p), nodes={modes})
res = pr.solve(replace(pr.physical_method(), **{tiny!r}))
print(json.dumps({{"objective": res.objective_value, "pieces": res.method.pieces}}))
"""


def test_continuation_is_the_same_with_one_thread(continued):
    _, res = continued
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + [v for v in [env.get("PYTHONPATH")] if v])
    out = subprocess.run([sys.executable, "-c", _CHILD.format(modes=MODES, tiny=TINY)], env=env,
                         capture_output=True, text=True, timeout=300, check=True).stdout
    d = json.loads(out.strip().splitlines()[-1])
    assert d["pieces"] == res.method.pieces
    assert d["objective"] == pytest.approx(res.objective_value, rel=1e-6)


def _stored(J, warnings=()):
    return {"convergence": [{"regularisation": "none", "modes": 4, "per_phase": 4, "intervals": 4 * P,
                             "objective": j, "iterations": 1, "peak_rate": None, "pieces": P, "exact_objective": j}
                            for P, j in zip((8, 16, 32), J)],
            "warnings": list(warnings)}


def test_convergence_table_rate_and_extrapolation():
    from swimoc.products.internal_convergence import convergence_table

    L, C = 2.0e-3, 3.0e-4
    J = [L - C * P ** -2.0 for P in (8, 16, 32)]  # second order in the pieces: rate 2, limit L
    t = convergence_table(_stored(J))
    assert [r["pieces"] for r in t["rows"]] == [8, 16, 32]
    assert t["observed_rate"] == pytest.approx(2.0, rel=1e-12)
    assert t["extrapolated"] == pytest.approx(L, rel=1e-12)
    slow = convergence_table(_stored([1.0, 1.1, 1.19]))  # differences 0.1, 0.09: rate 0.15, no extrapolation
    assert slow["observed_rate"] < 1.0 and "extrapolated" not in slow and "asymptotic" in slow["note"]
    grow = convergence_table(_stored([1.0, 1.01, 1.05], ["the continuation over the pieces is not converged"]))
    assert grow["observed_rate"] is None and "extrapolated" not in grow and len(grow["warnings"]) == 1


def test_cli_max_pieces():
    import argparse

    from swimoc.products.ocp_cli import _BadInput, _build, add_optimize_parser

    parser = argparse.ArgumentParser()
    add_optimize_parser(parser.add_subparsers(dest="command", required=True))
    args = lambda *a: parser.parse_args(["optimize", "internal", *a])  # noqa: E731
    from swimoc.registry import swimmer

    default = swimmer("internal").ocp_physical_method
    m = _build(args())[1]
    assert (m.pieces, m.max_pieces, m.strokes) == (default["pieces"], default["max_pieces"], default["strokes"])
    assert m.max_pieces >= 4 * m.pieces  # the default continues over two doublings at least: a limit estimate
    assert _build(args("--max-pieces", "0"))[1].max_pieces is None
    assert _build(args("--max-pieces", "96"))[1].max_pieces == 96
    assert _build(args("--pieces", "64"))[1].max_pieces is None  # beyond the default continuation: none
    assert _build(args("--pieces", "8"))[1].max_pieces == default["max_pieces"]
    with pytest.raises(_BadInput, match="max_pieces"):
        _build(args("--max-pieces", "4"))  # fewer than the search's pieces


def test_a_three_level_continuation_reports_its_extrapolated_limit():
    """4 -> 8 -> 16 pieces: the result carries the limit extrapolated from the measured rate of its own
    levels' re-simulated objectives (or None where they do not shrink), in the result and its JSON, and an
    unconverged continuation's warning quotes it."""
    from swimoc.ocp.extrapolation import doubling_limit

    pr = _problem()
    res = pr.solve(replace(pr.physical_method(), **dict(TINY, max_pieces=16)))
    assert res.success, res.message
    rows = [r for r in res.convergence if r.pieces is not None]
    assert [r.pieces for r in rows] == [4, 8, 16]
    expect = doubling_limit([r.pieces for r in rows], [r.exact_objective for r in rows])
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert "limit_estimate" in d
    if expect is None:
        assert res.limit_estimate is None and d["limit_estimate"] is None
    else:
        assert res.limit_estimate == expect
        assert d["limit_estimate"]["limit"] == pytest.approx(expect.limit, rel=1e-15)
        assert expect.limit >= rows[-1].exact_objective  # a shrinking gain extrapolates upwards
        unconverged = [w for w in res.warnings if "not converged" in w]
        assert all("extrapolated limit" in w for w in unconverged)


def test_a_failed_split_is_listed_and_the_level_restored_from_the_split_control(monkeypatch):
    """If the exact split's solve fails (found at tau_max / 2 on the internal turn: IPOPT left the feasible
    start, max violation 33 after 600 iterations, and the continuation stopped at 12 pieces), the doubled
    level is solved from the split control of the previous optimum instead; the failed split stays in the
    result's starts."""
    from swimoc.ocp import search

    real = search._candidate

    def failing_split(nlp, raw, start, level, order, scale):
        c = real(nlp, raw, start, level, order, scale)
        return replace(c, success=False, return_status="forced_failure") if level.endswith("(split)") else c

    monkeypatch.setattr(search, "_candidate", failing_split)
    pr = _problem()
    res = pr.solve(replace(pr.physical_method(), **TINY))
    assert res.success, res.message
    levels = [(c.level, c.return_status) for c in res.starts if c.level.startswith("pieces")]
    assert levels == [("pieces 8 (split)", "forced_failure"), ("pieces 8", "Solve_Succeeded")]
    rows = [r for r in res.convergence if r.pieces is not None]
    assert [r.pieces for r in rows] == [4, 8]
    assert rows[1].exact_objective >= rows[0].exact_objective * (1.0 - LOSS_RTOL)
    assert res.method.pieces == 8
