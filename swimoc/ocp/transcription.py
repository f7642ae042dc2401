"""Direct collocation of a periodic gait OCP into an IPOPT nonlinear program.

Unknowns (all on one period ``[0, 1]``, K intervals ``[t_k, t_k+1]``, degree d):

``xs[k]``     augmented state ``(x, tau~)`` at the interval boundaries, k = 0..K
``X[k, j]``   augmented state at the collocation stages, j = 1..d
``Z[k, j]``   algebraic unknowns of the swimmer DAE at the stages
``V[k]``      torque rate ``v = dtau~/dt``, constant on interval k (the control)

Equations: the collocation residuals of ``x' = f(x, z, tau~)``, ``tau~' = v``,
``0 = g(x, z, tau~)`` at every stage (:func:`swimoc.solvers.collocation.
collocation_residuals`); continuity ``xs[k+1] = x_end(k)``; periodicity
``xs[K][i] = xs[0][i]`` of every periodic state (tail modes, the actuated
angle, the torque); and the anchors that remove the symmetries of the
periodic problem:

* translation: ``Q(0) = 0`` (bounds);
* time shift: ``tau~(0) = 0`` and ``v >= 0`` on the first interval (the cycle
  starts at an upward zero crossing of the torque);
* rotation (:meth:`swimoc.registry.SwimmerFamily.phi_anchor`): cycle mean of
  ``phi`` fixed to ``phi_mean`` (external swimmer: ``phi`` is the beat angle;
  internal swimmer, thrust and efficiency: ``phi_mean = 0``, the mean cargo
  axis is ``e1``), or ``phi(0) = 0`` for an objective that measures the net
  rotation (internal turn).

The objective is the :class:`~swimoc.ocp.objectives.Objective` of the problem
(one formula, shared with the phase transcription and the re-simulation).

Cycle means and the energy use the d-point quadrature of the stages (Radau:
exact to degree 2d - 2).  Parameters of the NLP (so it is built once per
problem and mesh): the objective scale and the minimum thrust.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from swimoc.ocp.objectives import CycleValues, get_objective
from swimoc.solvers.collocation import CollocationScheme, collocation_residuals

__all__ = ["CollocationNLP", "RawSolution", "build_nlp", "stage_weights", "stdout_to_stderr"]


def stage_weights(scheme: CollocationScheme) -> np.ndarray:
    """Quadrature weights on the d collocation stages of ``scheme`` (``int_0^1 L_j``)."""
    pts = scheme.tau[1:]
    w = np.zeros(pts.size)
    for j in range(pts.size):
        poly = np.poly1d([1.0])
        for s in range(pts.size):
            if s != j:
                poly *= np.poly1d([1.0, -pts[s]]) / (pts[j] - pts[s])
        w[j] = np.polyint(poly)(1.0)
    return w


@contextlib.contextmanager
def stdout_to_stderr():
    """Send everything written to the process's stdout (C level too) to stderr meanwhile.

    IPOPT prints through CasADi to the C++ ``std::cout``; this keeps stdout
    clean (e.g. for ``swimoc optimize --json``).
    """
    try:
        out_fd = sys.stdout.fileno()
        err_fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # e.g. captured streams without fds
        yield
        return
    sys.stdout.flush()
    saved = os.dup(out_fd)
    try:
        os.dup2(err_fd, out_fd)
        yield
    finally:
        try:
            sys.stdout.flush()
        except (OSError, ValueError):
            pass
        os.dup2(saved, out_fd)
        os.close(saved)


@dataclass(frozen=True)
class RawSolution:
    """One IPOPT run: the primal vector and the solver's statistics."""

    w: np.ndarray
    f: float
    g: np.ndarray
    success: bool
    return_status: str
    iterations: int
    wall_s: float
    max_violation: float


class CollocationNLP:
    """The transcribed NLP of one (problem, method) pair (build with :func:`build_nlp`).

    Built in five steps, one method each: :meth:`_layout` (the unknowns),
    :meth:`_dynamics` (collocation, continuity, periodicity), :meth:`_anchors`
    (rotation and mean-angle anchors), :meth:`_objective` (the problem's
    :class:`~swimoc.ocp.objectives.Objective`) and :meth:`_bounds`.

    Attributes
    ----------
    n_w, n_g : int
        Numbers of variables and constraints.
    grid : (K+1,) array
        Interval boundaries.
    """

    def __init__(self, problem, method) -> None:
        t_build = time.perf_counter()
        self.problem, self.method = problem, method
        self.model = problem.make_model()
        self.dae = dae = self.model.dae
        self.scheme = CollocationScheme(method.degree, method.scheme)
        self.wq = stage_weights(self.scheme)
        self.K, self.d = method.intervals, method.degree
        self.grid = method.grid
        self.h = np.diff(self.grid)
        self.nx, self.nz = dae.nx, dae.nz
        self.na = self.nx + 1  # augmented with tau~
        self.aug_names = tuple(dae.x_names) + ("tau",)
        self._g, self._lbg, self._ubg = [], [], []
        w, xs, X, Z, V = self._layout()
        par = ca.SX.sym("par", 2)  # parameters: objective scale, minimum thrust
        self.n_par = 2
        self._dynamics(xs, X, Z, V)
        self._anchors(X)
        f = self._objective(w, xs, X, Z, V, par)
        G = ca.vertcat(*self._g)
        self.lbg, self.ubg = np.concatenate(self._lbg), np.concatenate(self._ubg)
        self.n_g = G.numel()
        del self._g, self._lbg, self._ubg
        self.lbw, self.ubw = self._bounds()
        self.solver = ca.nlpsol("gait_ocp", "ipopt", {"x": w, "p": par, "f": f, "g": G},
                                method.ipopt.casadi_options())
        self.build_s = time.perf_counter() - t_build

    # ------------------------------------------------------------------ building blocks
    def _eq(self, expr) -> None:
        self._g.append(expr)
        self._lbg.append(np.zeros(expr.numel()))
        self._ubg.append(np.zeros(expr.numel()))

    def _layout(self):
        """Offsets and symbols of ``xs, X, Z, V`` (and the efficiency's two auxiliaries)."""
        K, d, na, nz = self.K, self.d, self.na, self.nz
        n_xs, n_X, n_Z = (K + 1) * na, K * d * na, K * d * nz
        self.o_xs, self.o_X, self.o_Z, self.o_V = 0, n_xs, n_xs + n_X, n_xs + n_X + n_Z
        # efficiency: the thrust and the energy are auxiliary unknowns (keeps the Hessian sparse:
        # the ratio's curvature lives in a 2x2 block instead of coupling every stage)
        self.n_aux = 2 if self.problem.objective == "efficiency" else 0
        self.n_w = n_xs + n_X + n_Z + K + self.n_aux
        w = ca.SX.sym("w", self.n_w)
        xs = [w[self.o_xs + k * na : self.o_xs + (k + 1) * na] for k in range(K + 1)]
        X = [[w[self.o_X + (k * d + j) * na : self.o_X + (k * d + j + 1) * na] for j in range(d)] for k in range(K)]
        Z = [[w[self.o_Z + (k * d + j) * nz : self.o_Z + (k * d + j + 1) * nz] for j in range(d)] for k in range(K)]
        V = [w[self.o_V + k] for k in range(K)]
        return w, xs, X, Z, V

    def _dynamics(self, xs, X, Z, V) -> None:
        """Collocation of ``x' = f(x, z, tau~), tau~' = v, 0 = g(x, z, tau~)``, continuity, periodicity."""
        dae, nx, nz, na, K, d = self.dae, self.nx, self.nz, self.na, self.K, self.d
        fns = dae.functions()
        xa, za, va = ca.SX.sym("xa", na), ca.SX.sym("za", nz), ca.SX.sym("va")
        ode_a = ca.Function("ode_a", [xa, za, va], [ca.vertcat(fns["ode"](xa[:nx], za, xa[nx]), va)])
        alg_a = ca.Function("alg_a", [xa, za, va], [fns["alg"](xa[:nx], za, xa[nx])])
        for k in range(K):
            res, x_end = collocation_residuals(ode_a, alg_a, self.scheme, float(self.h[k]), xs[k], X[k], Z[k],
                                               [V[k]] * d)
            for r in res:
                self._eq(r)
            self._eq(xs[k + 1] - x_end)
        periodic = list(dae.periodic) + [True]
        self._eq(ca.vertcat(*[xs[K][i] - xs[0][i] for i in range(na) if periodic[i]]))

    def _mean(self, X, i: int):
        """Cycle mean of augmented state ``i`` by the stage quadrature."""
        m = 0
        for k in range(self.K):
            for j in range(self.d):
                m = m + float(self.h[k] * self.wq[j]) * X[k][j][i]
        return m

    def _anchors(self, X) -> None:
        """The rotation anchor of the registry (cycle mean of phi; ``'start'`` is a bound) and a fixed mean alpha."""
        problem, names = self.problem, self.aug_names
        self.phi_anchor = problem.phi_anchor
        if self.phi_anchor == "mean":
            self._eq(self._mean(X, names.index("phi")) - problem.phi_mean)
        if problem.alpha_mean is not None:
            self._eq(self._mean(X, names.index("alpha")) - problem.alpha_mean)

    def _objective(self, w, xs, X, Z, V, par):
        """The problem's :class:`~swimoc.ocp.objectives.Objective` (plus the rate penalty); sets :attr:`quantities`."""
        problem, names, K, d = self.problem, self.aug_names, self.K, self.d
        objective = get_objective(problem.objective)
        obj_scale, min_thrust = par[0], par[1]
        i_phi, i_tau = names.index("phi"), self.na - 1
        Q1 = ca.vertcat(xs[K][names.index("Qx")], xs[K][names.index("Qy")])  # Q(0) = 0
        dphi = xs[K][i_phi] - xs[0][i_phi]
        i_rate = self.dae.z_names.index(problem.family.angle_rate)  # power = torque x rate of the actuated angle
        energy = 0
        for k in range(K):
            for j in range(d):
                energy = energy + float(self.h[k] * self.wq[j]) * X[k][j][i_tau] * Z[k][j][i_rate]
        axis = tuple(float(a) for a in problem.axis())
        q = CycleValues(Q1[0], Q1[1], dphi, energy, axis, problem.sense)
        J = objective.value(q)
        if self.n_aux:  # efficiency: the same formula on the auxiliary thrust and energy
            T_aux, E_aux = w[self.o_V + K], w[self.o_V + K + 1]
            self._eq(T_aux - q.thrust)
            self._eq(E_aux - energy)
            J = objective.value(CycleValues(-T_aux * axis[0], -T_aux * axis[1], dphi, E_aux, axis, problem.sense))
            self._g.append(T_aux - min_thrust)
            self._lbg.append(np.zeros(1))
            self._ubg.append(np.full(1, np.inf))
        pen = 0
        tr = problem.rate_limit
        if tr.penalty > 0.0:
            rs = tr.rate_scale(problem.tau_max)
            for k in range(K):
                pen = pen + float(self.h[k]) * (V[k] / rs) ** 2
            pen = tr.penalty * pen
        # the objective of the states (efficiency: not of the auxiliaries)
        self.quantities = ca.Function("quantities", [w], [objective.value(q), Q1, dphi, energy, q.thrust, q.lateral],
                                      ["w"], ["J", "dQ", "dphi", "energy", "thrust", "lateral"])
        return -J / obj_scale + pen

    def _state_index(self, i: int) -> np.ndarray:
        """Indices of augmented state ``i`` at all boundaries and stages."""
        a = self.o_xs + np.arange(self.K + 1) * self.na + i
        b = self.o_X + np.arange(self.K * self.d) * self.na + i
        return np.concatenate([a, b])

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``|tau~| <= tau_max``, the rate limit, the translation/time anchors, the angle bound."""
        problem, names, K = self.problem, self.aug_names, self.K
        lbw, ubw = np.full(self.n_w, -np.inf), np.full(self.n_w, np.inf)
        i_tau, tmax = self.na - 1, problem.tau_max
        ix = self._state_index(i_tau)
        lbw[ix], ubw[ix] = -tmax, tmax
        lbw[self.o_xs + i_tau] = ubw[self.o_xs + i_tau] = 0.0  # tau~(0) = 0
        rmax = problem.rate_limit.rate_max(tmax)
        if rmax is not None:
            iv = self.o_V + np.arange(K)
            lbw[iv], ubw[iv] = -rmax, rmax
        lbw[self.o_V] = 0.0  # torque increasing through zero at t = 0
        for n in ("Qx", "Qy"):
            lbw[self.o_xs + names.index(n)] = ubw[self.o_xs + names.index(n)] = 0.0
        if self.phi_anchor == "start":
            lbw[self.o_xs + names.index("phi")] = ubw[self.o_xs + names.index("phi")] = 0.0
        if problem.angle_bound is not None:
            ix = self._state_index(names.index(problem.family.angle))
            lbw[ix], ubw[ix] = -problem.angle_bound, problem.angle_bound
        if self.n_aux:
            lbw[self.o_V + K + 1] = 1e-9  # energy > 0
        return lbw, ubw

    # ------------------------------------------------------------------ layout
    def unpack(self, w: np.ndarray) -> dict[str, np.ndarray]:
        """Split a primal vector: ``xs (K+1, na)``, ``X (K, d, na)``, ``Z (K, d, nz)``, ``V (K,)``."""
        K, d, na, nz = self.K, self.d, self.na, self.nz
        w = np.asarray(w, dtype=float).ravel()
        return {
            "xs": w[self.o_xs : self.o_X].reshape(K + 1, na),
            "X": w[self.o_X : self.o_Z].reshape(K, d, na),
            "Z": w[self.o_Z : self.o_V].reshape(K, d, nz),
            "V": w[self.o_V : self.o_V + K].copy(),
        }

    def pack(self, xs: np.ndarray, X: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`unpack` (auxiliary unknowns set consistently)."""
        w = np.concatenate([np.ravel(xs), np.ravel(X), np.ravel(Z), np.ravel(V), np.zeros(self.n_aux)])
        return self._fill_aux(w)

    def _fill_aux(self, w: np.ndarray) -> np.ndarray:
        if self.n_aux:
            q = self.quantities(w)
            w = w.copy()
            w[self.o_V + self.K] = float(q[4])
            w[self.o_V + self.K + 1] = max(float(q[3]), 1e-6)
        return w

    def stage_times(self) -> np.ndarray:
        """Stage times ``(K, d)``."""
        return self.grid[:-1, None] + self.h[:, None] * self.scheme.tau[None, 1:]

    # ------------------------------------------------------------------ solve
    def solve(self, w0: np.ndarray, obj_scale: float, min_thrust: float = 0.0, verbose: bool = False) -> RawSolution:
        """Run IPOPT from ``w0`` (clipped into the bounds).

        IPOPT's console output (``print_level``) goes to stderr.
        """
        w0 = np.asarray(w0, dtype=float)
        if w0.size != self.n_w:
            raise ValueError(f"initial guess has {w0.size} entries, the NLP {self.n_w}")
        w0 = np.clip(self._fill_aux(w0), self.lbw, self.ubw)
        par = np.array([obj_scale, min_thrust], dtype=float)
        t0 = time.perf_counter()
        with stdout_to_stderr():
            sol = self.solver(x0=w0, p=par, lbx=self.lbw, ubx=self.ubw, lbg=self.lbg, ubg=self.ubg)
        wall = time.perf_counter() - t0
        st = self.solver.stats()
        w = np.array(sol["x"], dtype=float).ravel()
        g = np.array(sol["g"], dtype=float).ravel()
        viol = float(max(np.max(np.maximum(self.lbg - g, 0.0), initial=0.0),
                         np.max(np.maximum(g - self.ubg, 0.0), initial=0.0)))
        status = str(st.get("return_status", "unknown"))
        ok = bool(st.get("success", False)) or status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        ok = ok and bool(np.all(np.isfinite(w)))
        return RawSolution(w=w, f=float(sol["f"]), g=g, success=ok, return_status=status,
                           iterations=int(st.get("iter_count", -1)), wall_s=wall, max_violation=viol)

    def size(self) -> dict[str, int]:
        """NLP size: variables, constraints, Jacobian and Hessian nonzeros."""
        jac = self.solver.get_function("nlp_jac_g") if self.solver.has_function("nlp_jac_g") else None
        nnz_jac = int(jac.sparsity_out(1).nnz()) if jac is not None else -1
        return {"variables": int(self.n_w), "constraints": int(self.n_g), "jacobian_nonzeros": nnz_jac,
                "intervals": int(self.K), "degree": int(self.d), "states": int(self.na),
                "algebraic": int(self.nz)}


@lru_cache(maxsize=16)
def build_nlp(problem, method) -> CollocationNLP:
    """The (cached) NLP of ``problem`` transcribed by ``method``."""
    return CollocationNLP(problem, method)
