"""Closed-form trigonometric gaits: :class:`Sinusoid` and :class:`Fourier`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from swimoc.gaits.base import Gait, finite_float

__all__ = ["Sinusoid", "Fourier"]

_TWO_PI = 2.0 * math.pi


def _sin_derivative(x: np.ndarray, k: int) -> np.ndarray:
    """``d^k/dx^k sin(x)`` without phase-shift rounding (only the one function needed is evaluated)."""
    k %= 4
    v = np.sin(x) if k % 2 == 0 else np.cos(x)
    return -v if k >= 2 else v


def _cos_derivative(x: np.ndarray, k: int) -> np.ndarray:
    """``d^k/dx^k cos(x)`` without phase-shift rounding (only the one function needed is evaluated)."""
    k %= 4
    v = np.cos(x) if k % 2 == 0 else np.sin(x)
    return -v if k in (1, 2) else v


def _coefficients(name: str, values) -> tuple[float, ...]:
    if isinstance(values, (str, bytes)) or not isinstance(values, (Sequence, np.ndarray)):
        raise ValueError(f"Fourier: {name} must be a sequence of numbers, got {values!r}")
    try:
        arr = np.asarray(values, dtype=object)
    except ValueError:
        raise ValueError(f"Fourier: {name} must be a flat sequence of numbers") from None
    if arr.ndim != 1:
        raise ValueError(f"Fourier: {name} must be 1-D, got shape {arr.shape}")
    return tuple(finite_float(f"{name}[{i}]", v) for i, v in enumerate(values))


def _fmt_list(values: tuple[float, ...]) -> str:
    return ";".join(repr(v) for v in values)


@dataclass(frozen=True)
class Sinusoid(Gait):
    """``f(t) = offset + amplitude * sin(2 pi t + phase)``.

    Parameters
    ----------
    amplitude, offset, phase : float
        Finite reals; ``phase`` in radians.
    """

    amplitude: float
    offset: float = 0.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        for name in ("amplitude", "offset", "phase"):
            object.__setattr__(self, name, finite_float(f"Sinusoid: {name}", getattr(self, name)))

    def _eval(self, t: np.ndarray, derivative: int) -> np.ndarray:
        x = _TWO_PI * t + self.phase
        out = self.amplitude * _TWO_PI**derivative * _sin_derivative(x, derivative)
        return out + self.offset if derivative == 0 else out

    def mean(self) -> float:
        """Cycle mean (exactly ``offset``)."""
        return self.offset

    def to_dict(self) -> dict:
        """JSON-serialisable dict (kind ``"sine"``)."""
        return {"kind": "sine", "amplitude": self.amplitude, "offset": self.offset, "phase": self.phase}

    def spec(self) -> str:
        """``sine:amplitude=A,offset=O,phase=P`` (exact float reprs)."""
        return f"sine:amplitude={self.amplitude!r},offset={self.offset!r},phase={self.phase!r}"


@dataclass(frozen=True)
class Fourier(Gait):
    """Truncated Fourier series
    ``f(t) = a0 + sum_k cos[k-1] cos(2 pi k t) + sin[k-1] sin(2 pi k t)``.

    Parameters
    ----------
    a0 : float
        Mean value.
    cos, sin : sequence of float
        Harmonic coefficients for ``k = 1, 2, ...`` (may differ in length);
        stored as tuples.
    """

    a0: float = 0.0
    cos: tuple[float, ...] = ()
    sin: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "a0", finite_float("Fourier: a0", self.a0))
        object.__setattr__(self, "cos", _coefficients("cos", self.cos))
        object.__setattr__(self, "sin", _coefficients("sin", self.sin))

    def _eval(self, t: np.ndarray, derivative: int) -> np.ndarray:
        out = np.full(t.shape, self.a0 if derivative == 0 else 0.0)
        n_harm = max(len(self.cos), len(self.sin))
        if n_harm == 0:
            return out
        k = np.arange(1, n_harm + 1, dtype=float)
        c = np.zeros(n_harm)
        s = np.zeros(n_harm)
        c[: len(self.cos)] = self.cos
        s[: len(self.sin)] = self.sin
        x = _TWO_PI * np.outer(t, k)
        w = (_TWO_PI * k) ** derivative
        out = out + _cos_derivative(x, derivative) @ (w * c) + _sin_derivative(x, derivative) @ (w * s)
        return out

    def mean(self) -> float:
        """Cycle mean (exactly ``a0``)."""
        return self.a0

    def to_dict(self) -> dict:
        """JSON-serialisable dict (kind ``"fourier"``)."""
        return {"kind": "fourier", "a0": self.a0, "cos": list(self.cos), "sin": list(self.sin)}

    def spec(self) -> str:
        """``fourier:a0=..[,cos=c1;c2;..][,sin=s1;s2;..]`` (exact float reprs)."""
        parts = [f"a0={self.a0!r}"]
        if self.cos:
            parts.append(f"cos={_fmt_list(self.cos)}")
        if self.sin:
            parts.append(f"sin={_fmt_list(self.sin)}")
        return "fourier:" + ",".join(parts)
