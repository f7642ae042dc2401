"""The fast evaluation paths of the orbit solvers give the same numbers as the plain ones."""

from __future__ import annotations

import numpy as np
import pytest

from swimoc import ExternalSwimmer, InternalSwimmer, Params


@pytest.mark.parametrize("kind,drive", [("internal", "angle"), ("internal", "torque"), ("external", "torque")])
def test_buffered_casadi_evaluation_equals_the_function_call(kind, drive):
    model = (InternalSwimmer if kind == "internal" else ExternalSwimmer)(Params.paper(0.2, 0.7), drive)
    dae = model.dae
    rng = np.random.default_rng(1)
    nt = 7
    x, z, u = rng.normal(size=(dae.nx, nt)), rng.normal(size=(dae.nz, nt)), rng.normal(size=(dae.nu, nt))
    got = dae.evaluate_outputs(x, z, u)
    ref = dae.functions()["outputs"].map(nt)(x, z, u)
    ref = ref if isinstance(ref, (list, tuple)) else [ref]
    for (name, a), r in zip(got.items(), ref):
        r = np.array(r, dtype=float)
        assert np.array_equal(a, r[0] if r.shape[0] == 1 else r), name
    zs = dae.algebraic_solution()
    assert np.array_equal(zs(x, u), np.array(zs.f.map(nt)(x, u), dtype=float))
    x[0, 3] = np.nan  # non-finite inputs propagate (no stale buffer contents)
    assert np.isnan(zs(x, u)[:, 3]).all() and np.isfinite(zs(x, u)[:, :3]).all()


def test_warm_start_reproduces_the_coarse_collocation_polynomials():
    """Refined start from a K-interval level: exact for states of degree d and algebraics of degree d-1."""
    from swimoc.solvers.collocation import CollocationScheme
    from swimoc.solvers.orbit_collocation import _w_from_level

    scheme, K, d = CollocationScheme(3, "radau"), 4, 3
    tk = np.arange(K) / K
    t_st = (tk[:, None] + scheme.tau[None, 1:] / K).ravel()
    fx = lambda t: np.vstack([1 + t - 2 * t**2 + 3 * t**3, 0.5 * t**2])  # degree 3 = d
    fz = lambda t: np.vstack([2 - t + 5 * t**2])  # degree 2 = d - 1
    lv = {"K": K, "xs": fx(tk), "Xst": fx(t_st), "Zst": fz(t_st)}
    w = _w_from_level(lv, scheme, 2 * K)
    tk2 = np.arange(2 * K) / (2 * K)
    t2 = (tk2[:, None] + scheme.tau[None, 1:] / (2 * K)).ravel()
    nx, nz = 2, 1
    xs = w[:2 * K * nx].reshape(2 * K, nx).T
    Xst = w[2 * K * nx:2 * K * nx + 2 * K * d * nx].reshape(2 * K * d, nx).T
    Zst = w[2 * K * nx + 2 * K * d * nx:].reshape(2 * K * d, nz).T
    assert np.allclose(xs, fx(tk2), atol=1e-13) and np.allclose(Xst, fx(t2), atol=1e-13)
    assert np.allclose(Zst, fz(t2), atol=1e-13)
