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
drive: spectral for smooth gaits.  ``convergence['spectral_tail']`` reports
the relative size of the upper quarter of the spectrum of Qdot, an a
posteriori indicator.
"""

from __future__ import annotations

import time
import casadi as ca
import numpy as np

from swimoc.physics.dae import SwimmerDAE
from swimoc.solvers.result import OrbitResult, SolverError, Trajectory

__all__ = ["spectral_orbit", "DEFAULT_TIME_SAMPLES"]

#: Default number of time samples per period.
DEFAULT_TIME_SAMPLES = 256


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


def _peak(f: np.ndarray, upsample: int = 8) -> float:
    """max |f| of the trigonometric interpolant of periodic samples (zero-padded FFT)."""
    M = f.size
    F = np.fft.rfft(f)
    G = np.zeros(M * upsample // 2 + 1, dtype=complex)
    G[: F.size] = F
    if M % 2 == 0:
        G[F.size - 1] *= 0.5  # split the Nyquist term
    fine = np.fft.irfft(G, n=M * upsample) * upsample
    return float(max(np.max(np.abs(fine)), np.max(np.abs(f))))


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


def spectral_orbit(model, gait, n_time: int = DEFAULT_TIME_SAMPLES, phi_mean: float = 0.0) -> OrbitResult:
    """Periodic orbit of ``model`` (with a linear core) under ``gait``.

    Parameters
    ----------
    model : ExternalSwimmer
        Model whose DAE has a :class:`LinearCore`.
    gait : Gait
        phi(t) for the angle drive, tau~(t) for the torque drive.
    n_time : int
        Uniform time samples per period (even, >= 16).
    phi_mean : float
        Torque drive: the cycle mean of phi (the orientation anchor).

    Returns
    -------
    OrbitResult
    """
    t0 = time.perf_counter()
    dae: SwimmerDAE = model.dae
    core = dae.core
    if core is None:
        raise ValueError(f"{dae.name} has no linear core; use the collocation orbit solver")
    if int(n_time) != n_time or n_time < 16 or n_time % 2:
        raise ValueError(f"n_time must be an even integer >= 16, got {n_time!r}")
    if not np.isfinite(phi_mean):
        raise ValueError(f"phi_mean must be finite, got {phi_mean!r}")
    M = int(n_time)
    cache = model.__dict__.setdefault("_spectral_cache", {})
    if "reduced" not in cache:
        cache["reduced"] = core.reduced()
    A, B, _, _ = cache["reduced"]

    t = np.arange(M) / M
    u = model.inputs(gait, t)
    U = np.fft.rfft(u, axis=1)
    U[:, -1] = 0.0  # drop the Nyquist harmonic (not representable for a real signal)
    k = np.arange(U.shape[1])
    nc = len(core.ix)
    # one small complex solve per harmonic (an eigen-decomposition of A would be ~0.2 ms faster but
    # perturbs the orbit at the 1e-11 level, enough to change IPOPT's path from the OCP starts built on it)
    lhs = (2j * np.pi * k)[:, None, None] * np.eye(nc)[None] - A[None]
    Xc = np.linalg.solve(lhs, (B @ U).T[:, :, None])[:, :, 0].T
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
                # phi(t) = phi_mean + mean*(t - <t>) + periodic part with zero cycle mean
                x[i] = phi_mean + mean * (t - t.mean()) + (prim - prim.mean())
                dphi = float(mean)
            else:
                x[i] = prim + mean * t
    z, alg_res = res_list[0], res_list[2]
    outputs = {k: (v[0] if v.shape[0] == 1 else v) for k, v in zip(dae.outputs, res_list[3:])}
    qdot = outputs["Qdot"]
    dQ = qdot.mean(axis=1)
    Qs = np.abs(np.fft.rfft(qdot, axis=1))
    scale = max(float(np.max(Qs)), 1e-300)
    tail = float(np.max(Qs[:, (3 * Qs.shape[1]) // 4 :]) / scale)
    # a posteriori residual of the core ODE with the spectral derivative (exposes the
    # truncated Nyquist harmonic and any aliasing of the drive)
    dxc = np.fft.irfft(2j * np.pi * k * Xc, n=M, axis=1)
    forcing = B @ u
    core_res = float(np.max(np.abs(dxc - A @ xc - forcing)) / max(float(np.max(np.abs(forcing))), 1e-300))
    res = max(float(np.max(np.abs(alg_res))) if alg_res.size else 0.0, core_res)
    if not np.all(np.isfinite(x)) or not np.isfinite(res):
        raise SolverError("spectral orbit produced non-finite values", status="nonfinite")
    if "phi" in dae.u_names:
        dphi = 0.0  # prescribed periodic angle
    traj = Trajectory(t=t, x=x, z=z, u=u, outputs=outputs, x_names=dae.x_names, z_names=dae.z_names,
                      u_names=dae.u_names)
    torque = outputs["torque"]
    return OrbitResult(
        dQ=dQ, dphi=dphi, trajectory=traj, torque=torque, torque_max=_peak(torque),
        method="spectral", discretisation={"nodes": model.nodes, "n_time": M},
        residual=res, convergence={"spectral_tail": tail}, model=model.describe(), basis=model.basis,
        wall_s=time.perf_counter() - t0,
    )
