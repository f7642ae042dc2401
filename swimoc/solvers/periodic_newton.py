"""Newton's method for the periodic Radau collocation equations, condensed interval by interval (numpy).

The equations are those of :func:`swimoc.solvers.orbit_collocation._build`: on
each of K intervals the collocation residuals at the d stages (``h f(X_j, Z_j,
u_j) - sum_r C[r, j] X_r`` and ``g(X_j, Z_j, u_j)``), continuity
``x_{k+1} = x_end(k)``, periodicity of the periodic states and the anchors
``x_0[i] = anchor_i`` of the drift states.  One Newton step linearises them
and eliminates the stage unknowns of every interval (all K at once, batched):

    ds_k = a_k + S_k dx_k,            dx_{k+1} = b_k + M_k dx_k,

so the whole step reduces to one ``nx x nx`` system for ``dx_0`` (the
periodicity and anchor rows, with the product of the interval maps
``M_{K-1} ... M_0``), followed by the forward recursion.  The cost per step is
linear in K; the stage function and its Jacobians are one mapped CasADi call
(built once per (model class, drive, modes, K, d): the parameters are symbols).

What keeps a step cheap (issue #11):

* the stage elimination uses the structure of the local Jacobian instead of
  one dense solve of all ``d (nx + nz)`` stage unknowns:

  - the algebraic unknowns of each stage enter only their own stage's rows,
    and their block ``dg/dz`` is inverted symbolically in the stage function
    (``nz x nz``), so they are eliminated stage by stage (a Schur complement
    formed with batched small products);
  - the quadrature states (phi and Q: nothing but their own rates depends on
    them, :func:`~swimoc.solvers.newton_stage.quadrature_states`) follow from the core by forward
    substitution: their own block is ``-C^T`` (a constant matrix, inverted
    once) plus ``h df_q/dx_q``, which is nilpotent when the quadrature states
    depend on each other without cycles (Q on phi), so a fixed number of
    substitution sweeps is exact;

  what remains per interval is one dense solve of the ``d n_core`` core stage
  unknowns (24 instead of 42 for the internal swimmer with 8 modes).  Block
  elimination gives the Newton step of the whole local system exactly (up to
  round-off): the iterates are those of the dense stage solve
  (``tests/test_solvers_newton.py`` compares them);
* the constant inputs of the stage function (drive inputs, parameters) are
  loaded into CasADi's buffers once per solve, the states are kept point-major
  in the order [core; quadrature] so that no transposes are needed;
* when the quadratic convergence of the last two residuals predicts that the
  new point meets the tolerance, it is checked by its residuals alone (about
  half the instructions); the Jacobians follow only if the check fails.  A
  solve whose monodromy is not wanted (the coarse level of the error
  estimate) checks by residuals alone more eagerly: it has no use for the
  Jacobians at the solution;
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

import numpy as np

from swimoc.solvers.newton_stage import buffers, stage_functions

__all__ = ["CondensedNewton", "NewtonFailure", "MONODROMY_RESIDUAL"]

#: The Floquet monodromy may come from the interval maps of the last Newton step when that step started
#: from a residual at most this (they differ from the maps at the solution by about that relative at most;
#: 4e-10 or less for the benchmark gaits of benchmarks/run.py).
MONODROMY_RESIDUAL = 1e-7
#: Safety factor on the quadratic prediction of the next residual (residual-only convergence check).
PREDICT_SAFETY = 100.0
#: The same factor for a solve that needs no monodromy: a failed residual-only check then costs one
#: residual evaluation, a check with Jacobians about two, so the check by residuals is tried even when
#: the prediction misses the tolerance by up to 1/this (the early residuals overestimate the constant).
PREDICT_SAFETY_WITHOUT_MONODROMY = 1e-3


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

    Internally the states are ordered [core; quadrature] (:attr:`order`, the
    DAE's indices) and stored point-major: stage unknowns ``X (K d, nx)``,
    ``Z (K d, nz)``, interval starts ``xs (K, nx)``.
    """

    def __init__(self, dae, psym, scheme, K: int) -> None:
        nx, nz = self.nx, self.nz = dae.nx, dae.nz
        self.nu = dae.nu
        self.d, self.K, self.h = scheme.degree, int(K), 1.0 / int(K)
        d, P = self.d, self.K * scheme.degree
        self.C, self.D = np.array(scheme.C, dtype=float), np.array(scheme.D, dtype=float)
        sf = stage_functions(dae, psym)
        self.quad, self.order, self.inv, self.ncx, self.nq = sf.quad, sf.order, sf.inv, sf.ncx, sf.nq
        ncx, nq = self.ncx, self.nq
        self.periodic = np.array(dae.periodic, dtype=bool)[self.order]
        self._jac_shapes, self._sweeps, self._pfun = sf.jac_shapes, sf.sweeps, sf.pfun
        self.compiled = sf.compiled
        self.stage = sf.jac.map(P)
        # the residuals alone (about a third of the instructions): the convergence check after a step
        self.stage_res = sf.res.map(P)
        self._pkey = None
        self._lock = threading.RLock()
        self._buffers = {"jac": buffers(self.stage), "res": buffers(self.stage_res)}
        self._loaded = None  # the constant inputs (u, parameters) currently in the buffers
        Cs = self.C[1:, 1:]
        # core stage system of one interval: -C[r, j] I in the rows of stage j, columns of stage r, plus
        # h dF_j on the diagonal blocks, as (d, ncx, d, ncx)
        self._A0 = -np.kron(Cs.T, np.eye(ncx)).reshape(d, ncx, d, ncx)
        # right-hand sides of the interval-start unknowns: -dR/dx_k = C[0, j] I in the rows of stage j
        self._Bc = np.kron(self.C[0, 1:, None], np.eye(ncx))  # (d ncx, ncx)
        self._Bq = np.broadcast_to(self.C[0, 1:, None, None] * np.eye(nq), (self.K, d, nq, nq))
        self._G = np.linalg.inv(-Cs.T)  # the quadrature block without its Jacobian, inverted
        # Radau: the last collocation point is the interval end, x_end = X_d (D = e_d up to round-off)
        self._last_stage = float(scheme.tau[-1]) == 1.0

    # ------------------------------------------------------------------ pieces
    def _parametric(self, pvals) -> np.ndarray:
        """The parameter-only subexpressions of the stage function at ``pvals`` (cached for the last values)."""
        p = np.asarray(pvals, dtype=float).ravel()
        key = p.tobytes()
        hit = self._pkey
        if hit is None or hit[0] != key:
            hit = self._pkey = (key, np.asarray(self._pfun(p), dtype=float).ravel())
        return hit[1]

    def _load(self, u, pvals) -> None:
        """Put the drive inputs ``u (nu, K d)`` and the parameters into the stage functions' inputs.

        Call with :attr:`_lock` held (until the last evaluation that uses them).
        """
        u = np.asarray(u, dtype=float)
        const = [u.T.ravel()] + ([] if pvals is None else [np.asarray(pvals, dtype=float).ravel()])
        if self._pfun is not None:
            const.append(self._parametric(pvals))
        self._loaded = const
        for entry in self._buffers.values():
            if entry is None:
                continue
            for b, a in zip(entry[2][2:], const):
                if a.size == b.size:
                    b[:] = a
                else:  # parameters: one copy per point
                    b.reshape(-1, a.size)[:] = a

    def _stage(self, X, Z, which: str) -> list:
        """The stage outputs at ``X (K d, nx), Z (K d, nz)`` (internal order) as flat arrays.

        Call with :attr:`_lock` held, after :meth:`_load`: the arrays are the buffers themselves,
        valid until the next evaluation.
        """
        entry = self._buffers[which]
        if entry is None:  # no buffer interface: the ordinary call
            fn = self.stage if which == "jac" else self.stage_res
            P = self.K * self.d
            const = [self._loaded[0].reshape(P, self.nu).T] + \
                [np.tile(a[:, None], (1, P)) for a in self._loaded[1:]]
            out = fn(X.T, Z.T, *const)
            return [np.asarray(v.nonzeros(), dtype=float) for v in (out if isinstance(out, (list, tuple)) else [out])]
        fb, ev, bufs, res = entry
        bufs[0][:] = X.ravel()
        bufs[1][:] = Z.ravel()
        ev()
        if fb.ret() != 0:
            raise NewtonFailure("evaluation_failed", float("nan"), 0)
        return res

    def _evaluate(self, xs, X, Z, anchor, jac: bool = True):
        """Residuals and (with ``jac``, else None) the local Jacobian blocks at (xs, X, Z), internal order.

        Returns ``res, Rf (K, d, nx), Rg (K d, nz), e (K-1, nx), close (nx,), J``; call with
        :attr:`_lock` held, after :meth:`_load`.
        """
        K, d, nx, nz, h = self.K, self.d, self.nx, self.nz, self.h
        P = K * d
        out = self._stage(X, Z, "jac" if jac else "res")
        Xk = X.reshape(K, d, nx)
        Rf = out[0].reshape(K, d, nx) * h
        Rf -= self.C[0, 1:, None] * xs[:, None, :]
        Rf -= np.matmul(self.C[1:, 1:].T, Xk)
        Rg = out[1].reshape(P, nz)
        # (views of the buffers, valid until the next evaluation: copied where kept longer)
        J = [o.reshape((P,) + sh) for o, sh in zip(out[2:], self._jac_shapes)] if jac else None
        x_end = self._end(xs, Xk)  # (K, nx)
        e = xs[1:] - x_end[:-1]  # continuity residuals xs[k+1] - x_end(k)
        close = xs[0] - x_end[-1]
        closure = np.where(self.periodic, close, xs[0] - anchor)
        res = max(float(np.abs(Rf).max()), float(np.abs(Rg).max()) if Rg.size else 0.0,
                  float(np.abs(e).max()) if e.size else 0.0, float(np.abs(closure).max()))
        return res, Rf, Rg, e, close, J

    def _condense(self, Rf, Rg, J):
        """The stage elimination of every interval: ``dX, dZ`` and the interval maps ``M_k``, ``E a_k``.

        ``dX (K, d, nx, 1 + nx)``: the stage states' Newton step, column 0 its affine part, columns
        ``1 + i`` its sensitivity to the interval start's state i (internal order); ``dZ (K, d, nz,
        1 + ncx)`` the same for the algebraic unknowns (which depend on the core starts only).
        """
        K, d, nx, nz, ncx, nq, h = self.K, self.d, self.nx, self.nz, self.ncx, self.nq, self.h
        P = K * d
        Fcc, Fqx, Fz, Gx, Gzi = J
        # algebraic unknowns of each stage: dZ = -(y + Y dXc) with Y = (dg/dz)^-1 dg/dxc, y = (dg/dz)^-1 g
        Y = Gzi @ Gx  # (P, nz, ncx)
        y = np.matmul(Gzi, Rg[:, :, None])[:, :, 0]  # (P, nz)
        Rh = Rf.reshape(P, nx) - h * np.matmul(Fz, y[:, :, None])[:, :, 0]  # rates' residual, z eliminated
        FzY = Fz @ Y  # (P, nx, ncx)
        # core: one dense system per interval, the Schur complement h (Fcc - Fz_c Y) on the diagonal blocks
        A = np.empty((K, d, ncx, d, ncx))
        A[:] = self._A0
        Jh = (Fcc - FzY[:, :ncx]).reshape(K, d, ncx, ncx)
        Jh *= h
        for j in range(d):
            A[:, j, :, j, :] += Jh[:, j]
        rhs = np.empty((K, d * ncx, 1 + ncx))
        rhs[:, :, 0] = -Rh[:, :ncx].reshape(K, d * ncx)
        rhs[:, :, 1:] = self._Bc
        sc = np.linalg.solve(A.reshape(K, d * ncx, d * ncx), rhs).reshape(P, ncx, 1 + ncx)
        dZ = -(Y @ sc)
        dZ[:, :, 0] -= y
        dX = np.zeros((K, d, nx, 1 + nx))
        dX[:, :, :ncx, :1 + ncx] = sc.reshape(K, d, ncx, 1 + ncx)
        if nq:  # quadrature states, forced by the core: (h Nq - C^T) dXq = rq
            Jqc = Fqx[:, :, :ncx] - FzY[:, ncx:]  # (P, nq, ncx)
            N = Fqx[:, :, ncx:]  # (P, nq, nq)
            rq = np.empty((P, nq, 1 + nx))
            rq[:, :, :1 + ncx] = -h * (Jqc @ sc)
            rq[:, :, 0] -= Rh[:, ncx:]
            rq = rq.reshape(K, d, nq, 1 + nx)
            rq[..., 1 + ncx:] = self._Bq
            dX[:, :, ncx:] = self._quadrature_solve(rq, N)
        if self._last_stage:
            M, Ea = dX[:, d - 1, :, 1:], dX[:, d - 1, :, 0]
        else:
            M = self.D[0] * np.eye(nx) + np.einsum("j,kjac->kac", self.D[1:], dX[..., 1:])  # (K, nx, nx)
            Ea = np.einsum("j,kja->ka", self.D[1:], dX[..., 0])  # (K, nx)
        return dX, dZ.reshape(K, d, nz, 1 + ncx), M, Ea

    def _end(self, xs, Xk):
        """The interval ends ``D_0 x_k + sum_r D_r X_kr`` (K, nx) from starts ``xs (K, nx)`` and stages ``Xk (K, d, nx)``."""
        if self._last_stage:
            return Xk[:, -1]
        return self.D[0] * xs + np.einsum("r,krn->kn", self.D[1:], Xk)

    def _quadrature_solve(self, rq, N):
        """Solve ``(h N_j - sum_r C[r, j]) v_r = rq_j`` on every interval: ``rq (K, d, nq, m)``, ``N (K d, nq, nq)``."""
        K, d, nq, h = self.K, self.d, self.nq, self.h
        m = rq.shape[-1]
        G = self._G
        if self._sweeps is not None:  # h N nilpotent: v = G (rq - h N v) is exact after `sweeps` passes
            v = np.matmul(G, rq.reshape(K, d, nq * m)).reshape(K, d, nq, m)
            for _ in range(self._sweeps - 1):
                w = rq - h * np.matmul(N, v.reshape(K * d, nq, m)).reshape(K, d, nq, m)
                v = np.matmul(G, w.reshape(K, d, nq * m)).reshape(K, d, nq, m)
            return v
        Aq = np.zeros((K, d, nq, d, nq))  # a quadrature state depends on itself: the dense block
        Aq[:] = -self.C[1:, 1:].T[:, None, :, None] * np.eye(nq)[None, :, None, :]
        Nk = N.reshape(K, d, nq, nq)
        for j in range(d):
            Aq[:, j, :, j, :] += h * Nk[:, j]
        v = np.linalg.solve(Aq.reshape(K, d * nq, d * nq), rq.reshape(K, d * nq, m))
        return v.reshape(K, d, nq, m)

    # ------------------------------------------------------------------ solve
    def solve(self, xs, Xst, Zst, u, pvals, anchor_values, tol: float, max_iter: int, project=None,
              monodromy: bool = True):
        """Newton from (xs, Xst, Zst) until the max residual is at most ``tol``.

        Parameters
        ----------
        xs, Xst, Zst : arrays (nx, K), (nx, K d), (nz, K d)
            Start (not modified), the DAE's state order.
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
        monodromy : bool
            Whether the monodromy at the solution is wanted (False: ``monodromy`` is None and the
            final check is by residuals alone whenever plausible).

        Returns
        -------
        dict
            ``xs, Xst, Zst, res, iters`` and ``monodromy``: a callable returning the product of the
            interval maps at the solution (computed on the first call), or None.

        Raises
        ------
        NewtonFailure
        """
        K, d, nx, nz, ncx = self.K, self.d, self.nx, self.nz, self.ncx
        P = K * d
        o = self.order
        xs = np.array(np.asarray(xs, dtype=float).T[:, o])  # (K, nx), internal order
        X = np.array(np.asarray(Xst, dtype=float).T[:, o])  # (P, nx)
        Z = np.array(np.asarray(Zst, dtype=float).T)  # (P, nz)
        anchor = np.asarray(anchor_values, dtype=float)[o]
        per = self.periodic
        eye = np.eye(nx)
        safety = PREDICT_SAFETY if monodromy else PREDICT_SAFETY_WITHOUT_MONODROMY
        iters = 0
        jac, history, last = True, [], None
        with self._lock:
            self._load(u, pvals)
            while True:
                res, Rf, Rg, e, close, J = self._evaluate(xs, X, Z, anchor, jac)
                if not np.isfinite(res):
                    raise NewtonFailure("nonfinite", res, iters)
                if res <= tol:
                    mono = None
                    if not monodromy:
                        pass
                    elif J is not None:
                        mono = _Monodromy(self, args=(Rf, Rg.copy(), [a.copy() for a in J]))
                    elif last is not None and last[0] <= MONODROMY_RESIDUAL:
                        mono = _Monodromy(self, value=last[1])  # the maps of the last step, at residual last[0]
                    else:  # the Jacobians at the solution, when asked for
                        mono = _Monodromy(self, point=(xs.copy(), X.copy(), Z.copy(), u, pvals, anchor))
                    inv = self.inv
                    return {"xs": xs[:, inv].T.copy(), "Xst": X[:, inv].T.copy(), "Zst": Z.T.copy(), "res": res,
                            "iters": iters, "monodromy": mono}
                if J is None:  # the residual-only check failed: the Jacobians at this point
                    res, Rf, Rg, e, close, J = self._evaluate(xs, X, Z, anchor, True)
                if iters >= max_iter:
                    raise NewtonFailure("max_iteration_reached", res, iters)
                try:
                    dX, dZ, M, Ea = self._condense(Rf, Rg, J)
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
                L = np.where(per[:, None], eye - Pe, eye)
                r = np.where(per, be - close, anchor - xs[0])
                try:
                    dx0 = np.linalg.solve(L, r)
                except np.linalg.LinAlgError:
                    raise NewtonFailure("singular", res, iters) from None
                dx1 = np.empty((K, 1 + nx))  # (1, dx_k): the stage steps a_k + S_k dx_k in one product
                dx1[:, 0] = 1.0
                dx1[:, 1:] = beta + Pi @ dx0
                xs += dx1[:, 1:]
                X += np.matmul(dX, dx1[:, None, :, None]).reshape(P, nx)
                Z += np.matmul(dZ, dx1[:, None, :1 + ncx, None]).reshape(P, nz)
                if project is not None and iters == 0:
                    Z = np.array(np.asarray(project(X[:, self.inv].T, u), dtype=float).reshape(nz, P).T)
                iters += 1
                last = (res, Pe)
                history.append(res)
                # Newton converges quadratically, r_next ~ c r^2 (c from the last two residuals): check the
                # next point by its residuals alone when that predicts convergence (the Jacobians follow if not)
                c = history[-1] / history[-2] ** 2 if len(history) >= 2 and history[-2] > 0 else 1.0 / max(res, tol)
                jac = not (safety * c * res * res <= tol)


class _Monodromy:
    """The product of the interval maps at the solution, formed when first asked for (:meth:`__call__`).

    From the local Jacobians there (``args``), given (``value``: the maps of the last Newton step,
    taken at residual <= :data:`MONODROMY_RESIDUAL`), or evaluated at ``point`` when asked for.
    Returned in the DAE's state order.
    """

    def __init__(self, solver: CondensedNewton, *, args=None, value=None, point=None) -> None:
        self._solver, self._args, self._value, self._point = solver, args, value, point

    def __call__(self) -> np.ndarray:
        if self._value is None:
            s = self._solver
            if self._args is None:  # the Jacobians at the solution
                xs, X, Z, u, pvals, anchor = self._point
                with s._lock:  # (the Jacobians are views of the buffers: condensed under the lock)
                    s._load(u, pvals)
                    r = s._evaluate(xs, X, Z, anchor, True)
                    M = s._condense(r[1], r[2], r[5])[2]
            else:
                M = s._condense(*self._args)[2]
            P = np.eye(s.nx)
            for k in range(s.K):
                P = M[k] @ P
            self._value = P
        self._args = self._point = None
        inv = self._solver.inv
        return self._value[np.ix_(inv, inv)]
