"""An NLP assembled from mapped row blocks, with its derivatives assembled from the blocks' own.

A transcription's rows come in a few *blocks*: the same small SX function of
a few unknowns, repeated over many columns (the collocation intervals), and a
block touched once (the cycle's ends, with the objective).  Differentiating the
whole NLP as one SX graph costs (number of colours) x (graph size): most of a
phase NLP's construction.  Here every block is differentiated once, on its
own unknowns, and the NLP's constraint Jacobian and the Hessian of its
Lagrangian are gathered from the mapped block derivatives by fixed index maps
(a permutation for the Jacobian, a sparse summation for the Hessian, whose
entries overlap where blocks share unknowns).  The NLP, its values and its
derivatives are exactly those of the one-graph build, up to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["Kernel", "Block", "assemble"]


class Kernel:
    """Rows ``r(v, c, p)`` and an objective term ``f(v, c, p)`` of one column, with their derivatives.

    Built once and shared by every NLP whose blocks have the same rows (the phase NLPs of one search share
    their interval kernel across phase counts and meshes: only the index maps differ).

    Parameters
    ----------
    v, c, p : casadi.SX
        Symbols: the column's unknowns, its constants and the NLP's parameters (shared by every column).
    rows : casadi.SX
    f : casadi.SX or None
    """

    def __init__(self, v: ca.SX, c: ca.SX, p: ca.SX, rows: ca.SX, f: ca.SX | None = None) -> None:
        self.nv, self.nr, self.nc, self.np = int(v.numel()), int(rows.numel()), int(c.numel()), int(p.numel())
        self.has_f = f is not None
        fb = f if f is not None else ca.SX(0)
        self.values = ca.Function("block", [v, c, p], [rows, fb])
        J = ca.jacobian(rows, v)
        rl, cl = J.sparsity().get_triplet()
        self.jac_rows, self.jac_cols = np.asarray(rl, dtype=np.int64), np.asarray(cl, dtype=np.int64)
        self.jac = ca.Function("block_jac", [v, c, p], [ca.vertcat(*J.nonzeros())]) if J.nnz() else None
        lr, lf = ca.SX.sym("lam_r", self.nr), ca.SX.sym("lam_f")
        Hl = ca.triu(ca.hessian(lf * fb + ca.dot(lr, rows), v)[0])
        hr, hc = Hl.sparsity().get_triplet()
        self.hess_rows, self.hess_cols = np.asarray(hr, dtype=np.int64), np.asarray(hc, dtype=np.int64)
        self.hess = ca.Function("block_hess", [v, c, p, lf, lr], [ca.vertcat(*Hl.nonzeros())]) if Hl.nnz() else None


@dataclass(frozen=True, eq=False)
class Block:
    """A :class:`Kernel` repeated over ``n`` columns of the NLP.

    Attributes
    ----------
    kernel : Kernel
    index : (kernel.nv, n) int array
        Positions of every column's unknowns in the NLP's primal vector (distinct within a column).
    consts : (kernel.nc, n) array
        Every column's constants.
    """

    kernel: Kernel
    index: np.ndarray
    consts: np.ndarray

    @property
    def n(self) -> int:
        """Number of columns."""
        return int(self.index.shape[1])


def _mapped(fn: ca.Function, n: int, shared: list[bool]):
    return fn if n == 1 else fn.map(n, shared, [False] * fn.n_out())


def assemble(blocks: list[Block], n_w: int, n_p: int) -> tuple[dict, dict]:
    """The NLP ``{'x', 'p', 'f', 'g'}`` (MX) of the stacked blocks, and the ``nlpsol`` options ``jac_g``
    and ``hess_lag`` that evaluate its derivatives from the blocks' (see module docs)."""
    w, par = ca.MX.sym("w", n_w), ca.MX.sym("par", n_p)
    lam_f = ca.MX.sym("lam_f")
    g_parts, f = [], ca.MX(0)
    j_nz, j_rows, j_cols = [], [], []
    h_nz, h_rows, h_cols = [], [], []
    row0 = 0
    n_g = sum(b.kernel.nr * b.n for b in blocks)
    lam_g = ca.MX.sym("lam_g", n_g)  # the multipliers of every row, sliced per block below
    for b in blocks:
        k, n = b.kernel, b.n
        idx = np.asarray(b.index, dtype=np.int64)
        nv, nr = k.nv, k.nr
        if k.np != n_p:
            raise ValueError(f"a block takes {k.np} parameters, the NLP has {n_p}")
        if idx.shape != (nv, n) or any(np.unique(idx[:, j]).size != nv for j in range(n)):
            raise ValueError("a block's index must be (len(v), n) with distinct entries per column")
        V = ca.reshape(w[idx.ravel(order="F").tolist()], nv, n)
        C = ca.DM(np.asarray(b.consts, dtype=float).reshape(k.nc, n))
        shared = [False, False, True]
        cols = np.arange(n)
        R, Fb = _mapped(k.values, n, shared)(V, C, par)
        g_parts.append(ca.vec(R))
        if k.has_f:
            f = f + ca.sum2(Fb)
        if k.jac is not None:  # constraint Jacobian: the kernel's nonzeros (column-major), column by column
            j_nz.append(ca.vec(_mapped(k.jac, n, shared)(V, C, par)))
            j_rows.append((row0 + cols[:, None] * nr + k.jac_rows[None, :]).ravel())
            j_cols.append(idx[k.jac_cols[None, :], cols[:, None]].ravel())
        if k.hess is not None:  # the block's part of the Lagrangian Hessian (upper triangle, kernel numbering)
            LR = ca.reshape(lam_g[row0:row0 + nr * n], nr, n)
            HN = k.hess if n == 1 else k.hess.map(n, [False, False, True, True, False], [False])
            h_nz.append(ca.vec(HN(V, C, par, lam_f, LR)))
            gi = idx[k.hess_rows[None, :], cols[:, None]].ravel()
            gj = idx[k.hess_cols[None, :], cols[:, None]].ravel()
            h_rows.append(np.minimum(gi, gj))
            h_cols.append(np.maximum(gi, gj))
        row0 += nr * n
    g = ca.vertcat(*g_parts)
    # Jacobian: every entry is one block derivative (rows are distinct): a permutation into column-major
    r_all = np.concatenate(j_rows) if j_rows else np.zeros(0, np.int64)
    c_all = np.concatenate(j_cols) if j_cols else np.zeros(0, np.int64)
    spJ, first = ca.Sparsity.triplet(n_g, n_w, r_all.tolist(), c_all.tolist(), False)
    if spJ.nnz() != r_all.size:
        raise ValueError("two blocks differentiate the same row")
    jnz = ca.vertcat(*j_nz)
    jac = ca.MX(spJ, jnz[list(first)])
    jac_g = ca.Function("jac_g", [w, par], [g, jac], ["x", "p"], ["g", "jac_g_x"])
    # Hessian: entries of different blocks on shared unknowns add up (a sparse 0/1 summation matrix)
    hr_all, hc_all = np.concatenate(h_rows), np.concatenate(h_cols)
    spH, where = ca.Sparsity.triplet(n_w, n_w, hr_all.tolist(), hc_all.tolist(), True)
    S = ca.DM(ca.Sparsity.triplet(spH.nnz(), hr_all.size, list(where), np.arange(hr_all.size).tolist()), 1.0)
    hess = ca.MX(spH, ca.mtimes(S, ca.vertcat(*h_nz)))
    hess_lag = ca.Function("hess_lag", [w, par, lam_f, lam_g], [hess],
                           ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    return {"x": w, "p": par, "f": f, "g": g}, {"jac_g": jac_g, "hess_lag": hess_lag}
