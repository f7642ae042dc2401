"""Batched spectral orbits: per-cycle results of many gaits of one linear-core model at once.

The batch runs through the same arrays as :func:`swimoc.solvers.spectral.spectral_orbit`
(transfer matrices cached per model and resolution, outputs assembled in numpy),
without trajectories; batches of :class:`~swimoc.gaits.Sinusoid` gaits are
sampled vectorised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swimoc.solvers.accuracy import DEFAULT_RTOL, check_rtol
from swimoc.solvers.floquet import floquet_linear_core
from swimoc.solvers.result import SolverError
from swimoc.solvers.spectral import DEFAULT_TIME_SAMPLES, MAX_TIME_SAMPLES, _check_n_time, _core_batch, _fast
from swimoc.solvers.spectral_peak import interpolant_peaks

__all__ = ["spectral_orbits", "OrbitBatch"]


def _sinusoid_inputs(model, gaits, t: np.ndarray) -> np.ndarray | None:
    """``model.inputs`` of a batch of :class:`Sinusoid` gaits at ``t`` in [0, 1), vectorised (None otherwise).

    The same arithmetic as :meth:`Sinusoid._eval` per gait, broadcast over the batch.
    """
    from swimoc.gaits.sinusoid import Sinusoid

    if not gaits or any(type(g) is not Sinusoid for g in gaits):
        return None
    if model.dae.u_names == ("phi", "phidot"):
        orders = (0, 1)
    elif len(model.dae.u_names) == 1:
        orders = (0,)
    else:
        return None
    amp = np.array([g.amplitude for g in gaits])[:, None]
    off = np.array([g.offset for g in gaits])[:, None]
    x = 2.0 * math.pi * t[None, :] + np.array([g.phase for g in gaits])[:, None]
    rows = [(amp * 1.0) * np.sin(x) + off if k == 0 else (amp * (2.0 * math.pi)) * np.cos(x) for k in orders]
    return np.stack(rows, axis=1)


@dataclass(frozen=True)
class OrbitBatch:
    """Per-cycle results of a batch of spectral orbits (arrays over the gaits).

    Attributes
    ----------
    dQ : (G, 2) array
    dphi, torque_max, residual : (G,) arrays
    error_estimate : (G,) array
        Relative error estimate of each orbit (see :func:`spectral_orbit`).
    n_time : (G,) int array
        Resolution each orbit was computed at.
    status : tuple of str
        'success' or 'not_converged' per gait.
    floquet_multipliers, neutral, stable
        Shared by all gaits (the linear core's multipliers do not depend on the gait).
    max_deflection : (G,) array or None
        Max tail deflection over the cycle (with ``deflection_x``), NaN otherwise.
    """

    dQ: np.ndarray
    dphi: np.ndarray
    torque_max: np.ndarray
    residual: np.ndarray
    error_estimate: np.ndarray
    n_time: np.ndarray
    status: tuple
    floquet_multipliers: np.ndarray
    neutral: dict
    stable: bool
    max_deflection: np.ndarray | None = None

    @property
    def success(self) -> np.ndarray:
        """Boolean array: status == 'success'."""
        return np.array([s == "success" for s in self.status], dtype=bool)

    def __len__(self) -> int:
        return self.dQ.shape[0]


def spectral_orbits(model, gaits, n_time: int | str = "auto", phi_mean: float = 0.0, *, rtol: float = DEFAULT_RTOL,
                    max_n_time: int = MAX_TIME_SAMPLES, batch: int = 256, inputs=None,
                    deflection_x=None) -> OrbitBatch:
    """Per-cycle results of many gaits at once (same model): the batched spectral solver.

    Parameters
    ----------
    model : ExternalSwimmer
    gaits : sequence of Gait
    n_time, phi_mean, rtol, max_n_time : as :func:`spectral_orbit`
        With 'auto', the gaits that miss the tolerance are redone at a finer
        resolution, the others keep theirs.
    batch : int
        Gaits per numpy batch (memory ~ batch * n_time * modes).
    inputs : callable, optional
        ``inputs(indices, t) -> (len(indices), nu, len(t))``: the drive inputs of
        those gaits at times ``t``, vectorised (e.g. a family of sinusoids); by
        default ``model.inputs`` per gait.
    deflection_x : array, optional
        Tail points at which ``max_deflection`` (max |y| over the cycle) is evaluated.

    Returns
    -------
    OrbitBatch
    """
    if not _fast(model) or model.dae.core is None:
        raise ValueError("spectral_orbits needs a model with a linear core and numpy hooks (ExternalSwimmer)")
    rtol = check_rtol(rtol)
    auto = isinstance(n_time, str)
    if auto and n_time != "auto":
        raise ValueError(f"n_time must be an even integer >= 16 or 'auto', got {n_time!r}")
    cap = _check_n_time(max_n_time, "max_n_time") if auto else _check_n_time(n_time)
    gaits = list(gaits)
    G = len(gaits)
    dQ, dphi = np.zeros((G, 2)), np.zeros(G)
    tmax, res, rel_all = np.zeros(G), np.zeros(G), np.full(G, np.inf)
    nt = np.zeros(G, dtype=int)
    ok_all = np.zeros(G, dtype=bool)
    defl = np.full(G, np.nan)
    todo = np.arange(G)
    M = min(DEFAULT_TIME_SAMPLES, cap) if auto else cap
    while todo.size:
        t = np.arange(M) / M
        nxt = []
        for s in range(0, todo.size, int(batch)):
            idx = todo[s:s + int(batch)]
            if inputs is None:
                u = _sinusoid_inputs(model, [gaits[i] for i in idx], t)
                if u is None:
                    u = np.stack([model.inputs(gaits[i], t) for i in idx])
            else:
                u = np.asarray(inputs(idx, t), dtype=float)
                if not np.all(np.isfinite(u)):
                    raise ValueError("gait evaluates to NaN or inf")
            r = _core_batch(model, u, M, phi_mean, full=False, deflection_x=deflection_x)
            if deflection_x is not None:
                defl[idx] = r["max_deflection"]
            # the verdict of swimoc.solvers.accuracy, vectorised
            e = np.maximum(r["e_dq"], r["e_dphi"])
            scale = np.maximum(np.linalg.norm(r["dQ"], axis=1), np.abs(r["dphi"]))
            ok = np.isfinite(e) & (e <= rtol * scale + r["floor"])
            with np.errstate(divide="ignore", invalid="ignore"):
                rel = np.where(scale > 0, e / np.where(scale > 0, scale, 1.0), np.where(e == 0, 0.0, np.inf))
            dQ[idx], dphi[idx], tmax[idx], res[idx] = r["dQ"], r["dphi"], interpolant_peaks(r["out"]["torque"]), r["res"]
            rel_all[idx], nt[idx], ok_all[idx] = np.where(np.isfinite(e), rel, np.inf), M, ok
            nxt.extend(idx[~ok].tolist())
        if not auto or M >= cap:
            break
        todo = np.asarray(nxt, dtype=int)
        M = min(cap, 2 * M)
    if not (np.all(np.isfinite(dQ)) and np.all(np.isfinite(dphi))):
        raise SolverError("spectral orbits produced non-finite values", status="nonfinite")
    fl = floquet_linear_core(model)
    return OrbitBatch(dQ=dQ, dphi=dphi, torque_max=tmax, residual=res, error_estimate=rel_all, n_time=nt,
                      status=tuple("success" if o else "not_converged" for o in ok_all),
                      floquet_multipliers=fl[0], neutral=fl[1], stable=fl[2], max_deflection=defl)
