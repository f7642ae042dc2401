"""Energy balance of a periodic orbit: drive work per cycle = viscous dissipation per cycle.

Over one period of the periodic regime the elastic energy returns to its
value, so the work of the drive (external torque on the cargo, or joint
torque on the relative angle) equals the energy dissipated by the drag on
tail and cargo.  :func:`energy_balance` computes both sides *independently
of the model's velocity formulas*: the dissipation from the material-point
velocities obtained by differentiating the tail's shape in time (FFT on the
orbit's uniform samples) and the resistive-force drag, the work from the
torque output (the weak-form reaction) times the drive rate.  Units: work per
cycle in B omega^-1 ... i.e. scaled by ``B / L`` (moments) times radians, as eps
times the per-eps quantities of the model.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import legendre as npleg

from swimoc.registry import swimmer as swimmer_family

__all__ = ["energy_balance"]


def _fft_derivative(v: np.ndarray) -> np.ndarray:
    """d/dt of periodic samples on a uniform open grid of [0, 1) (last axis)."""
    n = v.shape[-1]
    F = np.fft.rfft(v, axis=-1)
    k = np.arange(F.shape[-1])
    D = 2j * np.pi * k
    if n % 2 == 0:
        D[-1] = 0.0
    return np.fft.irfft(F * D, n=n, axis=-1)


def energy_balance(orbit, model, n_s: int = 48) -> dict[str, float]:
    """Drive work and drag dissipation over one cycle of a nonlinear-model orbit.

    Parameters
    ----------
    orbit : OrbitResult
        Periodic orbit on a uniform grid (collocation interval ends).
    model : NonlinearExternalSwimmer or NonlinearInternalSwimmer
    n_s : int
        Gauss points along the tail for the dissipation integral.

    Returns
    -------
    dict
        ``work`` (drive work per cycle), ``dissipation`` (tail + cargo, per cycle),
        ``dissipation_model`` (the model's own dissipation output, per cycle) and
        ``imbalance`` = ``|work - dissipation| / |work|``.
    """
    p, b = model.params, model.basis
    tr = orbit.trajectory
    t = tr.t
    if t[-1] < 1.0 - 1e-14:
        raise ValueError("energy_balance needs the closed uniform grid of a collocation orbit")
    sl = slice(0, t.size - 1)
    c = tr.x[: model.modes, sl]
    fam = swimmer_family(model.kind)
    # the hinge angle (tail direction phi + alpha); a clamped tail has none
    alpha = np.asarray(tr[fam.angle], dtype=float)[sl] if fam.hinged else np.zeros(t.size - 1)
    phidot = np.asarray(tr["phidot"], dtype=float)[sl]
    phi = np.asarray(tr["phi"], dtype=float)[sl]
    qdot = np.asarray(tr["Qdot"], dtype=float)[:, sl]
    # tail points in the cargo frame: l(s) = rho e1 + R(alpha) (x(s), y(s)); periodic in t
    xg, wg = npleg.leggauss(n_s)
    s, w = 0.5 * (xg + 1.0), 0.5 * wg
    x, y = b.centreline(c, s)  # (n_s, nt)
    ca_, sa = np.cos(alpha), np.sin(alpha)
    lx = p.rho + ca_ * x - sa * y
    ly = sa * x + ca_ * y
    ldot_x, ldot_y = _fft_derivative(lx), _fft_derivative(ly)
    # cargo velocity in the cargo frame
    cp, sp = np.cos(phi), np.sin(phi)
    qbx = cp * qdot[0] + sp * qdot[1]
    qby = -sp * qdot[0] + cp * qdot[1]
    # material velocity in the cargo frame: Qdot + phidot e3 x l + ldot
    vx = qbx - phidot * ly + ldot_x
    vy = qby + phidot * lx + ldot_y
    # tangent in the cargo frame: angle alpha + vartheta(s)
    th = alpha + b.angle(c, s)
    tx, ty = np.cos(th), np.sin(th)
    vt = vx * tx + vy * ty
    vn = -vx * ty + vy * tx
    tail = np.einsum("j,jt->t", w, vn**2 + p.gamma * vt**2)
    cargo = p.eta * (qbx**2 + qby**2) + p.eta_rot * phidot**2
    diss = p.eps * float(np.mean(tail + cargo))
    rate = np.asarray(tr[fam.angle + "dot"], dtype=float)[sl]  # the actuated angle's rate
    work = p.eps * float(np.mean(np.asarray(orbit.torque, dtype=float)[sl] * rate))
    diss_model = p.eps * float(np.mean(np.asarray(tr["dissipation"], dtype=float)[sl]))
    return {"work": work, "dissipation": diss, "dissipation_model": diss_model,
            "imbalance": abs(work - diss) / max(abs(work), 1e-300)}
