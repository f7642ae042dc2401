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

What keeps a step cheap (issue #11):

* the quadrature states (phi and Q: nothing but their own rates depends on
  them, :func:`_quadrature_states`) make each interval's stage system block
  lower triangular; the core block is solved first, then the small quadrature
  block, instead of one dense solve of the whole system;
* the local Jacobians are scattered from CasADi's output buffers in one indexed
  assignment;
* when the quadratic convergence of the last two residuals predicts that the
  new point meets the tolerance, it is checked by its residuals alone (about
  half the instructions); the Jacobians follow only if the check fails;
* a cold start gets its algebraic unknowns solved from the states after the
  first step (``project``), often saving a step.

The product of the ``M_k`` is the monodromy of the collocation scheme, the
matrix :func:`swimoc.solvers.floquet.floquet_collocation` computes, so the
Floquet multipliers come with no extra work: from the Jacobians at the solution,
or from the last step's maps when that step started at a residual of at most
:data:`MONODROMY_RESIDUAL` (they differ from those at the solution by about that,
relative; ``tests/test_solvers_newton.py`` compares both).
"""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np

__all__ = ["CondensedNewton", "NewtonFailure", "MONODROMY_RESIDUAL"]

#: The Floquet monodromy may come from the interval maps of the last Newton step when that step started
#: from a residual at most this (they differ from the maps at the solution by about that relative at most;
#: 4e-10 or less for the benchmark gaits of benchmarks/run.py).
MONODROMY_RESIDUAL = 1e-7
#: Safety factor on the quadratic prediction of the next residual (residual-only convergence check).
PREDICT_SAFETY = 100.0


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
        # residuals dense, Jacobians with their structural nonzeros only (scattered into the local Jacobian)
        outs = [ca.densify(dae.ode), ca.densify(dae.alg), ca.jacobian(dae.ode, dae.x), ca.jacobian(dae.ode, dae.z),
                ca.jacobian(dae.alg, dae.x), ca.jacobian(dae.alg, dae.z)]
        self._pfun = None
        if psym is not None:  # subexpressions of the parameters alone: once per solve, not at every stage point
            flat, syms, pexpr = ca.extract_parametric(ca.vertcat(*[ca.vec(o) for o in outs]), psym)
            if len(syms):
                self._pfun = ca.Function("stage_params", [psym], [ca.vertcat(*pexpr)])
                ins = ins + [ca.vertcat(*syms)]
                sizes = np.cumsum([0] + [o.numel() for o in outs])
                outs = [ca.reshape(flat[int(a):int(b)], o.size1(), o.size2())
                        for a, b, o in zip(sizes[:-1], sizes[1:], outs)]
        patterns = [o.sparsity() for o in outs[2:]]
        self.stage = ca.Function("stage_jac", ins, outs).map(self.K * self.d)
        # the residuals alone (about half the instructions): the convergence check after a step
        self.stage_res = ca.Function("stage_res", ins, outs[:2]).map(self.K * self.d)
        self._pkey = None
        nx, nz, d = self.nx, self.nz, self.d
        self._lock = threading.Lock()
        self._buffers = {"jac": _buffers(self.stage), "res": _buffers(self.stage_res)}
        self.ns = d * (nx + nz)
        # the constant part of the local Jacobian: -C[r, j] I in the ode rows of stage j, columns X_r
        A0 = np.zeros((self.ns, self.ns))
        for j in range(d):
            for r in range(d):
                A0[j * nx:(j + 1) * nx, r * nx:(r + 1) * nx] -= self.C[r + 1, j + 1] * np.eye(nx)
        Bx = np.zeros((self.ns, nx))  # d R / d x_k
        for j in range(d):
            Bx[j * nx:(j + 1) * nx] = -self.C[0, j + 1] * np.eye(nx)
        E = np.zeros((nx, self.ns))  # x_end = D0 x_k + E s_k
        for r in range(d):
            E[:, r * nx:(r + 1) * nx] = self.D[r + 1] * np.eye(nx)
        # stage unknowns (and residual rows) ordered [core; quadrature]: the quadrature states (e.g. phi, Q)
        # enter no equation but their own, so the local Jacobian is block lower triangular in this order
        quad = _quadrature_states(dae)
        self.quad = quad
        iq = [j * nx + i for j in range(d) for i in quad]
        perm = np.array([i for i in range(self.ns) if i not in set(iq)] + iq, dtype=int)
        self.perm, self.iperm = perm, np.argsort(perm)
        self.nq = len(iq)
        self.nc = self.ns - self.nq
        self.core_states = np.array([i for i in range(nx) if i not in quad], dtype=int)
        self.A0, self.Bx, self.E = A0[perm][:, perm], Bx[perm], E[:, perm]
        # scatter of the stage Jacobians into the (permuted) local Jacobian: one indexed assignment per step
        dest, scale = [], []
        for sp, (ro, co, fac) in zip(patterns, [(0, 0, self.h), (0, d * nx, self.h), (d * nx, 0, 1.0),
                                                (d * nx, d * nx, 1.0)]):
            r, c = (np.asarray(v, dtype=int) for v in sp.get_triplet())  # nonzeros in CasADi's storage order
            rstep, cstep = (nx if ro == 0 else nz), (nx if co == 0 else nz)
            for j in range(d):
                rows, cols = self.iperm[ro + j * rstep + r], self.iperm[co + j * cstep + c]
                dest.append(rows * self.ns + cols)
                scale.append(np.full(r.size, fac))
        self._dest = np.concatenate(dest)
        self._scale = np.concatenate(scale)
        self._A0_dest = self.A0.ravel()[self._dest]

    # ------------------------------------------------------------------ pieces
    def _stage(self, args: list, which: str = "jac") -> list:
        """The stage outputs (ode, alg and with ``which='jac'`` the nonzeros of their x/z Jacobians), raw buffers.

        Call with :attr:`_lock` held when buffered: the arrays are the buffers themselves, valid
        until the next evaluation.
        """
        buffers = self._buffers[which]
        if buffers is None:
            fn = self.stage if which == "jac" else self.stage_res
            out = fn(*args)
            return [np.asarray(v.nonzeros(), dtype=float) for v in (out if isinstance(out, (list, tuple)) else [out])]
        fb, ev, bufs, res = buffers
        for b, a in zip(bufs, args):
            a = np.asarray(a, dtype=float).ravel(order="F")
            if a.size == b.size:
                b[:] = a
            else:  # parameters: one per point
                b.reshape(-1, a.size)[:] = a
        ev()
        if fb.ret() != 0:
            raise NewtonFailure("evaluation_failed", float("nan"), 0)
        return res

    def _parametric(self, pvals) -> np.ndarray:
        """The parameter-only subexpressions of the stage function at ``pvals`` (cached for the last values)."""
        p = np.asarray(pvals, dtype=float).ravel()
        key = p.tobytes()
        hit = self._pkey
        if hit is None or hit[0] != key:
            hit = self._pkey = (key, np.asarray(self._pfun(p), dtype=float).ravel())
        return hit[1]

    def _evaluate(self, xs, Xst, Zst, u, pvals, anchor_values, jac: bool = True):
        """Residual pieces and (with ``jac``, else None) the local Jacobians at (xs, Xst, Zst),
        in the [core; quadrature] order."""
        K, d, nx, nz, h = self.K, self.d, self.nx, self.nz, self.h
        args = [Xst, Zst, u] + ([] if pvals is None else [pvals])
        if self._pfun is not None:
            args.append(self._parametric(pvals))
        xk = xs.T  # (K, nx)
        Xk = Xst.T.reshape(K, d, nx)
        xp = self.C[0, 1:][None, :, None] * xk[:, None, :] + np.einsum("rj,krn->kjn", self.C[1:, 1:], Xk)
        R = np.empty((K, self.ns))  # stage order: ode rows of the d stages, then their alg rows
        V = None
        with self._lock:
            out = self._stage(args, "jac" if jac else "res")
            np.multiply(h, out[0].reshape(K, d * nx), out=R[:, :d * nx])
            R[:, d * nx:] = out[1].reshape(K, d * nz)
            if jac:  # local Jacobians d R_k / d s_k, s_k = (X_k1..X_kd, Z_k1..Z_kd): one scatter below
                V = np.concatenate([o.reshape(K, -1) for o in out[2:]], axis=1)
        R[:, :d * nx] -= xp.reshape(K, d * nx)
        A = None
        if V is not None:
            V *= self._scale
            V += self._A0_dest
            A = np.empty((K, self.ns * self.ns))
            A[:] = self.A0.ravel()
            A[:, self._dest] = V
            A = A.reshape(K, self.ns, self.ns)
        x_end = self.D[0] * xk + np.einsum("r,krn->kn", self.D[1:], Xk)  # (K, nx)
        e = xk[1:] - x_end[:-1]  # continuity residuals xs[k+1] - x_end(k)
        close = xk[0] - x_end[-1]
        closure = np.where(self.periodic, close, xk[0] - anchor_values)
        res = max(float(np.abs(R).max()), float(np.abs(e).max()) if e.size else 0.0, float(np.abs(closure).max()))
        return res, R[:, self.perm], e, close, x_end, A

    def _condense(self, R, e, A):
        """``a_k, S_k`` (stage elimination) and the interval maps ``M_k``, ``b_k`` (block triangular solve)."""
        K, nx, nc = self.K, self.nx, self.nc
        if self.nq == 0:
            rhs = np.concatenate([-R[:, :, None], -np.broadcast_to(self.Bx, (K,) + self.Bx.shape)], axis=2)
            sol = np.linalg.solve(A, rhs)  # (K, ns, 1 + nx)
        else:
            # the core block first (its rows depend neither on the quadrature unknowns nor on their starts) ...
            cs = self.core_states
            rc = np.empty((K, nc, 1 + cs.size))
            rc[:, :, 0] = -R[:, :nc]
            rc[:, :, 1:] = -self.Bx[:nc, cs]
            solc = np.linalg.solve(A[:, :nc, :nc], rc)
            sol = np.zeros((K, self.ns, 1 + nx))
            sol[:, :nc, 0] = solc[:, :, 0]
            sol[:, :nc, 1 + cs] = solc[:, :, 1:]
            # ... then the quadrature block, forced by the core solution
            rq = np.empty((K, self.nq, 1 + nx))
            rq[:, :, 0] = -R[:, nc:]
            rq[:, :, 1:] = -self.Bx[nc:]
            rq -= A[:, nc:, :nc] @ sol[:, :nc]
            sol[:, nc:] = np.linalg.solve(A[:, nc:, nc:], rq)
        a, S = sol[:, :, 0], sol[:, :, 1:]
        M = self.D[0] * np.eye(nx)[None] + self.E[None] @ S  # (K, nx, nx)
        Ea = a @ self.E.T  # (K, nx)
        return a, S, M, Ea

    # ------------------------------------------------------------------ solve
    def solve(self, xs, Xst, Zst, u, pvals, anchor_values, tol: float, max_iter: int, project=None):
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
        project : callable, optional
            ``project(Xst, u) -> Zst``: the algebraic unknowns solved from the stage states (the
            algebraic equations are affine in z).  Applied after the first step: from a distant
            start (e.g. zero) it removes the error of the linearised algebraic balances, and the
            Newton steps that follow start closer (often one step fewer).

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
        jac, history, last = True, [], None
        while True:
            res, R, e, close, x_end, A = self._evaluate(xs, Xst, Zst, u, pvals, anchor_values, jac)
            if not np.isfinite(res):
                raise NewtonFailure("nonfinite", res, iters)
            if res <= tol:
                if A is not None:
                    mono = _Monodromy(self, R, e, A)
                elif last is not None and last[0] <= MONODROMY_RESIDUAL:
                    mono = _Monodromy(self, value=last[1])  # the maps of the last step, at residual last[0]
                else:  # the Jacobians at the solution, when asked for
                    mono = _Monodromy(self, point=(xs, Xst, Zst, u, pvals, anchor_values))
                return {"xs": xs, "Xst": Xst, "Zst": Zst, "res": res, "iters": iters, "monodromy": mono}
            if A is None:  # the residual-only check failed: the Jacobians at this point
                res, R, e, close, x_end, A = self._evaluate(xs, Xst, Zst, u, pvals, anchor_values, True)
            if iters >= max_iter:
                raise NewtonFailure("max_iteration_reached", res, iters)
            try:
                a, S, M, Ea = self._condense(R, e, A)
            except np.linalg.LinAlgError:
                raise NewtonFailure("singular", res, iters) from None
            # dx_k = beta_k + Pi_k dx_0 through the continuity rows dx_{k+1} = (-e_k + E a_k) + M_k dx_k
            # both recursions in one product per interval: W_k = [[Pi_k, beta_k], [0, 1]],
            # W_{k+1} = [[M_k, -e_k + E a_k], [0, 1]] W_k
            # all K prefix products at once (doubling: log2 K batched products instead of K - 1 single ones)
            W = np.zeros((K, nx + 1, nx + 1))
            W[0] = np.eye(nx + 1)
            W[1:, :nx, :nx] = M[:-1]
            W[1:, :nx, nx] = Ea[:-1] - e
            W[1:, nx, nx] = 1.0
            step = 1
            while step < K:
                W[step:] = W[step:] @ W[:-step]  # (the right side is evaluated before the assignment)
                step *= 2
            Pi, beta = W[:, :nx, :nx], W[:, :nx, nx]
            be = Ea[-1] + M[-1] @ beta[-1]  # d x_end(K-1) = be + Pe dx_0
            Pe = M[-1] @ Pi[-1]  # the product of the interval maps: the monodromy at this iterate
            # closure: periodic rows dx_0 - dx_end = -(x_0 - x_end); anchor rows dx_0 = anchor - x_0
            L = np.where(per[:, None], np.eye(nx) - Pe, np.eye(nx))
            r = np.where(per, be - close, anchor_values - xs[:, 0])
            try:
                dx0 = np.linalg.solve(L, r)
            except np.linalg.LinAlgError:
                raise NewtonFailure("singular", res, iters) from None
            dx = beta + Pi @ dx0  # (K, nx)
            ds = (a + np.einsum("kij,kj->ki", S, dx))[:, self.iperm]  # back to the stage order
            xs += dx.T
            Xst += ds[:, :d * nx].reshape(K, d, nx).reshape(K * d, nx).T
            Zst += ds[:, d * nx:].reshape(K, d, nz).reshape(K * d, nz).T
            if project is not None and iters == 0:
                Zst = np.array(project(Xst, u), dtype=float).reshape(nz, K * d)
            iters += 1
            last = (res, Pe)
            history.append(res)
            # Newton converges quadratically, r_next ~ c r^2 (c from the last two residuals): check the next
            # point by its residuals alone when that predicts convergence (the Jacobians follow if not)
            c = history[-1] / history[-2] ** 2 if len(history) >= 2 and history[-2] > 0 else 1.0 / max(res, tol)
            jac = not (PREDICT_SAFETY * c * res * res <= tol)


def _quadrature_states(dae) -> list[int]:
    """States that enter no equation but their own ode rows (e.g. phi and Q): the largest such set.

    Found from the sparsity of the Jacobian of (ode, alg) in (x, z): a state stays
    in the set while only ode rows of states in the set depend on it.
    """
    J = ca.jacobian(ca.vertcat(dae.ode, dae.alg), ca.vertcat(dae.x, dae.z)).sparsity()
    nx = dae.x.numel()
    dep = np.zeros((J.size1(), J.size2()), dtype=bool)
    rows, cols = J.get_triplet()
    dep[rows, cols] = True
    quad = set(range(nx))
    while True:
        outside = [r for r in range(J.size1()) if r >= nx or r not in quad]  # alg rows and other states' rows
        keep = {i for i in quad if not dep[outside, i].any()}
        if keep == quad:
            return sorted(quad)
        quad = keep


class _Monodromy:
    """The product of the interval maps at the solution, formed when first asked for (:meth:`__call__`).

    From the local Jacobians there (``args``), given (``value``: the maps of the last Newton step,
    taken at residual <= :data:`MONODROMY_RESIDUAL`), or evaluated at ``point`` when asked for.
    """

    def __init__(self, solver: CondensedNewton, R=None, e=None, A=None, *, value=None, point=None) -> None:
        self._args = None if A is None else (R, e, A)
        self._solver, self._value, self._point = solver, value, point

    def __call__(self) -> np.ndarray:
        if self._value is None:
            if self._args is None:  # the Jacobians at the solution
                r = self._solver._evaluate(*self._point, True)
                self._args = (r[1], r[2], r[5])
            M = self._solver._condense(*self._args)[2]
            P = np.eye(self._solver.nx)
            for k in range(self._solver.K):
                P = M[k] @ P
            self._value, self._args, self._point = P, None, None
        return self._value


def _buffers(fn: ca.Function):
    """``(buffer, eval, args, res)`` for evaluating ``fn`` on numpy arrays (no DM conversion), or None."""
    if not hasattr(fn, "buffer"):
        return None
    fb, ev = fn.buffer()
    args = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]  # (p repeated n times)
    res = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
    for i, a in enumerate(args):
        fb.set_arg(i, memoryview(a))
    for i, r in enumerate(res):
        fb.set_res(i, memoryview(r))
    return fb, ev, args, res
