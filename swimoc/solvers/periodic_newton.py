"""Newton's method for the periodic Radau collocation equations, condensed interval by interval (numpy).

The equations are those of :func:`swimoc.solvers.orbit_collocation._build`: on
each of K intervals the collocation residuals at the d stages (``h f(X_j, Z_j,
u_j) - sum_r C[r, j] X_r`` and ``g(X_j, Z_j, u_j)``), continuity
``x_{k+1} = x_end(k)``, periodicity of the periodic states and the anchors
``x_0[i] = anchor_i`` of the drift states.  One Newton step linearises them
and eliminates the stage unknowns of every interval with one dense solve per
interval (all K at once, batched):

    ds_k = a_k + S_k dx_k,            dx_{k+1} = b_k + M_k dx_k,

so the whole step reduces to one ``nx x nx`` system for ``dx_0`` (the
periodicity and anchor rows, with the product of the interval maps
``M_{K-1} ... M_0``), followed by the forward recursion.  The cost per step is
linear in K; the stage function and its Jacobians are one mapped CasADi call
(built once per (model class, drive, modes, K, d): the parameters are symbols).

At the converged point the product of the ``M_k`` is the monodromy of the
collocation scheme, the matrix :func:`swimoc.solvers.floquet.floquet_collocation`
computes, so the Floquet multipliers come with no extra work.
"""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np

__all__ = ["CondensedNewton", "NewtonFailure"]


class NewtonFailure(RuntimeError):
    """Newton did not reach the tolerance (``status``, ``res``, ``iters`` as attributes)."""

    def __init__(self, status: str, res: float, iters: int) -> None:
        super().__init__(status)
        self.status, self.res, self.iters = status, res, iters


class CondensedNewton:
    """The condensed Newton solver of the periodic collocation equations of one DAE on K intervals.

    Parameters
    ----------
    dae : SwimmerDAE
        Possibly with symbolic parameters ``psym`` (then :meth:`solve` takes their values).
    psym : casadi.SX or None
    scheme : CollocationScheme
    K : int
        Intervals per period.
    """

    def __init__(self, dae, psym, scheme, K: int) -> None:
        self.nx, self.nz, self.nu = dae.nx, dae.nz, dae.nu
        self.d, self.K, self.h = scheme.degree, int(K), 1.0 / int(K)
        self.C, self.D = np.asarray(scheme.C), np.asarray(scheme.D)
        self.periodic = np.array(dae.periodic, dtype=bool)
        ins = [dae.x, dae.z, dae.u] + ([] if psym is None else [psym])
        outs = [dae.ode, dae.alg, ca.jacobian(dae.ode, dae.x), ca.jacobian(dae.ode, dae.z),
                ca.jacobian(dae.alg, dae.x), ca.jacobian(dae.alg, dae.z)]
        self.stage = ca.Function("stage_jac", ins, [ca.densify(o) for o in outs]).map(self.K * self.d)
        nx, nz, d = self.nx, self.nz, self.d
        self._lock = threading.Lock()
        self._buffers = None
        if hasattr(self.stage, "buffer"):  # evaluation on our own numpy buffers (no DM conversion)
            fb, ev = self.stage.buffer()
            args = [np.zeros(self.stage.nnz_in(i)) for i in range(self.stage.n_in())]  # (p repeated n times)
            res = [np.zeros(self.stage.sparsity_out(i).numel()) for i in range(6)]
            for i, a in enumerate(args):
                fb.set_arg(i, memoryview(a))
            for i, r in enumerate(res):
                fb.set_res(i, memoryview(r))
            self._buffers = (fb, ev, args, res)
        self.ns = d * (nx + nz)
        # the constant part of the local Jacobian: -C[r, j] I in the ode rows of stage j, columns X_r
        A0 = np.zeros((self.ns, self.ns))
        for j in range(d):
            for r in range(d):
                A0[j * nx:(j + 1) * nx, r * nx:(r + 1) * nx] -= self.C[r + 1, j + 1] * np.eye(nx)
        self.A0 = A0
        Bx = np.zeros((self.ns, nx))  # d R / d x_k
        for j in range(d):
            Bx[j * nx:(j + 1) * nx] = -self.C[0, j + 1] * np.eye(nx)
        self.Bx = Bx
        E = np.zeros((nx, self.ns))  # x_end = D0 x_k + E s_k
        for r in range(d):
            E[:, r * nx:(r + 1) * nx] = self.D[r + 1] * np.eye(nx)
        self.E = E

    # ------------------------------------------------------------------ pieces
    def _stage(self, args: list) -> list:
        """The six stage outputs (ode, alg and their x/z Jacobians, dense) as numpy arrays."""
        if self._buffers is None:
            return [np.asarray(v.full(), dtype=float) for v in self.stage(*args)]
        fb, ev, bufs, res = self._buffers
        with self._lock:
            for b, a in zip(bufs, args):
                a = np.asarray(a, dtype=float).ravel(order="F")
                b[:] = a if a.size == b.size else np.tile(a, b.size // a.size)  # parameters: one per point
            ev()
            if fb.ret() != 0:
                raise NewtonFailure("evaluation_failed", float("nan"), 0)
            return [r.reshape(self.stage.size_out(i), order="F").copy() for i, r in enumerate(res)]

    def _evaluate(self, xs, Xst, Zst, u, pvals, anchor_values):
        """Residual pieces and local Jacobians at the point (xs, Xst, Zst)."""
        K, d, nx, nz, h = self.K, self.d, self.nx, self.nz, self.h
        args = [Xst, Zst, u] + ([] if pvals is None else [pvals])
        f, g, fx, fz, gx, gz = self._stage(args)
        xk = xs.T  # (K, nx)
        Xk = Xst.T.reshape(K, d, nx)
        Zk = Zst.T.reshape(K, d, nz)
        xp = self.C[0, 1:][None, :, None] * xk[:, None, :] + np.einsum("rj,krn->kjn", self.C[1:, 1:], Xk)
        R_ode = h * f.T.reshape(K, d, nx) - xp
        R_alg = g.T.reshape(K, d, nz)
        R = np.concatenate([R_ode.reshape(K, d * nx), R_alg.reshape(K, d * nz)], axis=1)
        x_end = self.D[0] * xk + np.einsum("r,krn->kn", self.D[1:], Xk)  # (K, nx)
        e = xk[1:] - x_end[:-1]  # continuity residuals xs[k+1] - x_end(k)
        close = xk[0] - x_end[-1]
        closure = np.where(self.periodic, close, xk[0] - anchor_values)
        res = max(float(np.max(np.abs(R))), float(np.max(np.abs(e))) if e.size else 0.0,
                  float(np.max(np.abs(closure))))
        # local Jacobians d R_k / d s_k, s_k = (X_k1..X_kd, Z_k1..Z_kd)
        A = np.broadcast_to(self.A0, (K, self.ns, self.ns)).copy()
        fx = fx.reshape(nx, K * d, nx).transpose(1, 0, 2).reshape(K, d, nx, nx)
        fz = fz.reshape(nx, K * d, nz).transpose(1, 0, 2).reshape(K, d, nx, nz)
        gx = gx.reshape(nz, K * d, nx).transpose(1, 0, 2).reshape(K, d, nz, nx)
        gz = gz.reshape(nz, K * d, nz).transpose(1, 0, 2).reshape(K, d, nz, nz)
        oz = d * nx
        for j in range(d):
            rx, rz = slice(j * nx, (j + 1) * nx), slice(oz + j * nz, oz + (j + 1) * nz)
            A[:, rx, rx] += h * fx[:, j]
            A[:, rx, rz] = h * fz[:, j]
            A[:, rz, rx] = gx[:, j]
            A[:, rz, rz] = gz[:, j]
        return res, R, e, close, x_end, A

    def _condense(self, R, e, A):
        """``a_k, S_k`` (stage elimination) and the interval maps ``M_k``, ``b_k``."""
        K, nx = self.K, self.nx
        rhs = np.concatenate([-R[:, :, None], -np.broadcast_to(self.Bx, (K,) + self.Bx.shape)], axis=2)
        sol = np.linalg.solve(A, rhs)  # (K, ns, 1 + nx)
        a, S = sol[:, :, 0], sol[:, :, 1:]
        M = self.D[0] * np.eye(nx)[None] + self.E[None] @ S  # (K, nx, nx)
        Ea = a @ self.E.T  # (K, nx)
        return a, S, M, Ea

    # ------------------------------------------------------------------ solve
    def solve(self, xs, Xst, Zst, u, pvals, anchor_values, tol: float, max_iter: int):
        """Newton from (xs, Xst, Zst) until the max residual is at most ``tol``.

        Parameters
        ----------
        xs, Xst, Zst : arrays (nx, K), (nx, K d), (nz, K d)
            Start (not modified).
        u : (nu, K d) stage inputs
        pvals : array or None
            Parameter values (with a parametric DAE).
        anchor_values : (nx,) array
            Targets of the drift states' anchor rows (entries of periodic states unused).
        tol : float
        max_iter : int

        Returns
        -------
        dict
            ``xs, Xst, Zst, res, iters`` and ``monodromy``: a callable returning the product of the
            interval maps at the solution (computed on the first call).

        Raises
        ------
        NewtonFailure
        """
        K, d, nx, nz = self.K, self.d, self.nx, self.nz
        xs, Xst, Zst = (np.array(v, dtype=float) for v in (xs, Xst, Zst))
        anchor_values = np.asarray(anchor_values, dtype=float)
        per = self.periodic
        iters = 0
        while True:
            res, R, e, close, x_end, A = self._evaluate(xs, Xst, Zst, u, pvals, anchor_values)
            if not np.isfinite(res):
                raise NewtonFailure("nonfinite", res, iters)
            if res <= tol:
                return {"xs": xs, "Xst": Xst, "Zst": Zst, "res": res, "iters": iters,
                        "monodromy": _Monodromy(self, R, e, A)}
            if iters >= max_iter:
                raise NewtonFailure("max_iteration_reached", res, iters)
            try:
                a, S, M, Ea = self._condense(R, e, A)
            except np.linalg.LinAlgError:
                raise NewtonFailure("singular", res, iters) from None
            # dx_k = beta_k + Pi_k dx_0 through the continuity rows dx_{k+1} = (-e_k + E a_k) + M_k dx_k
            # both recursions in one product per interval: W_k = [[Pi_k, beta_k], [0, 1]],
            # W_{k+1} = [[M_k, -e_k + E a_k], [0, 1]] W_k
            Maug = np.zeros((K - 1, nx + 1, nx + 1))
            Maug[:, :nx, :nx] = M[:-1]
            Maug[:, :nx, nx] = Ea[:-1] - e
            Maug[:, nx, nx] = 1.0
            W = np.empty((K, nx + 1, nx + 1))
            W[0] = np.eye(nx + 1)
            for k in range(K - 1):
                np.matmul(Maug[k], W[k], out=W[k + 1])
            Pi, beta = W[:, :nx, :nx], W[:, :nx, nx]
            be = Ea[-1] + M[-1] @ beta[-1]  # d x_end(K-1) = be + Pe dx_0
            Pe = M[-1] @ Pi[-1]
            # closure: periodic rows dx_0 - dx_end = -(x_0 - x_end); anchor rows dx_0 = anchor - x_0
            L = np.where(per[:, None], np.eye(nx) - Pe, np.eye(nx))
            r = np.where(per, be - close, anchor_values - xs[:, 0])
            try:
                dx0 = np.linalg.solve(L, r)
            except np.linalg.LinAlgError:
                raise NewtonFailure("singular", res, iters) from None
            dx = beta + Pi @ dx0  # (K, nx)
            ds = a + np.einsum("kij,kj->ki", S, dx)
            xs += dx.T
            Xst += ds[:, :d * nx].reshape(K, d, nx).reshape(K * d, nx).T
            Zst += ds[:, d * nx:].reshape(K, d, nz).reshape(K * d, nz).T
            iters += 1


class _Monodromy:
    """The product of the interval maps at the solution, formed when first asked for (:meth:`__call__`)."""

    def __init__(self, solver: CondensedNewton, R, e, A) -> None:
        self._args, self._solver, self._value = (R, e, A), solver, None

    def __call__(self) -> np.ndarray:
        if self._value is None:
            M = self._solver._condense(*self._args)[2]
            P = np.eye(self._solver.nx)
            for k in range(self._solver.K):
                P = M[k] @ P
            self._value, self._args = P, None
        return self._value
