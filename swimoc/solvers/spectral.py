"""Periodic orbit of a linear-core swimmer, exactly per harmonic (harmonic balance).

For the externally actuated swimmer the tail and cargo-balance equations are
linear and time-invariant in the body frame (the drive enters as the forcing
phidot(t) or tau~(t)); only the longitudinal velocity u^x (quadratic) and the
cargo velocity Qdot (rotation by phi) are nonlinear, and they do not feed back.
So the periodic orbit is found with no transient and no Newton iteration:

1. sample the drive on ``n_time`` uniform times of one period and FFT it;
2. for each harmonic k solve ``(2 pi i k - A) X_k = B U_k`` (A, B: the reduced
   linear core of :class:`swimoc.physics.dae.LinearCore`); inverse FFT;
3. solve the remaining algebraic equations pointwise (affine in z);
4. integrate the quadrature states (phi for the torque drive, Q) spectrally.

The time discretisation error is that of trigonometric interpolation of the
drive and of the cargo velocity: spectral for smooth gaits.  It is estimated
from the decay of the spectra (``error_estimate``): the largest harmonic of
Qdot (and of phidot) in the upper half of the resolved band, plus the drive's
own spectral tail times the peak velocity.  With ``n_time='auto'`` the
resolution doubles from 256 (or jumps to the one the cargo's peak angular rate
demands: e^{i phi} has about max|phidot|/2 pi harmonics) until the estimate
meets the tolerance, up to ``max_n_time``; past it the result has status
``not_converged`` and names the resolution needed.

For the external swimmer the transfer matrices ``(2 pi i k - A)^-1 B`` are
computed once per (model, n_time) and the outputs are assembled in numpy
(:meth:`ExternalSwimmer.numpy_post`): one orbit by
:func:`swimoc.solvers.spectral_single.core_single` (few numpy calls), the peak torque by
:func:`swimoc.solvers.spectral_peak.interpolant_peaks`;
:func:`swimoc.solvers.spectral_batch.spectral_orbits` runs a batch of gaits through the same arrays.
Models without these numpy hooks go through one mapped CasADi call.
"""

from __future__ import annotations

import math
import time

import casadi as ca
import numpy as np

from swimoc.physics.dae import SwimmerDAE
from swimoc.solvers.accuracy import (DEFAULT_RTOL, ROUNDOFF, check_rtol, needed_by_order, next_pow2,
                                     not_converged_message, verdict)
from swimoc.solvers.floquet import floquet_linear_core
from swimoc.solvers.result import OrbitResult, SolverError, Trajectory
from swimoc.solvers.spectral_peak import interpolant_peaks
from swimoc.solvers.spectral_single import core_single, finite

__all__ = ["spectral_orbit", "DEFAULT_TIME_SAMPLES", "MAX_TIME_SAMPLES"]

#: Default (and, with n_time='auto', starting) number of time samples per period.
DEFAULT_TIME_SAMPLES = 256
#: Default cap of the adaptive time resolution.
MAX_TIME_SAMPLES = 2**16


def _primitive(f: np.ndarray) -> tuple[np.ndarray, float]:
    """Spectral primitive of periodic samples: returns (F periodic with F[0]=0, mean rate)."""
    M = f.shape[-1]
    F = np.fft.rfft(f, axis=-1)
    mean = F[..., 0].real / M
    k = np.arange(F.shape[-1])
    G = np.zeros_like(F)
    G[..., 1:] = F[..., 1:] / (2j * np.pi * k[1:])
    if M % 2 == 0:
        G[..., -1] = 0.0
    g = np.fft.irfft(G, n=M, axis=-1)
    return g - g[..., :1], mean


def _plan(dae: SwimmerDAE, cache: dict, M: int) -> dict:
    """One mapped Function ``(x, u) -> (z, ode, alg, outputs...)`` for M samples and the
    quadrature states grouped in dependency levels (phi before Q), cached per M."""
    key = ("plan", M)
    if key not in cache:
        core = dae.core
        others = [i for i in range(dae.nx) if i not in core.ix]
        for i in others:
            if ca.depends_on(dae.alg, dae.x[i]):
                raise ValueError(f"{dae.name}: algebraic equations depend on quadrature state {dae.x_names[i]}")
        levels, pending = [], list(others)
        while pending:
            ready = [i for i in pending
                     if not any(j != i and ca.depends_on(dae.ode[i], dae.x[j]) for j in pending)]
            if not ready:
                raise ValueError(f"{dae.name}: circular dependency among quadrature states")
            levels.append(ready)
            pending = [i for i in pending if i not in ready]
        z_expr = dae.algebraic_solution().f(dae.x, dae.u)
        subs = [ca.substitute(e, dae.z, z_expr) for e in [dae.ode, dae.alg] + list(dae.outputs.values())]
        # one stacked output: a single DM -> numpy conversion per call
        blocks = [z_expr] + subs
        bounds = np.cumsum([0] + [b.numel() for b in blocks])
        f = ca.Function("post", [dae.x, dae.u], [ca.vertcat(*blocks)])
        last = ca.vertcat(*[dae.x[i] for i in levels[-1]]) if levels else None
        final_needed = last is not None and any(ca.depends_on(e, last) for e in subs[1:])
        cache[key] = {"levels": levels, "f": f.map(M), "final_call": final_needed,
                      "slices": [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:])]}
    return cache[key]



def _check_n_time(n_time, name: str = "n_time") -> int:
    if isinstance(n_time, bool) or int(n_time) != n_time or n_time < 16 or n_time % 2:
        raise ValueError(f"{name} must be an even integer >= 16, got {n_time!r}")
    return int(n_time)


def _transfer(model, M: int) -> dict:
    """Per (model, M): the transfer matrices ``T_k = (2 pi i k - A)^-1 B`` (Nyquist row zero), cached."""
    cache = model.__dict__.setdefault("_spectral_cache", {})
    key = ("transfer", M)
    if key not in cache:
        if "reduced" not in cache:
            cache["reduced"] = model.dae.core.reduced()
        A, B, _, _ = cache["reduced"]
        nc = A.shape[0]
        k = np.arange(M // 2 + 1)
        lhs = (2j * np.pi * k)[:, None, None] * np.eye(nc)[None] - A[None]
        T = np.linalg.solve(lhs, np.broadcast_to(B.astype(complex), (k.size,) + B.shape))
        T[-1] = 0.0  # the Nyquist harmonic is not representable for a real signal
        entry = {"T": T, "t": np.arange(M) / M, "B": B, "TT": np.ascontiguousarray(T.transpose(2, 1, 0))}
        if _fast(model):  # transfer matrices of the functionals the outputs need (F c)
            entry["TF"] = np.ascontiguousarray(model.numpy_functionals()[None] @ T)
            entry["F"] = model.numpy_functionals()
        cache[key] = entry
        if len([kk for kk in cache if isinstance(kk, tuple) and kk[0] == "transfer"]) > 8:
            for kk in [kk for kk in cache if isinstance(kk, tuple) and kk[0] == "transfer" and kk != key][:1]:
                del cache[kk]
    return cache[key]


def _fast(model) -> bool:
    return all(hasattr(model, k) for k in ("numpy_functionals", "numpy_post", "numpy_angle_rate"))


def _tail(F: np.ndarray, M: int) -> np.ndarray:
    """Largest harmonic amplitude in the upper half of the resolved band, per row (last axis = harmonics)."""
    return 2.0 * np.max(np.abs(F[..., M // 4:]), axis=-1) / M


def _apply(T: np.ndarray, U: np.ndarray) -> np.ndarray:
    """``T_k @ U_k`` per harmonic: T (K1, a, nu), U (G, nu, K1) -> (G, a, K1)."""
    return (T @ U.transpose(2, 1, 0)).transpose(2, 1, 0)


def _core_batch(model, u: np.ndarray, M: int, phi_mean: float, full: bool = True, deflection_x=None) -> dict:
    """The spectral orbit of a batch of drives ``u (G, nu, M)`` in numpy (external swimmer).

    ``full``: also the tail modes ``c`` (G, N, M) and the cargo path ``Q`` (for
    trajectories); without, only what the per-cycle results need.  With
    ``deflection_x``: ``max_deflection``, max |y(x, t)| over those tail points and the samples.
    """
    dae = model.dae
    tr = _transfer(model, M)
    t = tr["t"]
    U = np.fft.rfft(u, axis=-1)  # (G, nu, M/2+1)
    FX = _apply(tr["TF"], U)
    if full or deflection_x is not None:  # the tail modes themselves (trajectories, tail deflection)
        c = np.fft.irfft(_apply(tr["T"], U), n=M, axis=-1)
        fc = model.numpy_functionals() @ c
    else:
        c = None
        fc = np.fft.irfft(FX, n=M, axis=-1)
    G = u.shape[0]
    torque_drive = "phi" in dae.x_names
    if not torque_drive and "phidot" in dae.u_names:  # the angle drive: phidot is an input, its spectrum is in U
        Pd = U[:, dae.u_names.index("phidot")]
    elif c is not None:  # from the samples, as the trajectory's phidot
        Pd = np.fft.rfft(model.numpy_angle_rate(fc, u), axis=-1)
    else:
        Pd = model.numpy_angle_rate(FX, U)  # spectrum of phidot
    if torque_drive:
        dphi = Pd[:, 0].real / M
        phi = phi_mean + dphi[:, None] * (t - t.mean()) + _periodic_primitive(Pd, M)
    else:
        dphi = np.zeros(G)
        phi = None
    z, out = model.numpy_post(fc, u, phi)
    phidot = out["phidot"]
    qdot = out["Qdot"]  # (G, 2, M)
    Fq = np.fft.rfft(qdot, axis=-1)
    dQ = Fq[..., 0].real / M
    r = {}
    if deflection_x is not None:
        phi_x = model.basis.modes(np.asarray(deflection_x, dtype=float)).T  # (n_x, N)
        r["max_deflection"] = _max_abs_modal(phi_x, c)
    if full:
        r["c"] = c
        Q = _periodic_primitive(Fq, M)
        r["Q"] = Q - Q[..., :1] + dQ[..., None] * t
        r["phi"] = out["phi"]
    # embedded error estimate: spectral tails of Qdot and phidot, and the drive's own tail
    # (relative, transferred by the peak velocities)
    aU = np.abs(U[..., :-1])
    Umax = np.max(aU, axis=-1)
    utail = np.max(aU[..., M // 4:], axis=-1)
    drive_rel = np.max(np.where(Umax > 0, utail / np.where(Umax > 0, Umax, 1.0), 0.0), axis=-1)
    qpeak = np.max(np.hypot(qdot[:, 0], qdot[:, 1]), axis=-1)
    aFq = np.abs(Fq)
    qtail = np.max(2.0 * np.max(aFq[..., M // 4:], axis=-1) / M, axis=-1)  # _tail(Fq, M), abs taken once
    e_dq = qtail + drive_rel * qpeak
    ppeak = np.max(np.abs(phidot), axis=-1)
    e_dphi = (_tail(Pd, M) + drive_rel * ppeak) if torque_drive else np.zeros(G)
    # a posteriori residual of the core ODE: the dropped Nyquist harmonic of the forcing
    BU = np.abs(U[..., -1] @ tr["B"].T) / M
    fmax = np.max(np.abs(tr["B"] @ u), axis=(1, 2))
    res = np.max(BU, axis=-1) / np.where(fmax > 0, fmax, 1.0)
    r.update({"z": z, "u": u, "out": out, "dQ": dQ, "dphi": dphi, "e_dq": e_dq, "e_dphi": e_dphi,
              "floor": ROUNDOFF * (qpeak + ppeak), "res": res, "ppeak": ppeak,
              "tail": qtail / np.maximum(2.0 * np.max(aFq, axis=(1, 2)) / M, 1e-300)})
    return r


def _max_abs_modal(phi_x: np.ndarray, c: np.ndarray, step: int = 16) -> np.ndarray:
    """``max |phi_x @ c[g]|`` per gait g (``phi_x`` (n_x, N), ``c`` (G, N, M)), in cache-sized slices of gaits."""
    G = c.shape[0]
    out = np.zeros(G)
    if not (phi_x.size and c.size):
        return out
    for s in range(0, G, step):
        y = np.matmul(phi_x, c[s:s + step])  # (g, n_x, M); max and -min: no |y| temporary
        out[s:s + step] = np.maximum(np.max(y, axis=(1, 2)), -np.min(y, axis=(1, 2)))
    return out


def _periodic_primitive(F: np.ndarray, M: int) -> np.ndarray:
    """Periodic part of the primitive from rfft coefficients (zero cycle mean dropped; value at t=0 free)."""
    k = np.arange(F.shape[-1])
    G = np.zeros_like(F)
    G[..., 1:-1] = F[..., 1:-1] / (2j * np.pi * k[1:-1])
    g = np.fft.irfft(G, n=M, axis=-1)
    return g


def _needed_by_rate(ppeak: float) -> int:
    """Samples per period that resolve e^{i phi} at a peak angular rate ``ppeak`` (tail criterion)."""
    return next_pow2(4.0 * (1.25 * ppeak / (2.0 * math.pi) + 16.0))


def spectral_orbit(model, gait, n_time: int | str = "auto", phi_mean: float = 0.0, *, rtol: float = DEFAULT_RTOL,
                   max_n_time: int = MAX_TIME_SAMPLES) -> OrbitResult:
    """Periodic orbit of ``model`` (with a linear core) under ``gait``.

    Parameters
    ----------
    model : ExternalSwimmer
        Model whose DAE has a :class:`LinearCore`.
    gait : Gait
        phi(t) for the angle drive, tau~(t) for the torque drive.
    n_time : int or 'auto'
        Uniform time samples per period (even, >= 16), or 'auto': from 256,
        refined until the error estimate meets ``rtol`` (at most ``max_n_time``).
    phi_mean : float
        Torque drive: the cycle mean of phi (the orientation anchor).
    rtol : float
        Relative tolerance on dQ and dphi (see :mod:`swimoc.solvers.accuracy`).
    max_n_time : int
        Cap of the adaptive resolution.

    Returns
    -------
    OrbitResult
        ``status`` 'not_converged' (with the resolution needed in ``message``)
        when the estimate misses the tolerance at the resolution reached.
    """
    t0 = time.perf_counter()
    dae: SwimmerDAE = model.dae
    if dae.core is None:
        raise ValueError(f"{dae.name} has no linear core; use the collocation orbit solver")
    if not (math.isfinite(phi_mean) if isinstance(phi_mean, float) else np.isfinite(phi_mean)):
        raise ValueError(f"phi_mean must be finite, got {phi_mean!r}")
    rtol = check_rtol(rtol)
    auto = isinstance(n_time, str)
    if auto and n_time != "auto":
        raise ValueError(f"n_time must be an even integer >= 16 or 'auto', got {n_time!r}")
    cap = _check_n_time(max_n_time, "max_n_time") if auto else _check_n_time(n_time)
    M = min(DEFAULT_TIME_SAMPLES, cap) if auto else cap
    history = []
    fast = _fast(model)
    while True:
        if fast:
            tr = _transfer(model, M)
            r = core_single(model, tr, model.inputs(gait, tr["t"]), M, phi_mean)
        else:
            r = _generic(model, gait, M, phi_mean)
        ok, rel = verdict(r["e_dq"], r["e_dphi"], r["dQ"], r["dphi"], r["floor"], rtol)
        history.append((M, [float(v) for v in r["dQ"]], float(r["dphi"]), rel))
        if ok or not auto or M >= cap:
            break
        M = min(cap, max(2 * M, _needed_by_rate(float(r["ppeak"]))))
    status, message = "success", "converged"
    if not ok:
        cands = [n for n in (_needed_by_rate(float(r["ppeak"])), _needed_from_history(history, rtol))
                 if n is not None and n > M]
        need = max(cands) if cands else 2 * M
        status = "not_converged"
        message = not_converged_message("n_time", M, rel, rtol, need,
                                        "from the spectral decay and the cargo's peak angular rate")
    result = _result(model, r, M, phi_mean, t0)
    fl = floquet_linear_core(model)
    return OrbitResult(
        **result, status=status, message=message,
        error_estimate=float(rel),
        error_detail={"dQ": float(r["e_dq"]), "dphi": float(r["e_dphi"]), "relative": rel, "tol": rtol,
                        "method": "spectral decay (upper half of the resolved band) + drive tail",
                        "history": [{"n_time": h[0], "dQ": h[1], "dphi": h[2], "relative": h[3]} for h in history]},
        floquet_multipliers=fl[0], neutral=fl[1], stable=fl[2],
    )


def _needed_from_history(history, rtol: float) -> int | None:
    if len(history) < 2 or not (history[-1][3] > 0 and history[-2][3] > 0):
        return None
    order = math.log2(history[-2][3] / history[-1][3]) / math.log2(history[-1][0] / history[-2][0])
    if order <= 0.5:
        return None
    n = needed_by_order(history[-1][0], history[-1][3], rtol, order)
    return None if n is None else next_pow2(n)


def _result(model, r: dict, M: int, phi_mean: float, t0: float) -> dict:
    dae = model.dae
    t = _transfer(model, M)["t"] if _fast(model) else np.arange(M) / M
    x = np.zeros((dae.nx, M))
    N = model.modes
    x[:N] = r["x_core"] if "x_core" in r else r["c"]
    names = dae.x_names
    if "phi" in names:
        x[names.index("phi")] = r["phi"]
    iq = names.index("Qx")
    if names[iq + 1:iq + 2] == ("Qy",):
        x[iq:iq + 2] = r["Q"]
    else:
        x[[iq, names.index("Qy")]] = r["Q"]
    # a NaN or inf anywhere makes the sums non-finite (one reduction each instead of isfinite + all)
    if not finite(x, r["z"]):
        raise SolverError("spectral orbit produced non-finite values", status="nonfinite")
    outputs = r["out"]
    traj = Trajectory(t=t, x=x, z=r["z"], u=r["u"], outputs=outputs, x_names=dae.x_names, z_names=dae.z_names,
                      u_names=dae.u_names)
    torque = outputs["torque"]
    return dict(
        dQ=np.asarray(r["dQ"], dtype=float), dphi=float(r["dphi"]), trajectory=traj, torque=torque,
        torque_max=r["torque_max"] if "torque_max" in r else float(interpolant_peaks(torque)), method="spectral",
        discretisation={"modes": model.modes, "nodes": model.modes, "n_time": M},
        residual=float(r["res"]), convergence={"spectral_tail": float(r["tail"])}, model=model.describe(),
        basis=model.basis, wall_s=time.perf_counter() - t0,
    )


def _generic(model, gait, M: int, phi_mean: float) -> dict:
    """One orbit through the mapped CasADi post-processing (models without numpy hooks)."""
    dae = model.dae
    core = dae.core
    cache = model.__dict__.setdefault("_spectral_cache", {})
    tr = _transfer(model, M)
    T, t = tr["T"], tr["t"]
    u = model.inputs(gait, t)
    U = np.fft.rfft(u, axis=1)
    Xc = np.einsum("kij,jk->ik", T, U)
    xc = np.fft.irfft(Xc, n=M, axis=1)
    x = np.zeros((dae.nx, M))
    x[list(core.ix)] = xc
    plan = _plan(dae, cache, M)
    dphi = 0.0
    res_list = None
    for level in plan["levels"] + ([[]] if plan["final_call"] or not plan["levels"] else []):
        stacked = plan["f"](x, u).full()
        res_list = [stacked[sl] for sl in plan["slices"]]
        rate = res_list[1]
        for i in level:
            prim, mean = _primitive(rate[i])
            if dae.x_names[i] == "phi":
                x[i] = phi_mean + mean * (t - t.mean()) + (prim - prim.mean())
                dphi = float(mean)
            else:
                x[i] = prim + mean * t
    z, alg_res = res_list[0], res_list[2]
    outputs = {k: (v[0] if v.shape[0] == 1 else v) for k, v in zip(dae.outputs, res_list[3:])}
    qdot = outputs["Qdot"]
    Fq = np.fft.rfft(qdot, axis=1)
    phidot = outputs["phidot"]
    Umax = np.max(np.abs(U[:, :-1]), axis=-1)
    drive_rel = float(np.max(np.where(Umax > 0, _tail(U[:, :-1], M) * M / 2.0 / np.where(Umax > 0, Umax, 1), 0)))
    qpeak = float(np.max(np.linalg.norm(qdot, axis=0)))
    ppeak = float(np.max(np.abs(phidot)))
    torque_drive = "phi" in dae.x_names
    if "phi" in dae.u_names:
        dphi = 0.0
    return {"c": xc, "x_core": xc, "z": z, "u": u, "phi": x[dae.x_names.index("phi")] if torque_drive else u[0],
            "Q": x[[dae.x_names.index("Qx"), dae.x_names.index("Qy")]], "out": outputs, "dQ": qdot.mean(axis=1),
            "dphi": dphi, "e_dq": float(np.max(_tail(Fq, M))) + drive_rel * qpeak,
            "e_dphi": (float(_tail(np.fft.rfft(phidot), M)) + drive_rel * ppeak) if torque_drive else 0.0,
            "floor": ROUNDOFF * (qpeak + ppeak), "ppeak": ppeak,
            "res": float(np.max(np.abs(alg_res))) if alg_res.size else 0.0,
            "tail": float(np.max(_tail(Fq, M)) / max(float(np.max(np.abs(Fq))) * 2.0 / M, 1e-300))}
