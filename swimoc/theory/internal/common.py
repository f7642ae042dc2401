"""Shared pieces of the internal swimmer's theory: validation, exact x-integrals, Chebyshev quadrature in time."""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from typing import Any, Callable

import numpy as np
import numpy.polynomial.chebyshev as npcheb

__all__ = ["check_alpha", "ALPHA_MAX"]

#: The theory is restricted to ``|alpha| <= ALPHA_MAX = pi/2`` (paper, Section 4; the bound itself, where the
#: tail touches the cargo, is the paper's Fig. 5 case and W, V are analytic up to it).
ALPHA_MAX = 0.5 * math.pi

Gait = Callable[..., Any]


# --------------------------------------------------------------------------- validation
def check_alpha(alpha: Any, name: str = "alpha") -> np.ndarray:
    """Return ``alpha`` as a float array, checking it is finite with ``|alpha| <= pi/2``.

    Parameters
    ----------
    alpha : array_like
        Joint angle(s).
    name : str
        Name used in the error message.

    Raises
    ------
    ValueError
        If an entry is not finite or ``|alpha| > pi/2`` (the internal swimmer's
        physical range, paper Section 4; round-off of 1e-12 on the bound is accepted).
    """
    a = np.asarray(alpha, dtype=float)
    if a.size == 0:
        return a
    amax = float(np.max(np.abs(a)))
    if not math.isfinite(amax):
        raise ValueError(f"{name} must be finite")
    if not amax <= ALPHA_MAX + 1e-12:
        raise ValueError(f"{name} must satisfy |{name}| <= pi/2 (internal swimmer, paper Sec. 4); got max |{name}| = {amax:.6g}")
    return a


def _check_method(method: str) -> str:
    if method not in ("line", "area"):
        raise ValueError(f"method must be 'line' or 'area', got {method!r}")
    return method


# ---------------------------------------------------------------- exact polynomials in x
# A polynomial is a tuple of Fractions, index = power of x.
def _p_int0(p: tuple) -> tuple:
    """Antiderivative vanishing at x = 0."""
    return (Fraction(0),) + tuple(c / (k + 1) for k, c in enumerate(p))


def _p_int_to1(p: tuple) -> tuple:
    """``x -> int_x^1 p``."""
    q = _p_int0(p)
    return (sum(q, Fraction(0)),) + tuple(-c for c in q[1:])


def _p_der(p: tuple) -> tuple:
    d = tuple(k * c for k, c in enumerate(p))[1:]
    return d if d else (Fraction(0),)


def _p_mul(p: tuple, q: tuple) -> tuple:
    r = [Fraction(0)] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        for j, b in enumerate(q):
            r[i + j] += a * b
    return tuple(r)


def _p_mean(p: tuple) -> Fraction:
    """``int_0^1 p dx``."""
    return sum((c / (k + 1) for k, c in enumerate(p)), Fraction(0))


def _cantilever(f: tuple) -> tuple:
    r"""``F = int_0^x int_0^x1 int_x2^1 int_x3^1 f`` (eqs. y1, p1): ``F'''' = f``,
    ``F(0) = F'(0) = 0``, ``F''(1) = F'''(1) = 0``."""
    return _p_int0(_p_int0(_p_int_to1(_p_int_to1(f))))


_X = (Fraction(0), Fraction(1))
_XM1 = (Fraction(-1), Fraction(1))


@dataclass(frozen=True)
class _XConstants:
    """Exact x-integrals of the clamped-free basis ``Pc`` (load 1) and ``Px`` (load x)."""

    Pc: tuple
    Px: tuple
    m0c: Fraction  # int Pc
    m0x: Fraction  # int Px
    m1c: Fraction  # int x Pc
    m1x: Fraction  # int x Px
    k0c: tuple  # (int Pc', int (x-1) Pc'')  -> k0c[0] + gamma k0c[1]
    k0x: tuple
    k1c: tuple  # (int x Pc', int x (x-1) Pc'')
    k1x: tuple
    qcc: Fraction  # int Pc'              (a1: coefficient of U0y^2)
    qcx: Fraction  # int (Px' + x Pc')    (a1: coefficient of U0y vartheta0)
    qxx: Fraction  # int x Px'            (a1: coefficient of vartheta0^2)


@lru_cache(maxsize=1)
def _x_constants() -> _XConstants:
    one = (Fraction(1),)
    Pc, Px = _cantilever(one), _cantilever(_X)

    def k0(P: tuple) -> tuple:
        return (_p_mean(_p_der(P)), _p_mean(_p_mul(_XM1, _p_der(_p_der(P)))))

    def k1(P: tuple) -> tuple:
        return (_p_mean(_p_mul(_X, _p_der(P))), _p_mean(_p_mul(_p_mul(_X, _XM1), _p_der(_p_der(P)))))

    return _XConstants(
        Pc=Pc,
        Px=Px,
        m0c=_p_mean(Pc),
        m0x=_p_mean(Px),
        m1c=_p_mean(_p_mul(_X, Pc)),
        m1x=_p_mean(_p_mul(_X, Px)),
        k0c=k0(Pc),
        k0x=k0(Px),
        k1c=k1(Pc),
        k1x=k1(Px),
        qcc=_p_mean(_p_der(Pc)),
        qcx=_p_mean(_p_der(Px)) + _p_mean(_p_mul(_X, _p_der(Pc))),
        qxx=_p_mean(_p_mul(_X, _p_der(Px))),
    )


def _poly_eval(coeffs: tuple, x: np.ndarray, derivative: int) -> np.ndarray:
    p = coeffs
    for _ in range(derivative):
        p = _p_der(p)
    return np.polynomial.polynomial.polyval(x, np.array([float(c) for c in p]))


# ------------------------------------------------------------- Chebyshev in time helpers
def _cheb_nodes01(n: int, period: float) -> np.ndarray:
    """First-kind Chebyshev nodes mapped to [0, period] (decreasing order)."""
    x = np.cos(np.pi * (np.arange(n) + 0.5) / n)
    return 0.5 * period * (x + 1.0)


def _vals_to_coef(f: np.ndarray) -> np.ndarray:
    n = f.shape[-1]
    import scipy.fft  # on use: keeps the CLI's start-up light

    c = scipy.fft.dct(f, type=2, axis=-1) / n
    c[..., 0] *= 0.5
    return c


def _coef_to_vals(c: np.ndarray) -> np.ndarray:
    x = np.array(c, dtype=float, copy=True)
    x[..., 1:] *= 0.5
    import scipy.fft  # on use

    return scipy.fft.dct(x, type=3, axis=-1)


def _cheb_definite(c: np.ndarray, period: float) -> np.ndarray:
    """``int_0^period`` of the Chebyshev series with coefficients ``c`` (last axis)."""
    j = np.arange(0, c.shape[-1], 2)
    return 0.5 * period * np.sum(c[..., ::2] * (2.0 / (1.0 - j.astype(float) ** 2)), axis=-1)


def _cheb_cumulative_vals(f: np.ndarray, period: float) -> np.ndarray:
    """Values at the nodes of ``t -> int_0^t f`` (spectrally accurate)."""
    c = _vals_to_coef(f)
    ci = npcheb.chebint(c, m=1, lbnd=-1, scl=0.5 * period, axis=-1)
    return _coef_to_vals(ci[..., :-1])  # T_n vanishes at the n first-kind nodes


_CHUNK = 1 << 14


def _chunked(func: Callable[[np.ndarray], np.ndarray], a: np.ndarray, m: int) -> np.ndarray:
    """Evaluate ``func`` (1-D alpha -> (m, n)) on ``a`` in cache-sized chunks; shape ``(m,) + a.shape``."""
    flat = np.ascontiguousarray(a, dtype=float).reshape(-1)
    out = np.empty((m, flat.size))
    for i in range(0, flat.size, _CHUNK):
        out[:, i : i + _CHUNK] = func(flat[i : i + _CHUNK])
    return out.reshape((m,) + a.shape)
