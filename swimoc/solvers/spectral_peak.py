"""Peak of a periodic signal over its trigonometric interpolant (the orbits' ``torque_max``).

:func:`interpolant_peaks` samples the interpolant on a grid ``upsample`` (8) times finer than
the samples by one zero-padded inverse FFT (batched over leading axes);
:func:`interpolant_peak` returns the same maximum for one signal, evaluating the finer grid
only in the sample intervals that can exceed the largest sample.
"""

from __future__ import annotations

import math

import numpy as np

from swimoc.solvers.accuracy import ROUNDOFF
from swimoc.solvers.fft import rfft

__all__ = ["interpolant_peak", "interpolant_peaks"]


def interpolant_peaks(f: np.ndarray, upsample: int = 8) -> np.ndarray:
    """max |f| over the trigonometric interpolant of periodic samples (last axis), batched."""
    M = f.shape[-1]
    F = np.fft.rfft(f, axis=-1)
    F[..., -1] *= 0.5  # split the Nyquist term
    fine = np.fft.irfft(F, n=M * upsample, axis=-1)  # (zero-padded to the finer grid) / upsample
    if f.ndim == 1:  # one signal: float maxima (ndarray methods, no numpy dispatch)
        return np.float64(max(max(fine.max(), -fine.min()) * upsample, f.max(), -f.min()))
    peak = np.maximum(np.max(fine, axis=-1), -np.min(fine, axis=-1)) * upsample
    return np.maximum(peak, np.maximum(np.max(f, axis=-1), -np.min(f, axis=-1)))


def _tables(M: int, upsample: int) -> dict:
    """Per (M, upsample), cached: ``E[j, k] = exp(2 pi i k j / M)`` (the samples; None past M = 512),
    ``R[r, k] = exp(+-2 pi i k r / (upsample M))`` for the fine offsets r = 1 .. upsample - 1 on both sides
    of a sample, the harmonic weights ``w`` of the interpolant (1, 2, .., 2, 1: the Nyquist term split)
    and ``(2 pi k)^2``; k = 0 .. M/2."""
    key = (M, upsample)
    hit = _TABLES.get(key)
    if hit is None:
        k = np.arange(M // 2 + 1)
        R = np.exp((2j * math.pi / (M * upsample)) * np.multiply.outer(np.arange(1, upsample), k))
        w = np.full(k.size, 2.0)
        w[0] = w[-1] = 1.0
        hit = {"E": np.exp((2j * math.pi / M) * np.multiply.outer(np.arange(M), k)) if M <= 512 else None,
               "R": np.vstack([R, R.conj()]), "w": w, "k2": (2.0 * math.pi * k) ** 2}
        for a in hit.values():
            if a is not None:
                a.setflags(write=False)
        if len(_TABLES) >= 4:
            _TABLES.clear()
        _TABLES[key] = hit
    return hit


_TABLES: dict = {}
#: Samples past which :func:`interpolant_peak` evaluates the whole finer grid by one inverse FFT.
PEAK_LOCAL_MAX = 12


def interpolant_peak(f: np.ndarray, upsample: int = 8, spectrum: np.ndarray | None = None) -> float:
    """:func:`interpolant_peaks` of one periodic signal (1-D), evaluated only where the finer grid can exceed the samples.

    Between two samples the trigonometric interpolant exceeds the larger of them
    (in absolute value) by at most ``h^2 max|f''| / 8`` (``h = 1/M``: the error of
    linear interpolation), and ``max|f''| <= sum_k (2 pi k)^2 |a_k|`` over its
    harmonic amplitudes.  So only the intervals next to a sample within that
    bound of the largest one can hold a larger value on the finer grid; the
    interpolant is summed at the fine points on both sides of those samples (one
    or two at each extremum of a smooth signal).  When more than
    :data:`PEAK_LOCAL_MAX` samples qualify, the finer grid is evaluated whole
    (:func:`interpolant_peaks`).  The same maximum as :func:`interpolant_peaks` to round-off
    (``tests/test_spectral_fast.py``).

    Parameters
    ----------
    f : (M,) array
        Samples of one period on a uniform grid (M even).
    upsample : int
        How much finer the grid of the maximum is.
    spectrum : (M/2 + 1,) complex array, optional
        ``numpy.fft.rfft(f)`` when at hand.

    Returns
    -------
    float
        ``max |f|`` over the finer grid (which contains the samples).
    """
    M = f.shape[-1]
    tb = _tables(M, upsample)
    C = (rfft(f) if spectrum is None else spectrum) * tb["w"]  # M f(t) = Re sum_k C_k e^{2 pi i k t}
    bound = float(np.abs(C) @ tb["k2"]) / (8.0 * M**3)  # h^2/8 * max|f''|
    g = np.abs(f)
    top = float(g.max())
    j = (g >= top - bound * (1.0 + 1e-9) - 4.0 * ROUNDOFF * top).nonzero()[0]
    if j.size > PEAK_LOCAL_MAX:
        return float(interpolant_peaks(f, upsample))
    E = tb["E"]
    Ej = E[j] if E is not None else np.exp((2j * math.pi / M) * np.multiply.outer(j, np.arange(C.size)))
    vals = ((tb["R"] * C) @ Ej.T).real  # M f(t_j +- r h / upsample)
    return max(top, float(vals.max()) / M, -float(vals.min()) / M)
