"""One spectral orbit of the external swimmer in numpy: the per-call work of :func:`~swimoc.solvers.spectral.spectral_orbit`.

The same arithmetic as the batched :func:`swimoc.solvers.spectral._core_batch`
(``full=True``) for one drive, arranged for few numpy calls, since one orbit of
256 samples costs far more in call overhead than in floating-point work:

* the transfer matrices are applied only for the input columns that enter the
  core (the angle drive's phi does not: ``0 * U + X`` is ``X``);
* ``Qdot`` and the torque are transformed by one FFT (:meth:`ExternalSwimmer.numpy_post`
  with ``stacked=True``), whose torque harmonics give the peak torque;
* the error estimate's peaks of ``|B u|`` use the single nonzero input column of
  ``B`` when there is one (``max |b_i u_j| = max|b| max|u|`` exactly).

``tests/test_spectral_fast.py`` checks it against :func:`_core_batch` (round-off).
"""

from __future__ import annotations

import math

import numpy as np

from swimoc.solvers.accuracy import ROUNDOFF
from swimoc.solvers.fft import irfft, rfft
from swimoc.solvers.spectral_peak import interpolant_peaks

__all__ = ["core_single", "plan_single"]


def plan_single(model, tr: dict, M: int) -> dict:
    """What one orbit at ``M`` samples reuses (cached in the model's transfer entry ``tr``)."""
    sp = tr.get("single")
    if sp is None:
        dae = model.dae
        T, B = tr["T"], tr["B"]
        cols = [j for j in range(T.shape[2]) if np.any(T[:, :, j] != 0.0)]
        G = [(j, tr["TT"][j]) for j in cols]  # (N, K1) per input that enters the core
        bcols = [j for j in range(B.shape[1]) if np.any(B[:, j] != 0.0)]
        torque_drive = "phi" in dae.x_names
        N = model.modes
        sp = {"G": G, "N": N, "torque_drive": torque_drive,
              "b_col": (bcols[0], float(np.max(np.abs(B[:, bcols[0]])))) if len(bcols) == 1 else None,
              "i_phidot": dae.u_names.index("phidot") if "phidot" in dae.u_names else None,
              "iq": dae.x_names.index("Qx"), "i_phi": dae.x_names.index("phi") if torque_drive else None,
              "t_centred": tr["t"] - tr["t"].mean()}
        if dae.x_names.index("Qy") != sp["iq"] + 1:
            raise ValueError(f"{dae.name}: Qx, Qy must be consecutive states")
        tr["single"] = sp
    return sp


def _primitive_factors(tr: dict, M: int) -> np.ndarray:
    """``1 / (2 pi i k)`` for k = 1 .. M/2-1, 0 at k = 0 and at the Nyquist harmonic (cached with ``tr``)."""
    f = tr.get("prim")
    if f is None:
        k = np.arange(M // 2 + 1)
        f = np.zeros(k.size, dtype=complex)
        f[1:-1] = 1.0 / (2j * np.pi * k[1:-1])
        tr["prim"] = f
    return f


def core_single(model, tr: dict, u: np.ndarray, M: int, phi_mean: float) -> dict:
    """The spectral orbit of one drive ``u (nu, M)``: tail modes, outputs, cargo path, error estimate.

    ``tr`` is the model's transfer entry at ``M``
    (:func:`swimoc.solvers.spectral._transfer`).  Returns the dict of
    :func:`swimoc.solvers.spectral._core_batch` without the batch axis.
    """
    sp = plan_single(model, tr, M)
    t = tr["t"]
    N = sp["N"]
    U = rfft(u)  # (nu, M/2+1)
    G = sp["G"]
    j, Gj = G[0]
    Xs = Gj * U[j]
    for j, Gj in G[1:]:
        Xs += Gj * U[j]
    c = irfft(Xs, M)
    fc = tr["F"] @ c
    prim = _primitive_factors(tr, M)
    if sp["torque_drive"]:
        Pd = rfft(model.numpy_angle_rate(fc, u))
        dphi = float(Pd[0].real) / M
        phi = phi_mean + dphi * sp["t_centred"] + irfft(Pd * prim, M)
    else:
        Pd = U[sp["i_phidot"]] if sp["i_phidot"] is not None else None
        dphi, phi = 0.0, None
    z, out, qt = model.numpy_post(fc, u, phi, stacked=True)  # qt = [Qdot; torque]
    qdot = out["Qdot"]  # (2, M)
    Fqt = rfft(qt)
    Fq = Fqt[:2]
    dQ = Fq[:, 0].real / M
    Q = irfft(Fq * prim, M)  # the periodic primitive
    Q -= Q[:, :1]
    Q += dQ[:, None] * t
    # the error estimate and residual of _core_batch
    q = M // 4
    aU = np.abs(U[:, :-1])
    drive_rel = 0.0
    for umax, utail in zip(aU.max(axis=1).tolist(), aU[:, q:].max(axis=1).tolist()):
        if umax > 0:
            drive_rel = max(drive_rel, utail / umax)
    qpeak = float(np.hypot(qdot[0], qdot[1]).max())
    aFq = np.abs(Fq)
    qtail = 2.0 * float(aFq[:, q:].max()) / M
    e_dq = qtail + drive_rel * qpeak
    phidot = out["phidot"]
    ppeak = max(float(phidot.max()), -float(phidot.min()))
    if sp["torque_drive"]:
        e_dphi = 2.0 * float(np.abs(Pd[q:]).max()) / M + drive_rel * ppeak
    else:
        e_dphi = 0.0
    bc = sp["b_col"]
    if bc is not None:  # B u = b u_j: max |b_i u_j| = max|b| max|u_j| (exact), likewise at the Nyquist harmonic
        jb, bmax = bc
        uj = u[jb]
        BU = bmax * abs(complex(U[jb, -1])) / M
        fmax = bmax * (ppeak if uj is phidot or jb == sp["i_phidot"] else max(float(uj.max()), -float(uj.min())))
    else:
        Bm = tr["B"]
        BU = float(np.abs(Bm @ U[:, -1]).max()) / M
        fmax = float(np.abs(Bm @ u).max())
    res = BU / (fmax if fmax > 0 else 1.0)
    return {"torque_max": float(interpolant_peaks(out["torque"], spectrum=Fqt[2])), "c": c, "Q": Q, "phi": out["phi"],
            "z": z, "u": u, "out": out, "dQ": dQ, "dphi": dphi, "e_dq": e_dq, "e_dphi": e_dphi, "floor": ROUNDOFF * (qpeak + ppeak), "res": res, "ppeak": ppeak,
            "tail": qtail / max(2.0 * float(aFq.max()) / M, 1e-300)}


def finite(*arrays) -> bool:
    """True when every array is finite (one reduction each: a NaN or inf makes the sum non-finite)."""
    return all(math.isfinite(float(a.sum())) for a in arrays)
