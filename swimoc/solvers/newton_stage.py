"""The stage functions of the condensed Newton (:mod:`swimoc.solvers.periodic_newton`) and their structure.

One pair of CasADi functions per DAE, shared by every number of intervals:
the rates and algebraic residuals at a stage point, and the same with the
Jacobian blocks the structured stage elimination needs.  The states are
ordered [core; quadrature] (:func:`quadrature_states`); the quadrature block's
dependency structure decides how it is solved (:func:`nilpotency_index`).
With symbolic parameters the functions are built once per (model class, drive,
modes) and compiled to C when possible (:mod:`swimoc.solvers.jit`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["StageFunctions", "stage_functions", "quadrature_states", "nilpotency_index", "buffers"]


class StageFunctions:
    """The per-point stage functions of one DAE (shared by every K): residuals, and residuals with Jacobians.

    Inputs ``x`` (in the order [core; quadrature]), ``z``, ``u`` [, parameters, their
    subexpressions]; outputs the rates and algebraic residuals, then the Jacobian
    blocks (transposed: CasADi's column-major buffers read row-major).  With
    symbolic parameters (one build per model class, drive and modes) the
    functions are compiled to C when possible (:mod:`swimoc.solvers.jit`).
    """

    def __init__(self, dae, psym) -> None:
        nx, nz = dae.nx, dae.nz
        self.quad = quadrature_states(dae)
        core = [i for i in range(nx) if i not in set(self.quad)]
        self.order = np.array(core + self.quad, dtype=int)  # internal position -> DAE index
        self.inv = np.argsort(self.order)  # DAE index -> internal position
        ncx, nq = self.ncx, self.nq = len(core), len(self.quad)
        x = ca.vertcat(*[dae.x[int(i)] for i in self.order])
        f = ca.vertcat(*[dae.ode[int(i)] for i in self.order])
        xc, fc, xq, fq = x[:ncx], f[:ncx], x[ncx:], f[ncx:]
        ins = [x, dae.z, dae.u] + ([] if psym is None else [psym])
        outs = [ca.densify(f), ca.densify(dae.alg),
                ca.densify(ca.jacobian(fc, xc)).T,  # core rates / core states
                ca.densify(ca.jacobian(fq, x)).T,  # quadrature rates / all states
                ca.densify(ca.jacobian(f, dae.z)).T,  # rates / algebraic unknowns
                ca.densify(ca.jacobian(dae.alg, xc)).T,  # algebraic rows / core states
                # (dg/dz)^-1, symbolic (nz x nz; the algebraic balances are affine in z, as AlgebraicSolution)
                ca.densify(ca.inv(ca.densify(ca.jacobian(dae.alg, dae.z))) if nz else ca.SX(0, 0)).T]
        self.jac_shapes = [(ncx, ncx), (nq, nx), (nx, nz), (nz, ncx), (nz, nz)]
        # structure of the quadrature block: forward substitution in `sweeps` passes when acyclic
        self.sweeps = nilpotency_index(ca.jacobian(fq, xq).sparsity(), nq)
        self.pfun = None
        if psym is not None:  # subexpressions of the parameters alone: once per solve, not at every stage point
            flat, syms, pexpr = ca.extract_parametric(ca.vertcat(*[ca.vec(o) for o in outs]), psym)
            if len(syms):
                self.pfun = ca.Function("stage_params", [psym], [ca.vertcat(*pexpr)])
                ins = ins + [ca.vertcat(*syms)]
                sizes = np.cumsum([0] + [o.numel() for o in outs])
                outs = [ca.densify(ca.reshape(flat[int(a):int(b)], o.size1(), o.size2()))
                        for a, b, o in zip(sizes[:-1], sizes[1:], outs)]
        self.jac = ca.Function("stage_jac", ins, outs)
        self.res = ca.Function("stage_res", ins, outs[:2])
        self.compiled = False
        if psym is not None:  # built once per process: worth compiling
            from swimoc.solvers.jit import compiled

            fns = compiled([self.jac, self.res], "swimoc_newton_stage")
            if fns is not None:
                self.jac, self.res = fns
                self.compiled = True


def stage_functions(dae, psym) -> StageFunctions:
    """The :class:`StageFunctions` of ``dae`` with parameter symbols ``psym`` (cached on the DAE)."""
    cache = dae.__dict__.setdefault("_fcache", {})
    hit = cache.get("newton_stage")
    if hit is None or hit[0] is not psym:
        hit = cache["newton_stage"] = (psym, StageFunctions(dae, psym))
    return hit[1]


def nilpotency_index(sp: ca.Sparsity, n: int) -> int | None:
    """Passes of forward substitution that solve a system with this dependency pattern exactly.

    ``sp`` is the pattern of ``d rate_i / d x_j`` among the quadrature states: with no cycle
    (e.g. Q depends on phi, phi on neither) the longest dependency chain plus one; None if some
    state depends on itself through a cycle (then the block is solved densely).
    """
    if n == 0:
        return 0
    dep = np.zeros((n, n), dtype=bool)
    rows, cols = sp.get_triplet()
    dep[np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)] = True
    level = np.zeros(n, dtype=int)
    for _ in range(n + 1):
        new = np.array([1 + level[dep[i]].max() if dep[i].any() else 0 for i in range(n)])
        if np.array_equal(new, level):
            return int(level.max()) + 1
        level = new
    return None  # levels keep growing: a cycle


def quadrature_states(dae) -> list[int]:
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


def buffers(fn: ca.Function):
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
