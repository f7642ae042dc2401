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

__all__ = ["Block", "assemble"]


@dataclass(frozen=True, eq=False)
class Block:
    """Rows ``r(v, c, p)`` (and an objective term ``f(v, c, p)``) repeated over ``n`` columns.

    Attributes
    ----------
    v, c, p : casadi.SX
        Symbols: the block's unknowns (a column of ``index``), per-column constants (a column of
        ``consts``) and the NLP's parameters (shared by every column).
    rows, f : casadi.SX
        The block's rows and objective term (``f`` may be ``None``).
    index : (len(v), n) int array
        Positions of every column's unknowns in the NLP's primal vector.
    consts : (len(c), n) array
    """

    v: ca.SX
    c: ca.SX
    p: ca.SX
    rows: ca.SX
    f: ca.SX | None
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
    # the Lagrange multipliers of every row, sliced per block below
    n_g = sum(int(b.rows.numel()) * b.n for b in blocks)
    lam_g = ca.MX.sym("lam_g", n_g)
    for b in blocks:
        idx = np.asarray(b.index, dtype=np.int64)
        nv, nr, n = int(b.v.numel()), int(b.rows.numel()), b.n
        if idx.shape != (nv, n) or any(np.unique(idx[:, j]).size != nv for j in range(n)):
            raise ValueError("a block's index must be (len(v), n) with distinct entries per column")
        V = ca.reshape(w[[int(i) for i in idx.ravel(order="F")]], nv, n)
        C = ca.DM(np.asarray(b.consts, dtype=float).reshape(int(b.c.numel()), n))
        fb = b.f if b.f is not None else ca.SX(0)
        shared = [False, False, True]
        # values
        F = ca.Function("block", [b.v, b.c, b.p], [b.rows, fb])
        R, Fb = _mapped(F, n, shared)(V, C, par)
        g_parts.append(ca.vec(R))
        if b.f is not None:
            f = f + ca.sum2(Fb)
        # constraint Jacobian: local nonzeros (column-major) per column
        J = ca.jacobian(b.rows, b.v)
        rl, cl = J.sparsity().get_triplet()
        rl, cl = np.asarray(rl, dtype=np.int64), np.asarray(cl, dtype=np.int64)
        if J.nnz():
            FJ = ca.Function("block_jac", [b.v, b.c, b.p], [ca.vertcat(*J.nonzeros())])
            j_nz.append(ca.vec(_mapped(FJ, n, shared)(V, C, par)))
            cols = np.arange(n)
            j_rows.append((row0 + cols[:, None] * nr + rl[None, :]).ravel())
            j_cols.append(idx[cl[None, :], cols[:, None]].ravel())
        # Hessian of the block's part of the Lagrangian (upper triangle, local numbering)
        lr = ca.SX.sym("lam_r", nr)
        lf = ca.SX.sym("lam_f")
        Hl = ca.triu(ca.hessian(lf * fb + ca.dot(lr, b.rows), b.v)[0])
        hr, hc = Hl.sparsity().get_triplet()
        if Hl.nnz():
            FH = ca.Function("block_hess", [b.v, b.c, b.p, lf, lr], [ca.vertcat(*Hl.nonzeros())])
            LR = ca.reshape(lam_g[row0:row0 + nr * n], nr, n)
            HN = FH if n == 1 else FH.map(n, [False, False, True, True, False], [False])
            h_nz.append(ca.vec(HN(V, C, par, lam_f, LR)))
            cols = np.arange(n)
            gi = idx[np.asarray(hr)[None, :], cols[:, None]].ravel()
            gj = idx[np.asarray(hc)[None, :], cols[:, None]].ravel()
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
    jac = ca.MX(spJ, jnz[[int(i) for i in first]])
    jac_g = ca.Function("jac_g", [w, par], [g, jac], ["x", "p"], ["g", "jac_g_x"])
    # Hessian: entries of different blocks on shared unknowns add up (a sparse 0/1 summation matrix)
    hr_all, hc_all = np.concatenate(h_rows), np.concatenate(h_cols)
    spH, where = ca.Sparsity.triplet(n_w, n_w, hr_all.tolist(), hc_all.tolist(), True)
    S = ca.DM(ca.Sparsity.triplet(spH.nnz(), hr_all.size, list(where), list(range(hr_all.size))), 1.0)
    hess = ca.MX(spH, ca.mtimes(S, ca.vertcat(*h_nz)))
    hess_lag = ca.Function("hess_lag", [w, par, lam_f, lam_g], [hess],
                           ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    return {"x": w, "p": par, "f": f, "g": g}, {"jac_g": jac_g, "hess_lag": hess_lag}
