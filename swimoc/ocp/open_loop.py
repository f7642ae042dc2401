"""Open-loop Floquet stability of a servo (angle-formulation) orbit: the torque drive linearised along it.

A servo orbit (the joint angle ``alpha(t)`` prescribed, piecewise linear) is
also a periodic orbit of the *torque* drive under the joint torque
``tau~(t)`` the servo needs.  Applied open loop (that torque as a fixed
function of time, no feedback), a perturbation ``d`` of the torque drive's
periodic states (tail modes and ``alpha``) obeys the variational equation
``d' = A(t) d`` with ``A = d f_torque / d x`` evaluated on the servo orbit
at ``tau~(t)`` (the algebraic unknowns eliminated in closed form, as in
:class:`~swimoc.ocp.shooting.Shooting`).  Its monodromy is integrated
together with the servo orbit itself, one CVODES integration per piece of
constant joint-angle rate (the pieces' exact ends; tolerances of the
:class:`~swimoc.ocp.shooting.Shooting` used), and its eigenvalues are the
open-loop Floquet multipliers (checked against finite differences of the
torque drive driven by the servo's torque, and against the torque drive's
own shooting on a servo orbit that follows it: ``tests/test_ocp_speed.py``).

No torque samples enter: the servo's exact joint torque, including its fast
response right after every rate switch, is the open-loop drive.  (The
earlier estimate integrated the torque drive for a period under a
piecewise-constant average of the sampled torque; that period drifted from
the servo orbit and its multipliers moved by ~1e-4 when the sampling was
refined.)
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from swimoc.ocp.formulation import Formulation
from swimoc.ocp.shooting import Shooting, merge_pieces

__all__ = ["OpenLoopLinearisation"]


class OpenLoopLinearisation:
    """The torque drive's variational equation along the orbits of an angle-formulation :class:`Shooting`.

    Parameters
    ----------
    shooting : Shooting
        An angle-formulation shooter (``kind == 'angle'``): its states, scales, tolerances and joint torque.
    """

    def __init__(self, shooting: Shooting) -> None:
        if shooting.form.kind != "angle":
            raise ValueError(f"shooting must be of the angle formulation, got {shooting.form.kind!r}")
        self.shooting = sh = shooting
        problem, form, S = sh.problem, sh.form, sh.S
        xh, ch, h, x, rhs, tau_expr = sh._sym
        ft = Formulation.build(problem, "torque", sh.modes)
        self.names = ft.names
        # the torque drive with the algebraic unknowns eliminated (affine in them), physical units
        y, tq, zs = ca.SX.sym("y", ft.na), ca.SX.sym("tau"), ca.SX.sym("z", ft.nz)
        g = ft.alg(y, zs, tq)
        z_expr = -ca.solve(ca.jacobian(g, zs), ca.substitute(g, zs, ca.DM.zeros(ft.nz)))
        f = ca.substitute(ft.ode(y, zs, tq), zs, z_expr)
        per = [i for i, p in enumerate(ft.periodic) if p]
        rest = [i for i in range(ft.na) if i not in per]
        # the periodic states' dynamics do not involve the others (orientation, position, quadratures: the
        # swimmer's equations are invariant under rigid motions), so their block of the monodromy is closed;
        # checked here, else every state is kept
        closed = not rest or ca.jacobian(f[per], y[rest]).nnz() == 0
        idx = per if closed else list(range(ft.na))
        self.idx, self.periodic = idx, [k for k, i in enumerate(idx) if i in per]
        s_t = np.array([S[form.index(n)] for n in ft.names])[idx]
        A = ca.jacobian(f[idx], y[idx])
        A = ca.diag(ca.DM(1.0 / s_t)) @ A @ ca.diag(ca.DM(s_t))  # the scaled states' Jacobian (same eigenvalues)
        # evaluated on the servo orbit: y = the angle formulation's state (by name), tau = its joint torque
        y_on = ca.vertcat(*[x[form.index(n)] for n in ft.names])
        A_on = ca.substitute(A, ca.vertcat(y, tq), ca.vertcat(y_on, tau_expr))
        n = len(idx)
        A_fun = ca.Function("open_loop_jacobian", [xh, ch], [A_on])
        f_fun = ca.Function("servo_rhs", [xh, ch], [rhs])
        X, Psi, C, H = ca.MX.sym("x", form.na), ca.MX.sym("Psi", n, n), ca.MX.sym("c"), ca.MX.sym("h")
        # the variational rows' dependence on the state is left out of CVODES's Newton matrix (stop_diff: it
        # needs second derivatives of the dynamics, most of the cost); it changes the corrector's iteration
        # only, not the error test (multipliers agree to 2e-10 with the full matrix, in half the time)
        ode = ca.vertcat(H * f_fun(X, C), ca.vec(H * ca.mtimes(ca.stop_diff(A_fun(X, C), 1), Psi)))
        opts = {"abstol": sh.rtol, "reltol": sh.rtol, "max_num_steps": 200000}
        F = ca.integrator("open_loop_piece", "cvodes", {"x": ca.vertcat(X, ca.vec(Psi)), "p": ca.vertcat(C, H),
                                                         "ode": ode}, 0.0, 1.0, opts)
        X0, P = ca.MX.sym("x0", form.na), ca.MX.sym("p", 2)
        out = F(x0=ca.vertcat(X0, ca.vec(ca.DM.eye(n))), p=P)["xf"]
        self.step = ca.Function("open_loop_step", [X0, P], [out[:form.na], ca.reshape(out[form.na:], n, n)])

    def period(self, edges, controls, x0: dict) -> dict:
        """One period of the servo orbit under the piecewise-constant rate ``controls`` on ``edges`` from the
        state ``x0`` (physical, by name; missing names 0) and the open-loop monodromy along it.

        Returns
        -------
        dict
            ``monodromy`` (scaled periodic states of the torque drive), ``floquet_multipliers`` (its
            eigenvalues, largest modulus first), ``stable`` (every modulus < 1), ``x_end`` / ``x_start``
            (physical, by name), ``pieces``, ``periodicity_residual`` (max over the periodic states of the change in one
            period, scaled), ``wall_s``.
        """
        t0 = time.perf_counter()
        sh = self.shooting
        form = sh.form
        e, v = merge_pieces(edges, controls)
        x = np.array([float(x0.get(n, 0.0)) for n in form.names]) / sh.S
        start = x.copy()
        M = np.eye(len(self.idx))
        for k in range(v.size):
            xf, J = self.step(x, [v[k] / sh.c_scale, e[k + 1] - e[k]])
            x = np.array(xf, dtype=float).ravel()
            M = np.array(J, dtype=float) @ M
        Mp = M[np.ix_(self.periodic, self.periodic)]
        mu = np.linalg.eigvals(Mp)
        mu = mu[np.argsort(-np.abs(mu), kind="stable")]
        per = [i for i, p in enumerate(form.periodic) if p]
        return {"monodromy": Mp, "floquet_multipliers": mu, "stable": bool(np.max(np.abs(mu)) < 1.0),
                "x_start": dict(zip(form.names, start * sh.S)), "x_end": dict(zip(form.names, x * sh.S)),
                "periodicity_residual": float(np.max(np.abs(x[per] - start[per]))), "pieces": int(v.size),
                "wall_s": time.perf_counter() - t0}
