"""The fast paths of issue #11 give the same numbers as the plain ones (performance itself: benchmarks/run.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swimoc.validity import Indicators, estimate, flags, use_estimator
from swimoc.validity_batch import estimate_flags, map_errors


def _grid():
    eps = np.geomspace(0.01, 60.0, 29)  # crosses eps 1, 5, 10 and the map's edges
    defl = np.geomspace(1e-5, 10.0, 41)  # crosses 0.25, 0.5 and the tabulated deflections
    E, D = np.meshgrid(eps, defl)
    R = np.where(np.arange(E.size).reshape(E.shape) % 3 == 0, 1.5, 0.15)  # rho > 1 on a third
    D = D.copy()
    D[::7] = np.nan  # not computed (a failed orbit)
    return E, R, D


@pytest.mark.parametrize("swimmer", ["external", "internal"])
def test_vectorised_validity_flags_equal_point_by_point(swimmer):
    from swimoc.physics.nonlinear.validity import linear_model_error_from_deflection

    E, R, D = _grid()
    fast = estimate_flags(E, R, D, swimmer=swimmer, model="linear")
    slow = np.array([flags(estimate(Indicators(eps=e, rho=r, max_deflection=None if math.isnan(d) else d,
                                               swimmer=swimmer, model="linear")))
                     for e, r, d in zip(E.ravel(), R.ravel(), D.ravel())]).reshape(E.shape)
    np.testing.assert_array_equal(fast, slow)
    assert {1, 2, 4, 8, 16, 32, 512} <= {b for b in (1, 2, 4, 8, 16, 32, 512) if np.any(slow & b)}
    for e in (0.02, 0.4, 3.0, 70.0):  # below, inside and above the map's eps range
        d = np.geomspace(1e-6, 20.0, 23)
        ref = [linear_model_error_from_deflection(swimmer, e, x) for x in d]
        np.testing.assert_allclose(map_errors(swimmer, e, d), ref, rtol=1e-12)
    # another model: only rho (and the non-linear-model thresholds) count, as linear_model_estimate says
    other = estimate_flags(E, R, D, swimmer=swimmer, model="nonlinear")
    np.testing.assert_array_equal(other, np.where(R > 1, 32, 0))


def test_vectorised_flags_follow_a_plugged_in_estimator():
    prev = use_estimator(lambda ind: ["from elsewhere"] if ind.eps > 1 else [])
    try:
        out = estimate_flags([0.5, 2.0], [0.15, 0.15], [0.1, 0.1], swimmer="external")
    finally:
        use_estimator(prev)
    np.testing.assert_array_equal(out, [0, 256])


def test_fast_first_order_chunk_flags_equal_point_by_point(monkeypatch):
    import swimoc.atlas.evaluate as ev
    from swimoc.atlas.definition import parse_definition

    d = parse_definition({"atlas": {"name": "fo", "swimmer": "external", "evaluators": ["first_order"]},
                          "physics": {"rho": 0.15}, "gait": {"family": "sinusoid"},
                          "axes": {"eps": [0.5, 2.0, 7.0, 12.0], "amplitude": [0.5, 3.0]}})
    task = {"definition": d.to_dict(), "chunk": 0, "indices": list(range(d.n_points))}
    fast = ev.evaluate_chunk(task)
    monkeypatch.setattr(ev, "_fast_first_order", lambda *a: None)
    slow = ev.evaluate_chunk(task)
    assert fast["values"]["validity_flags"] == slow["values"]["validity_flags"]
    assert set(fast["values"]["validity_flags"]) == {0.0, 4.0, 8.0, 16.0}


def _tiny_records():
    from swimoc.atlas.definition import parse_definition
    from swimoc.atlas.evaluate import evaluate_chunk

    d = parse_definition({"atlas": {"name": "tiny", "swimmer": "external", "evaluators": ["first_order", "orbit"]},
                          "physics": {"rho": 0.15}, "gait": {"family": "sinusoid"},
                          "resolution": {"nodes": 6, "n_time": 64},
                          "axes": {"eps": [0.3, 2.0], "amplitude": [0.5, 9.0]}})
    rec = evaluate_chunk({"definition": d.to_dict(), "chunk": 0, "indices": [0, 1, 3]})  # one point pending
    return d, [rec]


def test_plain_netcdf_writer_gives_the_xarray_file(tmp_path):
    """The run path writes the atlas with netCDF4 directly; loading it gives xarray's own file, bit for bit."""
    xr = pytest.importorskip("xarray")
    from swimoc.atlas.ncwrite import write_plain
    from swimoc.atlas.store import _to_netcdf4, assemble, assemble_plain, write_atlas

    d, recs = _tiny_records()
    prov = {"swimoc": "test"}
    ds = assemble(d, recs, provenance=prov)
    assert "not converged" in " ".join(ds["message"].values.ravel())  # A = 9 at n_time 64: a message string
    enc = {k: ({"zlib": True, "complevel": 4, "_FillValue": np.nan} if v.dtype.kind == "f" else
               {"zlib": True, "complevel": 4}) for k, v in ds.data_vars.items() if v.dtype.kind in "fiu"}
    _to_netcdf4(ds, tmp_path / "xr.nc", enc)
    write_plain(assemble_plain(d, recs, provenance=prov), tmp_path / "plain.nc")
    a, b = xr.load_dataset(tmp_path / "xr.nc"), xr.load_dataset(tmp_path / "plain.nc")
    xr.testing.assert_identical(a, b)
    xr.testing.assert_identical(a, ds)
    for k in a.variables:
        ea, eb = a[k].encoding, b[k].encoding
        for key in ("dtype", "zlib", "shuffle", "complevel", "_FillValue", "coordinates"):
            va, vb = ea.get(key), eb.get(key)
            assert (va is vb) or va == vb or (isinstance(va, float) and math.isnan(va) and math.isnan(vb)), (k, key)
    # a string axis and a string fixed parameter (object coordinates)
    from swimoc.atlas.ncwrite import PlainAtlas

    p = PlainAtlas(coords={"model": (("model",), np.array(["linear", "nonlinear"], dtype=object), {"long_name": "m"}),
                           "family": ((), np.array("sinusoid", dtype=object), {})},
                   data_vars={"x": (("model",), np.array([1.0, np.nan]), {"units": "L"}),
                              "message": (("model",), np.array(["", ""], dtype=object), {}),  # not written
                              "status": (("model",), np.array([1, 0], dtype=np.int8), {"flag_values": np.arange(2, dtype=np.int8)})},
                   attrs={"n": 2, "title": "t"})
    write_atlas(p, tmp_path / "s.nc")
    xr.testing.assert_identical(xr.load_dataset(tmp_path / "s.nc"), p.to_dataset())


def test_condensed_newton_solves_the_same_collocation_equations(monkeypatch):
    """The per-interval condensed Newton and CasADi's rootfinder on the whole system give the same orbit."""
    import swimoc.solvers.orbit_collocation as oc
    from swimoc import InternalSwimmer, Params, Sinusoid, periodic_orbit

    cases = [(InternalSwimmer(Params.paper(0.2, 0.7), "angle"), Sinusoid(0.8, offset=-0.3)),
             (InternalSwimmer(Params.paper(0.2, 0.7), "torque"), Sinusoid(0.5))]
    for model, gait in cases:
        out = {}
        for newton in ("casadi", "condensed"):
            monkeypatch.setattr(oc, "NEWTON", newton)
            out[newton] = periodic_orbit(model, gait, intervals=16)
        a, b = out["casadi"], out["condensed"]
        assert np.allclose(a.dQ, b.dQ, rtol=0, atol=1e-12 * np.linalg.norm(a.dQ))
        assert abs(a.dphi - b.dphi) <= 1e-12 * max(1.0, abs(a.dphi))
        assert b.residual <= 1e-10 and b.success == a.success
        np.testing.assert_allclose(np.abs(b.floquet_multipliers), np.abs(a.floquet_multipliers), rtol=1e-8,
                                   atol=1e-12)
        assert b.stable == a.stable and b.error_estimate == pytest.approx(a.error_estimate, rel=1e-3)


def test_public_names_resolve_and_orbit_caps_agree():
    import swimoc
    import swimoc.solvers
    from swimoc.solvers import orbit, orbit_collocation

    for mod in (swimoc, swimoc.solvers):
        for name in mod.__all__:
            assert getattr(mod, name) is not None, (mod.__name__, name)
    assert orbit.MAX_INTERVALS == orbit_collocation.MAX_INTERVALS


def test_sinusoid_orbits_in_closed_form_equal_the_fft_batch():
    """The atlas's one-harmonic tail gives the generic batched spectral orbits' numbers to round-off."""
    from swimoc import ExternalSwimmer, Params
    from swimoc.solvers.spectral_batch import spectral_orbits
    from swimoc.solvers.spectral_sine import sinusoid_orbits
    from swimoc.validity import indicator_grid

    n = 24
    a = np.linspace(0.05, 10.5, n)
    o = np.where(np.arange(n) % 3 == 0, 0.3, 0.0)
    p = np.where(np.arange(n) % 4 == 0, 0.7, 0.0)

    def inputs(idx, t):
        arg = 2.0 * math.pi * t[None, :] + p[idx, None]
        return np.stack([o[idx, None] + a[idx, None] * np.sin(arg), 2.0 * math.pi * a[idx, None] * np.cos(arg)],
                        axis=1)

    seen = set()
    for eps, M, modes in ((0.05, 256, 10), (3.0, 64, 6)):
        m = ExternalSwimmer(Params.paper(0.15, eps), "angle", modes)
        ref = spectral_orbits(m, [None] * n, n_time=M, inputs=inputs, deflection_x=indicator_grid())
        out = sinusoid_orbits(m, a, o, p, n_time=M, deflection_x=indicator_grid())
        assert out.status == ref.status
        seen.update(ref.status)
        scale = np.linalg.norm(ref.dQ, axis=1)[:, None]
        assert np.all(np.abs(out.dQ - ref.dQ) <= 1e-11 * scale)
        np.testing.assert_allclose(out.torque_max, ref.torque_max, rtol=1e-12)
        np.testing.assert_allclose(out.max_deflection, ref.max_deflection, rtol=1e-12)
        assert np.all(ref.residual < 1e-15) and np.all(out.residual == 0.0) and np.all(out.dphi == 0.0)
    assert seen == {"success", "not_converged"}  # large amplitudes at n_time = 64 miss the tolerance
    with pytest.raises(ValueError, match="angle-driven"):
        sinusoid_orbits(ExternalSwimmer(Params.paper(0.15, 0.4), "torque"), a)
