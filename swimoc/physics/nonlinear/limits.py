"""The small-deflection limit: what the paper's linear model drops at second order in the deflection.

The linear model's longitudinal balance (paper eq. (flag1), integrated into
(ext2) and (int2)) keeps ``(gamma-1)(u^y + x thetadot) y_x`` but not the term
``(gamma-1) y_t y_x`` of the tangential drag ``(gamma-1)(V.t)t``: with
``V = (u^x - thetadot y) e_theta + (u^y + x thetadot + y_t) e_theta_perp`` and
``t = e_theta + y_x e_theta_perp + O(y^2)``, the e_theta component of the drag is

    gamma (u^x - thetadot y) + (gamma-1) (u^y + x thetadot + y_t) y_x + O(y^3).

That term is quadratic in the deflection, the same order as the propulsive
terms kept, so the linear model is *not* the small-amplitude limit of the
geometrically exact one at fixed eps: as the amplitude A -> 0, the relative
difference of dQ tends to a constant.  It is small at small eps because at
leading order ``y = -eps p1(x) phidot(t)`` is a standing wave, for which
``int int y_t y_x dx dt = eps^2 int p1 p1' dx int phidot phiddot dt`` vanishes
for every periodic gait in the longitudinal direction; what is left is

* O(eps^3) in dQ (relative O(eps^2)) for the time-symmetric sinusoid, and
* O(eps^2) in the lateral dQ of gaits without time symmetry
  (``int phidot phiddot e_phi dt = -(1/2) int phidot^3 e_phi_perp dt != 0``),
  i.e. a relative O(eps) error there.

Adding the term to the linear model's u^x (a pure post-processing of a linear
orbit, :func:`longitudinal_defect`) restores the limit: the remaining
difference is O(A^2) relative (``tests/test_nonlinear_limits.py``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["longitudinal_defect"]


def longitudinal_defect(orbit, model) -> tuple[np.ndarray, float]:
    """The cycle displacement the linear model misses at second order in the deflection.

    ``delta u^x = -(gamma - 1) / (eta + gamma) int_0^1 y_x y_t dx`` (its
    longitudinal balance divided by its u^x coefficient), integrated as
    ``delta dQ = int delta u^x e_theta dt`` over the orbit.

    Parameters
    ----------
    orbit : OrbitResult
        A periodic orbit of the *linear* external swimmer (``swimoc.physics.external``).
        Uniform samples are needed: the spectral solver's grid (cycle mean =
        spectral quadrature) or the collocation grid (trapezoid rule).
    model : ExternalSwimmer
        The linear model that produced ``orbit``.

    Returns
    -------
    (delta_dQ, delta_dphi)
        Lab-frame correction of dQ (2,) and of dphi (0 for the external swimmer).
    """
    from swimoc.physics.external import ExternalSwimmer

    if not isinstance(model, ExternalSwimmer) or getattr(model, "model_name", "linear") != "linear":
        raise ValueError("longitudinal_defect: model must be the linear external swimmer")
    tr = orbit.trajectory
    N, p = model.modes, model.params
    ode = model.dae.functions()["ode"]
    c = tr.x[:N]
    cdot = np.array(ode.map(tr.t.size)(tr.x, tr.z, tr.u), dtype=float)[:N]
    integral = np.einsum("kt,kl,lt->t", cdot, model.basis.D, c)  # int y_t y_x dx (D[k,l] = int psi_l' psi_k)
    dux = -(p.gamma - 1.0) / (p.eta + p.gamma) * integral
    phi = np.asarray(tr["phi"], dtype=float)
    f = np.vstack([dux * np.cos(phi), dux * np.sin(phi)])
    if tr.t[-1] >= 1.0 - 1e-14:  # closed grid: trapezoid
        dq = np.trapezoid(f, tr.t, axis=1) if hasattr(np, "trapezoid") else np.trapz(f, tr.t, axis=1)
    else:  # open uniform grid: periodic mean
        dq = np.mean(f, axis=1)
    return dq, 0.0
