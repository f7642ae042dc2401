"""The planner's NLP: multiple shooting over gait runs on the cycle map (IPOPT).

A schedule is a sequence of S runs; run j repeats the gait p_j for n_j cycles
(``n_j >= 0`` continuous in the relaxed problem, fixed integers in the final
one).  Shooting nodes are the poses Z_j at run boundaries:

    Z_{j+1} = repeat(Z_j (+) delta_j, cycle_map(p_j), n_j)   (closed form, swimoc.planning.motion)
    Z_S[:2] = target, [Z_S[2] = target phi],  Z_{end of leg l}[:2] = waypoint l
    torque(p_j) <= tau_max
    |X_j(k n_j / K) - c| >= R + r_cargo + clearance + excursion(p_j) + n_j |dQ_j| / (2K),   k = 1..K

The keep-out margin covers every point of the within-cycle path: any point of
a cycle lies within ``excursion`` of its cycle start, and any cycle start of a
run lies within half a sample spacing (``n_j |dQ_j| / (2K)`` along the path) of
a sample.  Objective: ``sum n_j`` (fewest cycles) or ``sum n_j work(p_j)`` with
``sum n_j = M`` (least actuation energy), plus a small proximity term.
``delta_j`` (a parameter, zero unless given) is the rigid motion by which the
transient at the start of run j (tail relaxing from the previous gait's
periodic state, or from the straight tail) displaces the swimmer, in the frame
of the run start (:func:`swimoc.planning.transients.transient_offsets`).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from swimoc.planning.cyclemap import CycleMap
from swimoc.planning.motion import repeat_pose

__all__ = ["RunNLP", "NLPSolution"]


@dataclass(frozen=True)
class NLPSolution:
    """One IPOPT solve: status, objective, runs ``(p, n, heading)``, constraint violation."""

    success: bool
    status: str
    objective: float
    p: np.ndarray  # (S, d)
    n: np.ndarray  # (S,)
    heading: np.ndarray | None
    violation: float
    iterations: int
    x: np.ndarray


class RunNLP:
    """The run-length planning NLP of one structure, built once and solved with different data.

    Parameters
    ----------
    cmap : CycleMap
    legs : tuple of int
        Runs per leg (a leg ends at a waypoint, the last one at the target).
    heading_fixed : bool
        Constrain the final heading.
    n_obstacles, samples : int
        Keep-out discs and samples per run.
    objective : {'cycles', 'energy'}
    """

    def __init__(self, cmap: CycleMap, legs: tuple, heading_fixed: bool, n_obstacles: int, samples: int,
                 objective: str, tol: float = 1e-9, max_iter: int = 500, print_level: int = 0,
                 soft: bool = False) -> None:
        fam = cmap.family
        self.cmap, self.legs, self.heading_fixed = cmap, tuple(legs), bool(heading_fixed)
        self.n_obstacles, self.samples, self.objective = int(n_obstacles), int(samples), objective
        S, d = sum(legs), fam.dim
        self.S, self.d = S, d
        hc = fam.heading_control
        P = ca.MX.sym("p", d, S)
        nu = ca.MX.sym("nu", S)
        TH = ca.MX.sym("th", S) if hc else None
        Z = ca.MX.sym("Z", 3, max(S - 1, 0))
        nw = len(legs) - 1
        par = {"start": ca.MX.sym("start", 3), "target": ca.MX.sym("target", 3), "wp": ca.MX.sym("wp", 2, nw),
               "obs": ca.MX.sym("obs", 3, self.n_obstacles), "tau_max": ca.MX.sym("tau_max"), "M": ca.MX.sym("M"),
               "scale": ca.MX.sym("scale"), "margin": ca.MX.sym("margin"), "pref": ca.MX.sym("pref", d, S),
               "wref": ca.MX.sym("wref"), "wscale": ca.MX.sym("wscale"), "delta": ca.MX.sym("delta", 3, S),
               "nmax": ca.MX.sym("nmax"), "dscale": ca.MX.sym("dscale")}
        self.soft = bool(soft)
        miss = 0
        g, lbg, ubg = [], [], []

        def eq(expr):
            g.append(expr)
            lbg.append(np.zeros(expr.numel()))
            ubg.append(np.zeros(expr.numel()))

        def ge(expr, lo=0.0):
            g.append(expr)
            lbg.append(np.full(expr.numel(), lo))
            ubg.append(np.full(expr.numel(), np.inf))

        pose = par["start"]
        ends = np.cumsum(legs) - 1
        total, work = 0, 0
        lo_box, hi_box = np.array(fam.lower), np.array(fam.upper)
        reg = 0
        for j in range(S):
            out = cmap(P[:, j])
            dQ, dphi, tq, exc = out[0:2], out[2], out[3], out[4]
            n = nu[j] * par["scale"]
            th = TH[j] if hc else None
            # transient at the start of the run: a fixed rigid motion in the frame of the run start
            dl = par["delta"][:, j]
            if hc:  # external: measured at axis 0, rotated onto the run's axis
                cp, sp = ca.cos(th), ca.sin(th)
                pose = ca.vertcat(pose[0] + cp * dl[0] - sp * dl[1], pose[1] + sp * dl[0] + cp * dl[1], pose[2])
            else:
                cp, sp = ca.cos(pose[2]), ca.sin(pose[2])
                pose = ca.vertcat(pose[0] + cp * dl[0] - sp * dl[1], pose[1] + sp * dl[0] + cp * dl[1], pose[2] + dl[2])
            end = repeat_pose(pose, dQ, dphi, n, th)
            g.append(tq - par["tau_max"])
            lbg.append(np.array([-np.inf]))
            ubg.append(np.array([0.0]))
            if self.n_obstacles:
                step = ca.sqrt(ca.sumsqr(dQ) + 1e-30)
                for k in range(1, self.samples + 1):
                    q = repeat_pose(pose, dQ, dphi, n * k / self.samples, th)
                    for i in range(self.n_obstacles):
                        o = par["obs"][:, i]
                        rad = o[2] + par["margin"] + exc + n * step / (2.0 * self.samples)
                        ge((q[0] - o[0]) ** 2 + (q[1] - o[1]) ** 2 - rad**2)
            leg = int(np.searchsorted(ends, j))
            if j == S - 1 and self.soft:  # closest approach within at most nmax cycles
                miss = ca.sumsqr(end[0:2] - par["target"][0:2]) / par["dscale"] ** 2
                if self.heading_fixed:
                    miss = miss + 1e-2 * (end[2] - par["target"][2]) ** 2
            elif j == S - 1:
                eq(end[0:2] - par["target"][0:2])
                if self.heading_fixed:
                    eq(end[2] - par["target"][2])
            else:
                eq(end - Z[:, j])
                if j == ends[leg]:
                    eq(Z[0:2, j] - par["wp"][:, leg])
                pose = Z[:, j]
            total = total + nu[j]
            work = work + n * out[5]
            scaled = (P[:, j] - par["pref"][:, j]) / (hi_box - lo_box)
            reg = reg + ca.sumsqr(scaled)
            if j > 0:
                reg = reg + 1e-6 * ca.sumsqr((P[:, j] - P[:, j - 1]) / (hi_box - lo_box))
        if objective == "energy":
            eq(total * par["scale"] - par["M"])
            f = work / par["wscale"]
        else:
            f = total
        if self.soft:
            ge(par["nmax"] - total * par["scale"])
            f = miss + 1e-4 * total
        f = f + par["wref"] * reg
        x = ca.veccat(P, nu, *( [TH] if hc else [] ), Z)
        pvec = ca.veccat(*par.values())
        self._par_names = list(par)
        self._par_shapes = {k: v.shape for k, v in par.items()}
        self._g = ca.veccat(*g)
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)
        opts = {"ipopt": {"print_level": int(print_level), "tol": tol, "max_iter": int(max_iter),
                          "sb": "yes", "mu_strategy": "adaptive",
                          "bound_relax_factor": 0.0}, "print_time": False, "expand": True}
        self.solver = ca.nlpsol("plan", "ipopt", {"x": x, "f": f, "g": self._g, "p": pvec}, opts)
        nz = Z.numel()
        self.nx = x.numel()
        lbx = np.concatenate([np.tile(lo_box, S), np.zeros(S), np.full(S if hc else 0, -np.inf), np.full(nz, -np.inf)])
        ubx = np.concatenate([np.tile(hi_box, S), np.full(S, np.inf), np.full(S if hc else 0, np.inf), np.full(nz, np.inf)])
        self.lbx, self.ubx = lbx, ubx
        self._hc = hc

    def pack_params(self, **values) -> np.ndarray:
        """Parameter vector from named values (missing -> zeros)."""
        out = []
        for k in self._par_names:
            shape = self._par_shapes[k]
            v = np.zeros(shape) if values.get(k) is None else np.asarray(values[k], dtype=float).reshape(shape, order="F")
            out.append(v.ravel(order="F"))
        return np.concatenate(out)

    def pack_x(self, p, n, scale, heading=None, poses=None) -> np.ndarray:
        """Decision vector from runs ``p`` (S, d), counts ``n`` (S,), headings and interior poses (S-1, 3)."""
        p = np.asarray(p, dtype=float).reshape(self.S, self.d)
        parts = [p.ravel(), np.asarray(n, dtype=float) / scale]
        if self._hc:
            parts.append(np.zeros(self.S) if heading is None else np.asarray(heading, dtype=float))
        parts.append(np.zeros(3 * (self.S - 1)) if poses is None else np.asarray(poses, dtype=float).ravel())
        return np.concatenate(parts)

    def unpack(self, x, scale):
        """``(p, n, heading, poses)`` from a decision vector."""
        x = np.asarray(x, dtype=float).ravel()
        S, d = self.S, self.d
        p = x[: S * d].reshape(S, d)
        n = x[S * d : S * d + S] * scale
        k = S * d + S
        heading = None
        if self._hc:
            heading, k = x[k : k + S], k + S
        poses = x[k:].reshape(S - 1, 3) if S > 1 else np.zeros((0, 3))
        return p, n, heading, poses

    def solve(self, x0, params, scale, fixed_n=None, n_bounds=None) -> NLPSolution:
        """Solve from ``x0``; ``fixed_n`` (S,) fixes the cycle counts (integer stage)."""
        lbx, ubx = self.lbx.copy(), self.ubx.copy()
        S, d = self.S, self.d
        if n_bounds is not None:
            ubx[S * d : S * d + S] = np.asarray(n_bounds) / scale
        if fixed_n is not None:
            lbx[S * d : S * d + S] = ubx[S * d : S * d + S] = np.asarray(fixed_n, dtype=float) / scale
        x0 = np.clip(x0, lbx, ubx)
        sol = self.solver(x0=x0, p=params, lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
        st = self.solver.stats()
        x = np.array(sol["x"]).ravel()
        gv = np.array(sol["g"]).ravel()
        viol = float(max(np.max(np.maximum(self.lbg - gv, 0.0), initial=0.0),
                         np.max(np.maximum(gv - self.ubg, 0.0), initial=0.0)))
        p, n, heading, _ = self.unpack(x, scale)
        return NLPSolution(success=bool(st["success"]), status=str(st["return_status"]),
                           objective=float(sol["f"]), p=p, n=n, heading=heading, violation=viol,
                           iterations=int(st.get("iter_count", -1)), x=x)
