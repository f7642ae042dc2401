"""Batched spectral orbits of sinusoidal angle gaits, with the tail in closed form.

For the external swimmer under the angle drive ``phi = offset + A sin(2 pi t + phase)``
the drive that enters the linear tail/cargo core is ``phidot = 2 pi A cos(2 pi t + phase)``
(the core does not depend on phi itself, rotation invariance): one harmonic.  So is the
periodic tail then, ``c(t) = (2/M) Re(X_1 e^{2 pi i t})`` with ``X_1 = T_1 U_1`` (the same
transfer matrix as :func:`swimoc.solvers.spectral.spectral_orbit`, the same normalisation
as its FFTs), and so are the functionals the outputs need, the torque and the tail
deflection.  :func:`sinusoid_orbits` therefore samples them from one complex number each
instead of an inverse FFT, and takes the maxima over the sampling grids (``torque_max``
over the 8x finer grid of :func:`~swimoc.solvers.spectral_peak.interpolant_peaks`, ``max_deflection``
over the samples) in closed form: ``max_j |cos(2 pi j / L + arg)|`` is the cosine of the
distance to the nearest grid point.  What is nonlinear (``u^x``, the rotation of the
cargo velocity by phi, the mean dQ and the spectral error estimate of Qdot) goes through
the same numpy code as :func:`~swimoc.solvers.spectral_batch.spectral_orbits`, whose
results it reproduces to round-off (``tests/test_speed.py``).  An angle-driven core
that depends on phi goes to that generic batch; other drives are refused.
"""

from __future__ import annotations

import math

import numpy as np

from swimoc.solvers.accuracy import DEFAULT_RTOL, ROUNDOFF, check_rtol
from swimoc.solvers.floquet import floquet_linear_core
from swimoc.solvers.result import SolverError
from swimoc.solvers.spectral import _check_n_time, _fast, _transfer
from swimoc.solvers.spectral_batch import OrbitBatch, spectral_orbits

__all__ = ["sinusoid_orbits"]


def _cos_max(L: int, angle: np.ndarray) -> np.ndarray:
    """``max_j |cos(2 pi j / L + angle)|`` over ``j = 0..L-1`` (L even), elementwise."""
    s = np.mod(-angle * (L / (2.0 * math.pi)), L / 2.0)  # |cos| has period L/2 grid steps
    f = s - np.floor(s)
    return np.cos((2.0 * math.pi / L) * np.minimum(f, 1.0 - f))


def _applies(model, M: int) -> bool:
    """An angle-driven linear core that does not depend on phi itself (the drive is one harmonic)."""
    if not _fast(model) or model.dae.core is None or model.dae.u_names != ("phi", "phidot") \
            or not hasattr(model, "_numpy_coefficients"):
        return False
    return bool(np.all(_transfer(model, M)["B"][:, 0] == 0.0) and np.all(model._numpy_coefficients()["Dz"][:, 0] == 0.0))


def sinusoid_orbits(model, amplitude, offset=0.0, phase=0.0, n_time: int = 256, *, rtol: float = DEFAULT_RTOL,
                    batch: int = 256, deflection_x=None) -> OrbitBatch:
    """Per-cycle results of the gaits ``phi = offset + A sin(2 pi t + phase)`` (external swimmer, angle drive).

    Parameters
    ----------
    model : ExternalSwimmer
        Angle drive (ValueError otherwise); a core that depends on phi itself goes through
        :func:`~swimoc.solvers.spectral_batch.spectral_orbits` with the same gaits.
    amplitude, offset, phase : array_like
        One value per gait (broadcast together).
    n_time : int
        Samples per period (even, >= 16; a fixed resolution, as the atlases use).
    rtol : float
        Relative tolerance of the error estimate (status per gait).
    batch : int
        Gaits per numpy batch.
    deflection_x : array, optional
        Tail points at which ``max_deflection`` (max |y| over the cycle's samples) is evaluated.

    Returns
    -------
    OrbitBatch
        As :func:`~swimoc.solvers.spectral_batch.spectral_orbits` for the same gaits.
    """
    a, o, p = (np.asarray(v, dtype=float).ravel() for v in np.broadcast_arrays(amplitude, offset, phase))
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(o)) and np.all(np.isfinite(p))):
        raise ValueError("amplitude, offset and phase must be finite")
    M = _check_n_time(n_time)
    rtol = check_rtol(rtol)
    if getattr(model, "drive", None) != "angle" or model.dae.u_names != ("phi", "phidot"):
        raise ValueError("sinusoid_orbits takes an angle-driven model (inputs phi, phidot)")
    if not _applies(model, M):
        def inputs(idx, t):
            arg = 2.0 * math.pi * t[None, :] + p[idx, None]
            return np.stack([o[idx, None] + a[idx, None] * np.sin(arg), 2.0 * math.pi * a[idx, None] * np.cos(arg)],
                            axis=1)
        return spectral_orbits(model, [None] * a.size, n_time=M, rtol=rtol, batch=batch, inputs=inputs,
                               deflection_x=deflection_x)
    tr = _transfer(model, M)
    t = tr["t"]
    T1 = tr["T"][1]  # (N, 2): X_1 = T_1 U_1
    F = model.numpy_functionals()
    k = model._numpy_coefficients()
    G = a.size
    cj, sj = np.cos(2.0 * math.pi * t), np.sin(2.0 * math.pi * t)
    phi_x = None if deflection_x is None else model.basis.modes(np.asarray(deflection_x, dtype=float)).T
    dQ, tmax, rel_all = np.zeros((G, 2)), np.zeros(G), np.full(G, np.inf)
    ok_all = np.zeros(G, dtype=bool)
    defl = np.full(G, np.nan)
    for s in range(0, G, int(batch)):
        sl = slice(s, s + int(batch))
        A, O, P = a[sl], o[sl], p[sl]
        cp, sp = np.cos(P)[:, None], np.sin(P)[:, None]  # sin/cos(2 pi t + phase) by the addition theorem
        u = np.stack([O[:, None] + A[:, None] * (sj * cp + cj * sp), (2.0 * math.pi) * A[:, None] * (cj * cp - sj * sp)],
                     axis=1)
        e = np.exp(1j * P)
        U1phi, U1rate = (M / 2j) * A * e, (M * math.pi) * A * e  # rfft coefficients of phi, phidot at k = 1
        X1 = U1phi[:, None] * T1[None, :, 0] + U1rate[:, None] * T1[None, :, 1]  # (g, N)
        W = X1 @ F.T  # (g, nf): the functionals' k = 1 coefficients
        fc = (2.0 / M) * (W.real[:, :, None] * cj - W.imag[:, :, None] * sj)  # irfft of one harmonic
        z, out = model.numpy_post(fc, u, None)
        qdot = out["Qdot"]
        Fq = np.fft.rfft(qdot, axis=-1)
        dq = Fq[..., 0].real / M
        # the error estimate of spectral_orbits (the drive has no spectral tail: one harmonic)
        qpeak = np.max(np.hypot(qdot[:, 0], qdot[:, 1]), axis=-1)
        qtail = np.max(2.0 * np.max(np.abs(Fq[..., M // 4:]), axis=-1) / M, axis=-1)
        ppeak = np.max(np.abs(out["phidot"]), axis=-1)
        err = qtail
        scale = np.linalg.norm(dq, axis=1)
        ok = np.isfinite(err) & (err <= rtol * scale + ROUNDOFF * (qpeak + ppeak))
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(scale > 0, err / np.where(scale > 0, scale, 1.0), np.where(err == 0, 0.0, np.inf))
        # torque (one harmonic): its k = 1 coefficient, and the max over the 8x finer grid of interpolant_peaks
        uy1 = W[:, 0] + k["Dz"][0, 1] * U1rate
        tq1 = (k["T0"] - k["nn"]) * U1rate + (k["k_uy"] - k["nm"]) * uy1 - W[:, k["nzc"] + 2]
        tmax[sl] = (2.0 / M) * np.abs(tq1) * _cos_max(8 * M, np.angle(tq1))
        if phi_x is not None:  # y(x, t_j) = (2/M) Re(Y_1(x) e^{2 pi i j / M}): max over the samples
            Y1 = X1 @ phi_x.T if phi_x.size else np.zeros((A.size, 0), dtype=complex)
            defl[sl] = np.max((2.0 / M) * np.abs(Y1) * _cos_max(M, np.angle(Y1)), axis=1) if Y1.size else 0.0
        dQ[sl], rel_all[sl], ok_all[sl] = dq, np.where(np.isfinite(err), rel, np.inf), ok
    if not np.all(np.isfinite(dQ)):
        raise SolverError("spectral orbits produced non-finite values", status="nonfinite")
    fl = floquet_linear_core(model)
    return OrbitBatch(dQ=dQ, dphi=np.zeros(G), torque_max=tmax, residual=np.zeros(G), error_estimate=rel_all,
                      n_time=np.full(G, M), status=tuple("success" if v else "not_converged" for v in ok_all),
                      floquet_multipliers=fl[0], neutral=fl[1], stable=fl[2], max_deflection=defl)
