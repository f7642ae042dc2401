"""Peak of a periodic signal over its trigonometric interpolant (the orbits' ``torque_max``).

The interpolant is sampled on a grid ``upsample`` (8) times finer than the
samples by one zero-padded inverse FFT (batched over leading axes), from the
signal's harmonics when they are at hand (the single orbit transforms the torque
together with the cargo velocity, :func:`swimoc.solvers.spectral_single.core_single`).
"""

from __future__ import annotations

import numpy as np

from swimoc.solvers.fft import irfft, rfft

__all__ = ["interpolant_peaks"]


def interpolant_peaks(f: np.ndarray, upsample: int = 8, spectrum: np.ndarray | None = None) -> np.ndarray:
    """max |f| over the trigonometric interpolant of periodic samples (last axis), batched.

    Parameters
    ----------
    f : (..., M) array
        Samples of one period on a uniform grid (M even).
    upsample : int
        How much finer the grid of the maximum is (it contains the samples).
    spectrum : (..., M/2 + 1) complex array, optional
        ``numpy.fft.rfft(f)`` when at hand (not modified).

    Returns
    -------
    numpy.float64 or ndarray
        One maximum per signal.
    """
    M = f.shape[-1]
    F = rfft(f) if spectrum is None else spectrum.copy()
    F[..., -1] *= 0.5  # split the Nyquist term
    fine = irfft(F, M * upsample)  # (zero-padded to the finer grid) / upsample
    if f.ndim == 1:  # one signal: float maxima (ndarray methods, no numpy dispatch)
        return np.float64(max(max(fine.max(), -fine.min()) * upsample, f.max(), -f.min()))
    peak = np.maximum(np.max(fine, axis=-1), -np.min(fine, axis=-1)) * upsample
    return np.maximum(peak, np.maximum(np.max(f, axis=-1), -np.min(f, axis=-1)))
