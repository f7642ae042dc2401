"""Reference for ``external.orbit_ms_per_gait``: a plain numpy per-harmonic solve of the external swimmer.

What the arithmetic of one external orbit costs when written directly: sample
the gait, FFT it, apply the transfer matrices ``T_k = (2 pi i k - A)^-1 B`` of every
harmonic (factored once per model and n_time in the constructor, as the issue's
numpy prototype does: the per-gait work is ``X_k = T_k U_k``), inverse FFT, then
the cargo balances in numpy (``u^y``, ``u^x``) and the mean of ``Qdot`` = dQ.
No error estimate, no trajectory object, no Floquet multipliers.
:meth:`ReferenceExternal.dQ_unfactored` redoes the per-harmonic solve on every
call (the reference of earlier benchmark runs).

The matrices come from the model (its linear core and tail basis), the
formulas are written out here independently of :mod:`swimoc.solvers.spectral`;
``benchmarks/run.py`` checks that both give the same dQ before timing.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ReferenceExternal"]


class ReferenceExternal:
    """Angle-drive external swimmer orbit by a per-harmonic solve, for timing ratios.

    Parameters
    ----------
    model : swimoc.ExternalSwimmer
        Angle drive; only its matrices and parameters are read.
    n_time : int
        Samples per period.
    """

    def __init__(self, model, n_time: int = 256) -> None:
        if model.drive != "angle":
            raise ValueError("the reference is written for the angle drive")
        p, b = model.params, model.basis
        core = model.dae.core
        Gz_inv = np.linalg.inv(core.Gz)
        self.Cz = -Gz_inv @ core.Gx
        self.Dz = -Gz_inv @ core.Gu
        self.A = core.Ax + core.Az @ self.Cz
        self.B = core.Au + core.Az @ self.Dz
        self.m, self.end = np.asarray(b.m), np.asarray(b.end)
        self.p = p
        self.M = int(n_time)
        self.t = np.arange(self.M) / self.M
        self.eye = np.eye(self.A.shape[0])
        k = np.arange(self.M // 2 + 1)
        lhs = (2j * np.pi * k)[:, None, None] * self.eye[None] - self.A[None]
        self.T = np.linalg.solve(lhs, np.broadcast_to(self.B.astype(complex), (k.size,) + self.B.shape))
        self.T[-1] = 0.0  # the Nyquist harmonic of a real signal is dropped

    def _dQ(self, phi, phidot, c) -> np.ndarray:
        p = self.p
        uy = (self.Cz @ c + self.Dz @ np.vstack([phi, phidot]))[0]
        mc, tip = self.m @ c, self.end @ c
        ux = (p.gamma * phidot * mc - (p.gamma - 1.0) * (uy * tip + phidot * (tip - mc))) / (p.eta + p.gamma)
        v = uy - p.rho * phidot
        cs, sn = np.cos(phi), np.sin(phi)
        return np.array([np.mean(ux * cs - v * sn), np.mean(ux * sn + v * cs)])

    def dQ(self, gait) -> np.ndarray:
        """Net displacement per period (lab frame) of ``gait`` (transfer matrices factored once)."""
        phi, phidot = gait(self.t), gait(self.t, 1)
        U = np.fft.rfft(np.vstack([phi, phidot]), axis=1)  # (2, K1)
        X = np.einsum("kij,jk->ik", self.T, U)
        return self._dQ(phi, phidot, np.fft.irfft(X, n=self.M, axis=1))

    def dQ_unfactored(self, gait) -> np.ndarray:
        """As :meth:`dQ`, solving ``(2 pi i k - A) X_k = B U_k`` anew on every call."""
        M = self.M
        phi, phidot = gait(self.t), gait(self.t, 1)
        U = np.fft.rfft(np.vstack([phi, phidot]), axis=1)
        U[:, -1] = 0.0
        k = np.arange(U.shape[1])
        lhs = (2j * np.pi * k)[:, None, None] * self.eye[None] - self.A[None]
        X = np.linalg.solve(lhs, (self.B @ U).T[:, :, None])[:, :, 0].T
        return self._dQ(phi, phidot, np.fft.irfft(X, n=M, axis=1))
