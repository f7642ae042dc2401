"""A swimmer's method-of-lines model as a semi-explicit CasADi DAE.

Every swimmer model (external, internal; angle or torque drive) is reduced to

    x' = f(x, z, u),      0 = g(x, z, u)

with differential states ``x`` (tail modal amplitudes, angles that are states,
cargo position), algebraic unknowns ``z`` (velocities of the attachment point,
angular velocities that are unknown), and drive inputs ``u(t)`` evaluated from
a gait.  ``outputs`` are named expressions of ``(x, z, u)`` (cargo velocity,
torque, tip deflection, ...).  The solvers in :mod:`swimoc.solvers` work on
this object only.

The states are split by role for the periodic solvers:

``periodic``
    periodic on the periodic orbit (tail modes, the joint angle of a torque
    drive, the cargo angle of the external torque drive);
``drift``
    states whose right-hand side does not depend on themselves and that drift
    by a fixed amount per cycle (cargo position Q; the internal swimmer's
    cargo angle phi).  Their values at the start of the cycle are anchors.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Mapping

import casadi as ca
import numpy as np

__all__ = ["SwimmerDAE", "LinearCore", "AlgebraicSolution"]


@dataclass(frozen=True)
class LinearCore:
    """The linear time-invariant part of a DAE, for the spectral orbit solver.

    On the core states ``xc = x[ix]`` and core algebraics ``zc = z[iz]``

        xc' = Ax xc + Az zc + Au u,     0 = Gx xc + Gz zc + Gu u

    exactly (the model asserts linearity).  The other unknowns follow from
    the core explicitly (see :attr:`SwimmerDAE.rest`).
    """

    ix: tuple[int, ...]
    iz: tuple[int, ...]
    Ax: np.ndarray
    Az: np.ndarray
    Au: np.ndarray
    Gx: np.ndarray
    Gz: np.ndarray
    Gu: np.ndarray

    def reduced(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, Cz, Dz)`` with ``xc' = A xc + B u`` and ``zc = Cz xc + Dz u``."""
        Gz_inv = np.linalg.inv(self.Gz)
        Cz = -Gz_inv @ self.Gx
        Dz = -Gz_inv @ self.Gu
        return self.Ax + self.Az @ Cz, self.Au + self.Az @ Dz, Cz, Dz


class _Buffered:
    """A CasADi Function evaluated on numpy arrays through its buffer interface (no DM conversions).

    Falls back to the ordinary call when the Function has no ``buffer`` method or
    a sparse input or output.  ``__call__`` returns one dense numpy array per output.
    """

    def __init__(self, fn: ca.Function) -> None:
        self.fn, self._lock, self._b = fn, threading.Lock(), None
        dense = all(fn.sparsity_in(i).is_dense() for i in range(fn.n_in())) and \
            all(fn.sparsity_out(i).is_dense() for i in range(fn.n_out()))
        if dense and hasattr(fn, "buffer"):
            fb, ev = fn.buffer()
            args = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
            res = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
            for i, a in enumerate(args):
                fb.set_arg(i, memoryview(a))
            for i, r in enumerate(res):
                fb.set_res(i, memoryview(r))
            self._b = (fb, ev, args, res, [fn.size_out(i) for i in range(fn.n_out())])
            self._in_shapes = [fn.size_in(i) for i in range(fn.n_in())]

    def __call__(self, *args) -> list[np.ndarray]:
        if self._b is None or any(np.shape(a) != sh for a, sh in zip(args, self._in_shapes)):
            out = self.fn(*args)
            return [np.array(v, dtype=float) for v in (out if isinstance(out, (list, tuple)) else [out])]
        fb, ev, bufs, res, shapes = self._b
        with self._lock:
            for b, a in zip(bufs, args):
                b[:] = np.asarray(a, dtype=float).ravel(order="F")
            ev()
            if fb.ret() != 0:
                raise RuntimeError(f"evaluation of {self.fn.name()} failed")
            return [r.reshape(sh, order="F").copy() for r, sh in zip(res, shapes)]


class AlgebraicSolution:
    """``z(x, u)`` solving the algebraic equations, which are affine in z given (x, u).

    True for both swimmers: every algebraic unknown enters the balances
    linearly once the tail state is known.  ``ode`` is the state equation with
    z eliminated (an explicit ODE).
    """

    def __init__(self, dae: "SwimmerDAE") -> None:
        if not ca.is_linear(dae.alg, dae.z):
            raise ValueError(f"{dae.name}: algebraic equations are not affine in z")
        J = ca.jacobian(dae.alg, dae.z)
        g0 = ca.substitute(dae.alg, dae.z, ca.DM.zeros(dae.nz))
        z_expr = -ca.solve(J, g0)
        self.f = ca.Function("z_of_xu", [dae.x, dae.u], [z_expr], ["x", "u"], ["z"])
        self.ode = ca.Function("ode_xu", [dae.x, dae.u], [ca.substitute(dae.ode, dae.z, z_expr)], ["x", "u"], ["ode"])

    def __call__(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """z at sample columns ``x (nx, nt)``, ``u (nu, nt)``."""
        nt = int(np.shape(x)[1])
        maps = self.__dict__.setdefault("_maps", {})
        if nt not in maps:  # one mapped Function per sample count (a few recent sizes)
            if len(maps) >= 16:
                maps.pop(next(iter(maps)))
            maps[nt] = _Buffered(self.f.map(nt))
        return maps[nt](x, u)[0]


@dataclass(frozen=True)
class SwimmerDAE:
    """Symbolic semi-explicit DAE of one swimmer with one drive (see module docs)."""

    name: str
    x: ca.SX
    z: ca.SX
    u: ca.SX
    ode: ca.SX
    alg: ca.SX
    x_names: tuple[str, ...]
    z_names: tuple[str, ...]
    u_names: tuple[str, ...]
    outputs: Mapping[str, ca.SX] = field(repr=False)
    periodic: tuple[bool, ...] = field(repr=False)
    core: LinearCore | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        nx, nz = self.x.numel(), self.z.numel()
        if self.ode.numel() != nx or self.alg.numel() != nz:
            raise ValueError(f"{self.name}: ode/alg sizes {self.ode.numel()}/{self.alg.numel()} != states {nx}/{nz}")
        if len(self.x_names) != nx or len(self.z_names) != nz or len(self.u_names) != self.u.numel():
            raise ValueError(f"{self.name}: name lists do not match variable sizes")
        if len(self.periodic) != nx:
            raise ValueError(f"{self.name}: periodic mask has wrong length")

    # sizes and indices -------------------------------------------------------
    @property
    def nx(self) -> int:
        """Number of differential states."""
        return len(self.x_names)  # (checked equal to x.numel() on construction)

    @property
    def nz(self) -> int:
        """Number of algebraic unknowns."""
        return len(self.z_names)  # (checked equal to z.numel() on construction)

    @property
    def nu(self) -> int:
        """Number of drive inputs."""
        return len(self.u_names)  # (checked equal to u.numel() on construction)

    def ix(self, name: str) -> int:
        """Index of a differential state by name."""
        return self.x_names.index(name)

    def iz(self, name: str) -> int:
        """Index of an algebraic unknown by name."""
        return self.z_names.index(name)

    @property
    def drift_indices(self) -> tuple[int, ...]:
        """Indices of the drift states (not periodic)."""
        return tuple(i for i, p in enumerate(self.periodic) if not p)

    # compiled functions ------------------------------------------------------
    def functions(self) -> dict[str, ca.Function]:
        """``ode(x,z,u)``, ``alg(x,z,u)`` and one Function per output, cached."""
        cache = self.__dict__.setdefault("_fcache", {})
        if "ode" not in cache:
            args = [self.x, self.z, self.u]
            cache["ode"] = ca.Function("ode", args, [self.ode], ["x", "z", "u"], ["ode"])
            cache["alg"] = ca.Function("alg", args, [self.alg], ["x", "z", "u"], ["alg"])
            names = list(self.outputs)
            cache["outputs"] = ca.Function("outputs", args, [self.outputs[k] for k in names], ["x", "z", "u"], names)
        return cache

    def algebraic_solution(self) -> AlgebraicSolution:
        """The explicit algebraic solution ``z(x, u)`` (cached)."""
        cache = self.__dict__.setdefault("_fcache", {})
        if "algsol" not in cache:
            cache["algsol"] = AlgebraicSolution(self)
        return cache["algsol"]

    def evaluate_outputs(self, x: np.ndarray, z: np.ndarray, u: np.ndarray) -> dict[str, np.ndarray]:
        """Evaluate every output on columns of samples ``x (nx, nt)``, ``z``, ``u``.

        Returns ``{name: array (dim, nt)}`` (dim 1 outputs squeezed to ``(nt,)``).
        """
        nt = np.shape(x)[1]
        cache = self.__dict__.setdefault("_fcache", {}).setdefault("buffered", {})
        key = ("outputs", int(nt))
        if key not in cache:  # the mapped Function with numpy buffers (a few recent sizes)
            if len(cache) >= 16:
                cache.pop(next(iter(cache)))
            cache[key] = _Buffered(self._mapped("outputs", nt))
        out = {}
        for k, a in zip(self.outputs, cache[key](x, z, u)):
            out[k] = a[0] if a.shape[0] == 1 else a
        return out

    def _mapped(self, name: str, nt: int) -> ca.Function:
        """``functions()[name].map(nt)``, cached per ``nt`` (a few recent sizes)."""
        cache = self.__dict__.setdefault("_fcache", {})
        maps = cache.setdefault("maps", {})
        key = (name, int(nt))
        if key not in maps:
            if len(maps) >= 16:
                maps.pop(next(iter(maps)))
            maps[key] = self.functions()[name].map(int(nt))
        return maps[key]

    def residual_norm(self, x: np.ndarray, z: np.ndarray, u: np.ndarray) -> float:
        """Max-norm of the algebraic residual ``g(x, z, u)`` over sample columns."""
        g = self.functions()["alg"].map(np.shape(x)[1])(x, z, u)
        return float(np.max(np.abs(np.array(g)))) if self.nz else 0.0
