"""Real FFTs along the last axis with little per-call overhead (the spectral orbit's FFTs are short).

:func:`rfft` and :func:`irfft` compute exactly what ``numpy.fft.rfft(a)`` and
``numpy.fft.irfft(a, n)`` compute (the same pocketfft kernels, the same
normalisation) but call numpy's FFT ufuncs directly: the Python wrapper of
``numpy.fft`` costs about as much as a 256-point transform.  Where those
ufuncs are not available (another numpy), they are the ``numpy.fft`` functions.
``tests/test_spectral_fast.py`` checks both agree bit for bit.
"""

from __future__ import annotations

import numpy as np

__all__ = ["rfft", "irfft", "DIRECT"]

try:  # numpy >= 2.0: the gufuncs behind numpy.fft (private, hence the fallback)
    from numpy.fft import _pocketfft_umath as _pfu

    _RFFT_EVEN, _IRFFT = _pfu.rfft_n_even, _pfu.irfft
except (ImportError, AttributeError):  # pragma: no cover - older or different numpy
    _RFFT_EVEN = _IRFFT = None

_AXES = [(-1,), (), (-1,)]


def _direct_ok() -> bool:
    if _RFFT_EVEN is None:
        return False
    try:
        a = np.arange(16.0) ** 2 % 7.0
        A = np.empty(9, dtype=complex)
        _RFFT_EVEN(a, 1, axes=_AXES, out=A)
        b = np.empty(16)
        _IRFFT(A, 1.0 / 16, axes=_AXES, out=b)
        return bool(np.array_equal(A, np.fft.rfft(a)) and np.array_equal(b, np.fft.irfft(A, 16)))
    except Exception:  # pragma: no cover - a changed private interface
        return False


#: True when the direct ufunc calls are used (checked once against numpy.fft at import).
DIRECT = _direct_ok()


def rfft(a: np.ndarray) -> np.ndarray:
    """``numpy.fft.rfft(a, axis=-1)`` of a float64 array whose last axis has even length."""
    n = a.shape[-1]
    if not DIRECT or n % 2 or a.dtype != np.float64:
        return np.fft.rfft(a, axis=-1)
    return _RFFT_EVEN(a, 1, axes=_AXES, out=np.empty(a.shape[:-1] + (n // 2 + 1,), dtype=complex))


def irfft(a: np.ndarray, n: int) -> np.ndarray:
    """``numpy.fft.irfft(a, n, axis=-1)`` of a complex128 array (last axis: harmonics 0 .. n/2 or fewer)."""
    if not DIRECT or a.dtype != np.complex128:
        return np.fft.irfft(a, n=n, axis=-1)
    return _IRFFT(a, 1.0 / n, axes=_AXES, out=np.empty(a.shape[:-1] + (n,)))
