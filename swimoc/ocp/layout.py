"""Variable layout of the switching-time (phase) transcription.

The period is split into ``P`` phases of free durations ``H_p`` (sum 1); phase
``p`` holds ``m`` collocation intervals of fixed *fractions* ``f_j`` of
``H_p`` (graded: the shortest right after the phase boundary, where the tail
relaxes after a torque switch).  A switch of the torque can therefore sit
anywhere in the period: the phase boundaries move with it.

Unknowns, in this order (all scaled to O(1), see :mod:`swimoc.ocp.scaling`):

``xs[k]``   augmented state at the K+1 interval boundaries
``X[k,j]``  augmented state at the d stages of interval k
``Z[k,j]``  algebraic unknowns at the stages
``Z0[k]``   algebraic unknowns at the left end of interval k (angle formulation only)
``U[p]``    the control, constant on phase p (or on interval k), in [-1, 1] for the torque
``H[p]``    the phase durations
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PhaseLayout", "graded_fractions"]


def graded_fractions(m: int, grading: float) -> np.ndarray:
    """Interval fractions of a phase, ``f_j ~ grading**j`` (sum 1)."""
    f = float(grading) ** np.arange(int(m))
    return f / f.sum()


@dataclass(frozen=True)
class PhaseLayout:
    """Offsets and shapes of the primal vector of one phase NLP."""

    phases: int
    per_phase: int
    degree: int
    na: int
    nz: int
    left_algebraic: bool = False
    phase_controls: bool = True

    @property
    def nu(self) -> int:
        """Number of control unknowns: one per phase, or one per interval."""
        return self.phases if self.phase_controls else self.K

    @property
    def K(self) -> int:
        """Number of intervals."""
        return self.phases * self.per_phase

    @property
    def offsets(self) -> dict[str, int]:
        """Start offsets of ``xs, X, Z, Z0, U, H`` and the total ``n``."""
        K, d, na, nz = self.K, self.degree, self.na, self.nz
        o = {"xs": 0}
        o["X"] = o["xs"] + (K + 1) * na
        o["Z"] = o["X"] + K * d * na
        o["Z0"] = o["Z"] + K * d * nz
        o["U"] = o["Z0"] + (K * nz if self.left_algebraic else 0)
        o["H"] = o["U"] + self.nu
        o["n"] = o["H"] + self.phases
        return o

    @property
    def n(self) -> int:
        """Number of unknowns."""
        return self.offsets["n"]

    def phase_of(self) -> np.ndarray:
        """Phase index of every interval (K,)."""
        return np.repeat(np.arange(self.phases), self.per_phase)

    def split(self, w):
        """Views ``xs, X, Z, Z0, U, H`` of a primal vector (numpy or CasADi)."""
        K, d, na, nz = self.K, self.degree, self.na, self.nz
        o = self.offsets
        if isinstance(w, np.ndarray):
            w = w.ravel()
            Z0 = w[o["Z0"]:o["U"]].reshape(K, nz) if self.left_algebraic else None
            return (w[o["xs"]:o["X"]].reshape(K + 1, na), w[o["X"]:o["Z"]].reshape(K, d, na),
                    w[o["Z"]:o["Z0"]].reshape(K, d, nz), Z0, w[o["U"]:o["H"]].copy(), w[o["H"]:o["n"]].copy())
        xs = [w[o["xs"] + k * na: o["xs"] + (k + 1) * na] for k in range(K + 1)]
        X = [[w[o["X"] + (k * d + j) * na: o["X"] + (k * d + j + 1) * na] for j in range(d)] for k in range(K)]
        Z = [[w[o["Z"] + (k * d + j) * nz: o["Z"] + (k * d + j + 1) * nz] for j in range(d)] for k in range(K)]
        Z0 = [w[o["Z0"] + k * nz: o["Z0"] + (k + 1) * nz] for k in range(K)] if self.left_algebraic else None
        U = [w[o["U"] + k] for k in range(self.nu)]
        H = [w[o["H"] + p] for p in range(self.phases)]
        return xs, X, Z, Z0, U, H

    def pack(self, xs, X, Z, Z0, U, H) -> np.ndarray:
        """Inverse of :meth:`split` for numpy arrays."""
        parts = [np.ravel(xs), np.ravel(X), np.ravel(Z)]
        if self.left_algebraic:
            parts.append(np.ravel(Z0))
        parts += [np.ravel(U), np.ravel(H)]
        w = np.concatenate(parts)
        if w.size != self.n:
            raise ValueError(f"packed vector has {w.size} entries, the layout {self.n}")
        return w

    def state_index(self, i: int) -> np.ndarray:
        """Indices of augmented state ``i`` at every boundary and stage."""
        o = self.offsets
        a = o["xs"] + np.arange(self.K + 1) * self.na + i
        b = o["X"] + np.arange(self.K * self.degree) * self.na + i
        return np.concatenate([a, b])
