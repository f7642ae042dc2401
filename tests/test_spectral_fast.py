"""The fast paths of one spectral orbit (issue #11) give the numbers of the plain paths they replace.

Plain paths kept as references: ``numpy.fft``, :func:`interpolant_peaks` (whole finer
grid), the batched :func:`_core_batch`, a gait's own ``__call__``, the public
validity-map reader, and the indicators computed from ``max |tail_shape|``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from swimoc import ExternalSwimmer, Params, Sinusoid, periodic_orbit, velocity_modulated
from swimoc.gaits import parse_gait_spec
from swimoc.solvers.fft import DIRECT, irfft, rfft
from swimoc.solvers.spectral import _core_batch, _transfer
from swimoc.solvers.spectral_peak import interpolant_peaks
from swimoc.solvers.spectral_single import core_single


@pytest.fixture(scope="module")
def models():
    p = Params.paper(0.15, 0.4)
    return {d: ExternalSwimmer(p, d) for d in ("angle", "torque")}


def test_direct_fft_calls_are_numpy_fft_bit_for_bit():
    rng = np.random.default_rng(0)
    assert DIRECT  # numpy >= 2 (the pinned environment): the direct path is the one measured
    for shape in [(16,), (256,), (2, 256), (3, 4, 64)]:
        a = rng.normal(size=shape)
        A = np.fft.rfft(a, axis=-1)
        assert np.array_equal(rfft(a), A)
        for n in (shape[-1], 8 * shape[-1]):
            assert np.array_equal(irfft(A, n), np.fft.irfft(A, n=n, axis=-1))


@pytest.mark.parametrize("M", [16, 256])
def test_torque_peak_from_given_harmonics_is_the_peak_of_the_samples(M):
    """The single orbit hands its torque harmonics to the peak: the same number, bit for bit; and the peak
    between samples is found (a cosine whose maximum falls half-way between two samples)."""
    t = np.arange(M) / M
    rng = np.random.default_rng(M)
    for f in (np.exp(3 * np.sin(2 * np.pi * t)), np.sign(np.sin(2 * np.pi * t)), rng.normal(size=M)):
        S = np.fft.rfft(f)
        assert interpolant_peaks(f, spectrum=S) == interpolant_peaks(f)
        assert np.array_equal(S, np.fft.rfft(f))  # the given harmonics are not modified
    f = np.cos(2 * np.pi * (t - 0.5 / M))
    assert interpolant_peaks(f) > f.max() and interpolant_peaks(f) == pytest.approx(1.0, abs=1e-4 / M)


@pytest.mark.parametrize("drive,gait", [("angle", Sinusoid(2.0)), ("angle", velocity_modulated(1.0, 0.5)),
                                        ("torque", Sinusoid(2.0, offset=0.3))])
def test_single_orbit_core_equals_the_batched_core(models, drive, gait):
    model = models[drive]
    M = 256
    tr = _transfer(model, M)
    u = model.inputs(gait, tr["t"])
    one = core_single(model, tr, u, M, 0.1)
    ref = _core_batch(model, u[None], M, 0.1, full=True)
    scale = {"c": np.abs(ref["c"]).max(), "Q": np.abs(ref["Q"]).max(), "z": np.abs(ref["z"]).max()}
    for key in ("c", "Q", "z"):
        np.testing.assert_allclose(one[key], ref[key][0], rtol=0, atol=1e-13 * scale[key])
    for key in ("Qdot", "torque", "phidot", "ux", "uy", "tip"):
        r = ref["out"][key][0]
        np.testing.assert_allclose(one["out"][key], r, rtol=0, atol=1e-13 * np.abs(r).max())
    np.testing.assert_allclose(one["dQ"], ref["dQ"][0], rtol=1e-11, atol=1e-15)
    assert one["dphi"] == pytest.approx(float(ref["dphi"][0]), rel=1e-11, abs=1e-15)
    floor = float(ref["floor"][0])  # the round-off floor: estimates at round-off level agree to a fraction of it
    for key, atol in (("e_dq", 0.1 * floor), ("e_dphi", 0.1 * floor), ("res", 1e-14), ("ppeak", 0.0),
                      ("floor", 0.0), ("tail", 1e-12)):
        assert one[key] == pytest.approx(float(np.ravel(ref[key])[0]), rel=1e-9, abs=atol), key
    assert one["torque_max"] == float(interpolant_peaks(ref["out"]["torque"][0]))


def test_stacked_outputs_are_the_plain_outputs(models):
    model = models["angle"]
    tr = _transfer(model, 64)
    u = model.inputs(Sinusoid(1.5), tr["t"])
    fc = np.random.default_rng(3).normal(size=(model.numpy_functionals().shape[0], 64))
    z, out = model.numpy_post(fc, u)
    z2, out2, buf = model.numpy_post(fc, u, stacked=True)
    assert np.array_equal(z, z2) and np.array_equal(buf[:2], out["Qdot"]) and np.array_equal(buf[2], out["torque"])
    assert all(np.array_equal(out[k], out2[k]) for k in out)


@pytest.mark.parametrize("gait", [Sinusoid(1.0), Sinusoid(-2.5, offset=0.3, phase=0.7), velocity_modulated(1.0, 0.5),
                                  parse_gait_spec("expr:sin(2*pi*t)+0.3*cos(4*pi*t)")])
def test_fast_drive_inputs_are_the_gaits_own_values(models, gait):
    for M in (16, 256):
        t = np.arange(M) / M
        for model in models.values():
            ref = np.vstack([gait(t)] + ([gait(t, 1)] if model.drive == "angle" else []))
            assert np.array_equal(model.inputs(gait, t), ref)
    t = np.linspace(-0.5, 1.5, 40)  # times outside [0, 1): the plain path (wrapped by the gait)
    assert np.array_equal(models["angle"].inputs(gait, t), np.vstack([gait(t), gait(t, 1)]))


def test_cached_validity_map_reader_is_the_public_function():
    from swimoc.physics.nonlinear.validity import _map_error, linear_model_error_from_deflection

    for swimmer in ("external", "internal"):
        for eps in [0.01, 0.05, 0.3, 0.4, 2.0, 50.0, 80.0]:
            for d in [1e-300, 1e-6, 3e-3, 0.05, 0.2, 0.6, 2.0, 1e300]:
                a = linear_model_error_from_deflection(swimmer, eps, d)
                b = _map_error(swimmer, eps, d)
                assert a == b or (math.isnan(a) and math.isnan(b)), (swimmer, eps, d)


@pytest.mark.parametrize("eps,amp,codes", [(0.4, 1.0, set()), (0.4, 4.0, {"deflection_severe", "validity_map"}),
                                           (2.0, 1.0, {"eps"})])
def test_orbit_warnings_still_fire_outside_validity(eps, amp, codes):
    """Validity warnings of the fast orbit: the same as the estimate from the plain indicators."""
    from swimoc.validity import Indicators, estimate, indicator_grid

    orbit = periodic_orbit(ExternalSwimmer(Params.paper(0.15, eps), "angle"), Sinusoid(amp))
    y = orbit.tail_shape(indicator_grid())
    plain = estimate(Indicators(eps=eps, rho=0.15, max_deflection=float(np.max(np.abs(y))), swimmer="external",
                                model="linear"))
    assert list(orbit.warnings) == plain
    assert codes <= {w.code for w in orbit.warnings}
    if not codes:
        assert orbit.warnings == []
