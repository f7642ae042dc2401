"""The parametric (compiled) outputs and algebraic solution equal the model's own DAE functions."""

from __future__ import annotations

import numpy as np
import pytest

from swimoc import ExternalSwimmer, InternalSwimmer, Params


@pytest.mark.parametrize("kind,drive", [("internal", "angle"), ("internal", "torque"), ("external", "angle")])
def test_parametric_outputs_equal_the_models_own_functions(kind, drive):
    from swimoc.solvers.parametric_outputs import parametric_outputs

    model = (InternalSwimmer if kind == "internal" else ExternalSwimmer)(Params.paper(0.3, 0.45), drive, 5)
    po = parametric_outputs(model)
    assert po is not None and parametric_outputs(model) is po  # cached per (class, drive, modes)
    dae = model.dae
    rng = np.random.default_rng(4)
    nt = 9
    x, z, u = rng.normal(scale=0.3, size=(dae.nx, nt)), rng.normal(size=(dae.nz, nt)), \
        rng.normal(scale=0.5, size=(dae.nu, nt))
    ref = dae.evaluate_outputs(x, z, u)
    got = po.outputs(x, z, u, model.param_values())
    assert list(got) == list(ref)
    for name in ref:
        assert got[name].shape == ref[name].shape, name
        np.testing.assert_allclose(got[name], ref[name], rtol=1e-13, atol=1e-13 * max(1.0, np.abs(ref[name]).max()))
    zr = dae.algebraic_solution()(x, u)
    np.testing.assert_allclose(po.algebraic(x, u, model.param_values()), zr, rtol=1e-13,
                               atol=1e-13 * np.abs(zr).max())
    # another parameter value through the same functions: the other model's own numbers
    other = (InternalSwimmer if kind == "internal" else ExternalSwimmer)(Params.paper(0.15, 0.8), drive, 5)
    assert parametric_outputs(other) is po
    zo = other.dae.algebraic_solution()(x, u)
    np.testing.assert_allclose(po.algebraic(x, u, other.param_values()), zo, rtol=1e-13, atol=1e-13 * np.abs(zo).max())


def test_jit_falls_back_to_none_when_compiling_is_impossible(monkeypatch):
    import casadi as ca

    import swimoc.solvers.jit as jit

    x = ca.SX.sym("x", 2)
    fns = [ca.Function("swimoc_test_f", [x], [ca.sin(x) * x[0]])]
    monkeypatch.setattr(jit, "STATUS", jit.STATUS)  # restored afterwards
    import shutil

    monkeypatch.setattr(jit, "_compiler", lambda: shutil.which("false"))  # a "compiler" that always fails
    assert jit.compiled(fns, "swimoc_test") is None and jit.STATUS.startswith("failed")
    monkeypatch.setattr(jit, "_compiler", lambda: None)
    assert jit.compiled(fns, "swimoc_test") is None and jit.STATUS == "no compiler"
    monkeypatch.setattr(jit, "ENABLED", False)
    assert jit.compiled(fns, "swimoc_test") is None and jit.STATUS == "disabled"


def test_jit_cache_compiles_once_then_loads(monkeypatch, tmp_path):
    import casadi as ca

    import swimoc.solvers.jit as jit

    if jit._compiler() is None or not jit.ENABLED:
        pytest.skip("no C compiler here")
    monkeypatch.setattr(jit, "STATUS", jit.STATUS)
    monkeypatch.setenv("SWIMOC_JIT_CACHE", str(tmp_path))
    x = ca.SX.sym("x", 3)
    f = ca.Function("swimoc_test_g", [x], [ca.sin(x) * x[0] + ca.exp(x[2])])
    first = jit.compiled([f], "swimoc_test_cache")
    assert first is not None and jit.STATUS == "compiled"
    assert [p.name for p in tmp_path.iterdir() if p.suffix == ".so"][0].startswith("swimoc_test_cache-")
    second = jit.compiled([f], "swimoc_test_cache")
    assert second is not None and jit.STATUS == "cached" and len(list(tmp_path.iterdir())) == 1
    v = np.array([0.3, -1.2, 0.7])
    ref = np.array(f(v), dtype=float)
    for g in (first[0], second[0]):
        np.testing.assert_allclose(np.array(g(v), dtype=float), ref, rtol=1e-15, atol=0)
    g = ca.Function("swimoc_test_g", [x], [ca.cos(x)])  # other source: another library
    assert jit.compiled([g], "swimoc_test_cache") is not None and jit.STATUS == "compiled"
    monkeypatch.setenv("SWIMOC_JIT_CACHE", "0")  # no cache: compiled in a temporary directory
    assert jit.cache_dir() is None
    assert jit.compiled([f], "swimoc_test_cache") is not None and jit.STATUS == "compiled"
