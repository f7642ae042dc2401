"""The switching-time (phase) transcription of a gait OCP into an IPOPT NLP.

Built in five separate steps, one function each: the **layout**
(:mod:`swimoc.ocp.layout`), the **dynamics** (Radau collocation of the
augmented, scaled DAE on intervals of length ``H_p f_j``), the **anchors**
(translation, time shift, rotation, periodicity), the **objective** (an
:class:`~swimoc.ocp.objectives.Objective`) and the **bounds**
(``|tau~| <= tau_bound`` and the angle bounds).

Scaling: every state, algebraic unknown and control is divided by its
magnitude on a reference orbit at the same torque bound
(:class:`Scales`), the torque by ``tau_bound`` itself, every residual row by
the scale of its variable, and the objective by the best sinusoid's.  The NLP
is then the same O(1) problem for ``tau_bound`` from 1e-9 to 1e3.

Coupling is local: each interval touches its neighbours (continuity), its
phase duration ``H_p`` and nothing else; the cycle means and the work are
quadrature states.  The only global rows are ``sum H_p = 1`` (P entries) and
periodicity (two corners of a banded matrix).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from swimoc.ocp.assembly import Block, Kernel, assemble
from swimoc.ocp.formulation import Formulation
from swimoc.ocp.layout import PhaseLayout, graded_fractions
from swimoc.ocp.objectives import CycleValues, get_objective
from swimoc.ocp.transcription import RawSolution, stdout_to_stderr
from swimoc.solvers.collocation import CollocationScheme, collocation_residuals

__all__ = ["Scales", "PhaseNLP", "MIN_PHASE"]

#: Shortest phase (fraction of the period): a family with 2n phases has n strokes; fewer strokes are
#: the smaller families' business (a vanishing phase would leave its control undetermined).
MIN_PHASE = 1e-3
#: Wall-clock limit of one IPOPT run (seconds): a run that exceeds it fails with IPOPT's status.
MAX_WALL_S = 240.0
#: Angle formulation: extra points per gap between collocation nodes where the joint torque is bounded.
DENSE_POINTS = 1
#: Angle formulation: the NLP boxes the joint-angle rate at +-RATE_CAP x its scale (the best sinusoid's peak
#: rate).  Not part of the physical problem: the pieces optima stay far inside it (the 32-piece internal turn
#: peaks at ~5 x the scale), and a result that reaches it warns.
RATE_CAP = 50.0
#: MUMPS settings of the phase NLPs' KKT solves: METIS ordering, no MC64 permutation/scaling (the NLP is
#: scaled already; the matching permutation breaks the interval-by-interval structure that METIS orders
#: well) and pivot tolerance 1e-4 (fewer iterative-refinement back-solves on the large meshes).  Measured
#: (CPU time per IPOPT iteration, default thrust NLP, same run): 8.8 / 34 ms at K = 40 / 160, against
#: 16-18 / 76 ms with MUMPS's defaults (IPOPT's pivot tolerance 1e-6: 8.8 / 43 ms).
MUMPS_OPTIONS = {"mumps_pivot_order": 5, "mumps_permuting_scaling": 0, "mumps_scaling": 0, "mumps_pivtol": 1e-4}


@dataclass(frozen=True, eq=False)
class Scales:
    """Magnitudes of the augmented states ``x``, algebraics ``z`` and the control ``c``."""

    x: np.ndarray
    z: np.ndarray
    c: float

    @classmethod
    def from_samples(cls, form: Formulation, samples: dict, c_scale: float) -> "Scales":
        """Max-abs of each variable over reference samples (floored relative to the largest)."""
        def mags(names):
            v = np.array([float(np.max(np.abs(samples[n]))) if n in samples else 0.0 for n in names])
            top = float(np.max(v)) if np.any(v > 0) else 1.0
            return np.where(v > 1e-14 * top, v, top)
        return cls(x=mags(form.names), z=mags(form.z_names), c=float(c_scale))


class PhaseNLP:
    """The NLP of (problem, formulation, P phases, m intervals per phase, degree d).

    Parameters
    ----------
    problem : GaitOCP
    form : Formulation
    phases, per_phase, degree : int
    grading : float
        Ratio of consecutive interval lengths inside a phase.
    scales : Scales
    ipopt : IpoptOptions
    kernels : dict, optional
        Shared by the NLPs of one search: the interval kernel (its rows and their derivatives, which depend
        on the formulation, the scales and the degree, not on the mesh) is built once per key and reused.
    """

    def __init__(self, problem, form: Formulation, phases: int, per_phase: int, degree: int, grading: float,
                 scales: Scales, ipopt, phase_controls: bool = True, kernels: dict | None = None) -> None:
        t0 = time.perf_counter()
        self.problem, self.form, self.scales = problem, form, scales
        self.scheme = CollocationScheme(degree, "radau")
        self.frac = graded_fractions(per_phase, grading)
        self.layout = PhaseLayout(phases, per_phase, degree, form.na, form.nz, left_algebraic=form.kind == "angle",
                                  phase_controls=phase_controls)
        #: longest phase allowed with controls per interval (no long intervals with switches inside)
        self.h_cap = 1.0 if phase_controls else min(1.0, 3.0 / phases)
        L = self.layout
        # Built from two row blocks (swimoc.ocp.assembly): one interval's rows, mapped over the K intervals,
        # and the rows and objective at the cycle's ends; each is differentiated once, on its own unknowns.
        # Rows and unknowns keep the layout's order (interval by interval, then the ends).
        dyn, lb_dyn, ub_dyn = self._dynamics({} if kernels is None else kernels)
        end, lb_end, ub_end = self._ends()
        nlp, derivs = assemble([dyn, end], L.n, 3)  # par: objective scale, thrust floor, tie-break weight
        self.lbw, self.ubw = self._bounds()
        self.lbg, self.ubg = np.concatenate([lb_dyn, lb_end]), np.concatenate([ub_dyn, ub_end])
        self.n_w, self.n_g = L.n, int(nlp["g"].numel())
        opts = dict(ipopt.casadi_options(), **derivs)
        opts["ipopt"].setdefault("max_wall_time", MAX_WALL_S)  # a stuck solve is reported, never a hang
        if opts["ipopt"].get("linear_solver") == "mumps":
            for k, v in MUMPS_OPTIONS.items():
                opts["ipopt"].setdefault(k, v)
        self.solver = ca.nlpsol("phase_ocp", "ipopt", nlp, opts)
        self._nlp_def, self._opts = nlp, opts
        self._warm_solver = None
        #: multipliers of every solution returned (keyed by its primal vector), for warm re-solves
        self._multipliers: dict = {}
        #: the joint-torque rows (angle formulation: the only rows bounded by -1 <= row <= 1)
        self._tau_rows = np.nonzero((self.lbg == -1.0) & (self.ubg == 1.0))[0] if form.kind == "angle" else []
        self.build_s = time.perf_counter() - t0

    # ------------------------------------------------------------------ pieces
    def _eq(self, expr, lo=0.0, hi=0.0) -> None:
        n = int(expr.numel())
        self._g.append(expr)
        self._lbg.append(np.full(n, lo))
        self._ubg.append(np.full(n, hi))

    def _scaled_functions(self):
        f, s = self.form, self.scales
        xh, zh, ch = ca.SX.sym("xh", f.na), ca.SX.sym("zh", f.nz), ca.SX.sym("ch")
        Sx, Sz = ca.DM(s.x), ca.DM(s.z)
        x, z, c = Sx * xh, Sz * zh, s.c * ch
        g = f.alg(x, z, c)
        # algebraic rows: divide by the row's size at unit scaled unknowns (reference Jacobian)
        Jz = ca.Function("jz", [xh, zh, ch], [ca.jacobian(g, zh)])
        ref = np.abs(np.array(Jz(np.zeros(f.na), np.zeros(f.nz), 0.0)))
        row = np.maximum(ref.max(axis=1), 1e-300)
        ode_h = ca.Function("ode_h", [xh, zh, ch], [f.ode(x, z, c) / Sx])
        alg_h = ca.Function("alg_h", [xh, zh, ch], [g / ca.DM(row)])
        tau_h = ca.Function("tau_h", [xh, zh, ch], [f.torque(x, z, c)])
        if f.kind == "angle":
            # the joint torque as a function of the state and the rate alone (the balances are affine in z):
            # the bound between the collocation points, on the collocation polynomial
            z_of = -ca.solve(ca.jacobian(g, zh), ca.substitute(g, zh, ca.DM.zeros(f.nz)))
            self._tau_x = ca.Function("tau_x", [xh, ch], [ca.substitute(f.torque(x, z, c), zh, z_of)])
        return ode_h, alg_h, tau_h

    def _collect(self):
        """Rows gathered by :meth:`_eq` since the last call: (expression, lower, upper)."""
        g = ca.vertcat(*self._g) if self._g else ca.SX(0, 1)
        lb = np.concatenate(self._lbg) if self._lbg else np.zeros(0)
        ub = np.concatenate(self._ubg) if self._ubg else np.zeros(0)
        self._g, self._lbg, self._ubg = [], [], []
        return g, lb, ub

    def _dynamics(self, kernels: dict):
        """The rows of every interval: one kernel (an SX function of one interval's unknowns, from
        :meth:`_interval`), repeated over the K intervals.  Returns the block and the rows' bounds."""
        ode_h, alg_h, tau_h = self._scaled_functions()
        self._tau_h = tau_h
        L, d, na, nz = self.layout, self.layout.degree, self.layout.na, self.layout.nz
        nz0 = nz if L.left_algebraic else 0
        s = self.scales
        key = ("interval", id(self.form), d, s.x.tobytes(), s.z.tobytes(), float(s.c), float(self.problem.tau_max))
        hit = kernels.get(key)
        if hit is None or hit[0] is not self.form:
            # one interval's unknowns: x_k, its stages X, Z, Z0, its control, its phase's duration, x_{k+1}
            xk, Xv, Zv = ca.SX.sym("xk", na), ca.SX.sym("X", na * d), ca.SX.sym("Z", nz * d)
            Z0k, uk, Hp = ca.SX.sym("Z0", nz0), ca.SX.sym("u"), ca.SX.sym("Hp")
            x_next, fr = ca.SX.sym("xn", na), ca.SX.sym("frac")
            Xk = [Xv[j * na:(j + 1) * na] for j in range(d)]
            Zk = [Zv[j * nz:(j + 1) * nz] for j in range(d)]
            self._g, self._lbg, self._ubg = [], [], []
            self._interval(ode_h, alg_h, tau_h, xk, Xk, Zk, Z0k if nz0 else None, uk, Hp * fr, x_next)
            rows, lb, ub = self._collect()
            kern = Kernel(ca.vertcat(xk, Xv, Zv, Z0k, uk, Hp, x_next), fr, ca.SX.sym("par", 3), rows)
            hit = kernels[key] = (self.form, kern, lb, ub)
        _, kern, lb, ub = hit
        K, o = L.K, L.offsets
        ks, ph = np.arange(K), L.phase_of()
        index = np.vstack([o["xs"] + ks[None, :] * na + np.arange(na)[:, None],
                           o["X"] + ks[None, :] * (na * d) + np.arange(na * d)[:, None],
                           o["Z"] + ks[None, :] * (nz * d) + np.arange(nz * d)[:, None],
                           o["Z0"] + ks[None, :] * nz0 + np.arange(nz0)[:, None],
                           (o["U"] + (ph if L.phase_controls else ks))[None, :],
                           (o["H"] + ph)[None, :],
                           o["xs"] + (ks[None, :] + 1) * na + np.arange(na)[:, None]])
        block = Block(kern, index, np.tile(self.frac, L.phases)[None, :])
        return block, np.tile(lb, K), np.tile(ub, K)

    def _interval(self, ode_h, alg_h, tau_h, xk, Xk, Zk, Z0k, uk, h, x_next) -> None:
        """The rows of one interval (collocation, continuity and, for the angle formulation, the torque
        bounds), through :meth:`_eq`; the same for every interval (``h``: its length).  Rows only: the kernel
        is shared by the NLPs of a search (per-NLP state belongs in :meth:`_scaled_functions`)."""
        d = self.layout.degree
        tb = self.problem.tau_max
        res, x_end = collocation_residuals(ode_h, alg_h, self.scheme, h, xk, Xk, Zk, [uk] * d)
        for r in res:
            self._eq(r)
        self._eq(x_next - x_end)
        if self.form.kind == "angle":
            # the joint torque at the stages and right after the interval's start (rate jump), and between
            # them on the collocation polynomial (DENSE_POINTS per gap): a path constraint
            self._eq(alg_h(xk, Z0k, uk))
            for tq in [tau_h(xk, Z0k, uk)] + [tau_h(Xk[j], Zk[j], uk) for j in range(d)]:
                self._eq(tq / tb, -1.0, 1.0)
            tn = self.scheme.tau
            gaps = [tn[j] + (tn[j + 1] - tn[j]) * (i + 1) / (DENSE_POINTS + 1)
                    for j in range(d) for i in range(DENSE_POINTS)]
            nodes = [xk] + list(Xk)
            for lj in self.scheme.lagrange(np.array(gaps)).T:
                xm = sum(float(lj[r]) * nodes[r] for r in range(d + 1))
                self._eq(self._tau_x(xm, uk) / tb, -1.0, 1.0)

    def _ends(self):
        """The rows and the objective that touch the cycle's ends (periodicity, anchors, thrust floor): one
        block of the first and last boundary states and the phase durations.  Returns it and its bounds."""
        L, na = self.layout, self.layout.na
        K, o = L.K, L.offsets
        x0, xK = ca.SX.sym("x0", na), ca.SX.sym("xK", na)
        Hs, ps = ca.SX.sym("H", L.phases), ca.SX.sym("par", 3)
        xs = [x0] + [None] * (K - 1) + [xK]  # only the ends enter
        H = [Hs[p] for p in range(L.phases)]
        self._g, self._lbg, self._ubg = [], [], []
        self._anchors(xs, H)
        f = self._objective(xs, H, ps)
        g, lb, ub = self._collect()
        index = np.concatenate([o["xs"] + np.arange(na), o["xs"] + K * na + np.arange(na),
                                o["H"] + np.arange(L.phases)])[:, None]
        block = Block(Kernel(ca.vertcat(x0, xK, Hs), ca.SX(0, 1), ps, g, f), index, np.zeros((0, 1)))
        return block, lb, ub

    def _anchors(self, xs, H) -> None:
        f, K = self.form, self.layout.K
        per = [i for i, p in enumerate(f.periodic) if p]
        self._eq(ca.vertcat(*[xs[K][i] - xs[0][i] for i in per]))
        self._eq(ca.sum1(ca.vertcat(*H)) - 1.0)
        pr = self.problem
        self.phi_anchor = pr.phi_anchor  # the registry's: 'start' bounds phi(0) = 0 (see _bounds)
        if self.phi_anchor == "mean":
            i = f.index("I_phi")  # a scaled row (the mean of phi is O(tau_bound): an unscaled row is ~0)
            self._eq(xs[K][i] - pr.phi_mean / float(self.scales.x[i]))
        if "I_alpha" in f.names:
            i = f.index("I_alpha")
            self._eq(xs[K][i] - pr.alpha_mean / float(self.scales.x[i]))

    def cycle_values(self, xs_end) -> CycleValues:
        """Cycle quantities from the end state (Q, quadratures start at 0; symbolic or numeric)."""
        f, S = self.form, self.scales.x
        pr = self.problem
        get = lambda n: xs_end[f.index(n)] * float(S[f.index(n)])  # noqa: E731
        dphi = get("phi") - (0.0 if self.phi_anchor == "start" else self._phi0) if pr.family.turns else 0.0
        return CycleValues(get("Qx"), get("Qy"), dphi, get("E"), tuple(float(a) for a in pr.axis()), pr.sense)

    def _objective(self, xs, H, par):
        pr = self.problem
        obj = get_objective(pr.objective)
        if pr.family.turns and self.phi_anchor == "mean":
            self._phi0 = xs[0][self.form.index("phi")] * float(self.scales.x[self.form.index("phi")])
        else:
            self._phi0 = 0.0
        q = self.cycle_values(xs[self.layout.K])
        J = obj.value(q)
        if pr.objective == "efficiency":
            self._eq(q.thrust / par[1] - 1.0, 0.0, np.inf)
        Hs = ca.vertcat(*H)
        tie = ca.sumsqr(Hs - ca.vertcat(Hs[1:], Hs[0])) * self.layout.phases
        self.quantities = ca.Function("quantities", [ca.vertcat(*xs[-1:]), ca.vertcat(*xs[:1])],
                                      [J, q.dQx, q.dQy, q.dphi, q.energy])
        return -J / par[0] + par[2] * tie

    def _bounds(self):
        L, f, pr, S = self.layout, self.form, self.problem, self.scales.x
        o = L.offsets
        lbw, ubw = np.full(L.n, -np.inf), np.full(L.n, np.inf)
        iu = o["U"] + np.arange(L.nu)
        if f.kind == "torque":
            lbw[iu], ubw[iu] = -1.0, 1.0
        else:
            # angle rate: a generous box (the torque bound is the real limit); a result whose rate reaches it
            # says so (swimoc.ocp.phase_result.assemble)
            lbw[iu], ubw[iu] = -RATE_CAP, RATE_CAP
        lbw[o["U"]] = 0.0            # time anchor: the control switches upwards at t = 0
        ubw[o["U"] + L.nu - 1] = 0.0
        ih = o["H"] + np.arange(L.phases)
        lbw[ih], ubw[ih] = MIN_PHASE, self.h_cap
        fix0 = ["Qx", "Qy"] + [n for n in f.names if n.startswith("I_") or n == "E"]
        if getattr(self, "phi_anchor", "") == "start":
            fix0.append("phi")
        for n in fix0:
            lbw[o["xs"] + f.index(n)] = ubw[o["xs"] + f.index(n)] = 0.0
        lim = {}
        if pr.angle_bound is not None:
            lim[pr.family.angle] = pr.angle_bound
        for n, v in lim.items():
            i = f.index(n)
            idx = L.state_index(i)
            lbw[idx], ubw[idx] = -v / S[i], v / S[i]
        return lbw, ubw

    # ------------------------------------------------------------------ solve
    def solve(self, w0: np.ndarray, obj_scale: float, min_thrust: float = 1.0, tie_break: float = 0.0,
              settle: bool = False, torque_factor: float = 1.0, warm: bool = False,
              settle_warm: bool = False, multipliers=None) -> RawSolution:
        """Run IPOPT from ``w0`` (clipped into the bounds); console output to stderr.

        ``settle``: first solve with the controls held at their guessed values
        (only the states and switch times move), then optimise everything
        from there; makes a
        warm start from another mesh consistent before IPOPT moves the
        controls.  ``torque_factor``: the joint-torque rows bounded by that
        fraction of the bound.  ``warm``: ``w0`` is a solution this NLP
        returned; re-solve from it and its multipliers (:meth:`_warm`).  ``settle_warm`` (with ``settle``):
        the second solve starts from the settled point *and its multipliers* (those of the rows; the
        controls' and durations' bound multipliers, which held them, set to zero), warm (:meth:`_warm`): a
        local step from the guess instead of a fresh interior-point path.  ``multipliers``: start warm from
        ``w0`` with these ``(lam_x, lam_g)`` (e.g. mapped from another NLP's solution).
        """
        lam = multipliers if multipliers is not None else (self.multipliers_of(w0) if warm else None)
        w0 = np.clip(np.asarray(w0, dtype=float).ravel(), self.lbw, self.ubw)
        par = np.array([obj_scale, min_thrust, tie_break], dtype=float)
        lbg, ubg = self.lbg, self.ubg
        if torque_factor != 1.0 and len(self._tau_rows):
            # the joint-torque rows bounded by torque_factor * tau_bound (angle formulation: backed off by
            # the excess the re-simulation found between the collocation points)
            lbg, ubg = lbg.copy(), ubg.copy()
            lbg[self._tau_rows], ubg[self._tau_rows] = -float(torque_factor), float(torque_factor)
        t0 = time.perf_counter()
        iters = 0
        if settle:
            o = self.layout.offsets
            lb, ub = self.lbw.copy(), self.ubw.copy()
            lb[o["U"]:o["H"]] = ub[o["U"]:o["H"]] = w0[o["U"]:o["H"]]
            with stdout_to_stderr():
                sol = self.solver(x0=w0, p=par, lbx=lb, ubx=ub, lbg=lbg, ubg=ubg)
            iters += int(self.solver.stats().get("iter_count", 0))
            if str(self.solver.stats().get("return_status")) in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
                w0 = np.clip(np.array(sol["x"], dtype=float).ravel(), self.lbw, self.ubw)
                if settle_warm:
                    lx = np.array(sol["lam_x"], dtype=float).ravel()
                    lx[o["U"]:o["H"]] = 0.0
                    lx[o["H"]:] = np.where((self.lbw[o["H"]:] < w0[o["H"]:]) & (w0[o["H"]:] < self.ubw[o["H"]:]),
                                           0.0, lx[o["H"]:])
                    lam = (lx, np.array(sol["lam_g"], dtype=float).ravel())
        solver = self.solver
        with stdout_to_stderr():
            if lam is not None:
                solver = self._warm()
                sol = solver(x0=w0, p=par, lbx=self.lbw, ubx=self.ubw, lbg=lbg, ubg=ubg, lam_x0=lam[0], lam_g0=lam[1])
            else:
                sol = solver(x0=w0, p=par, lbx=self.lbw, ubx=self.ubw, lbg=lbg, ubg=ubg)
        wall = time.perf_counter() - t0
        st = dict(solver.stats())
        st["iter_count"] = int(st.get("iter_count", -1)) + iters
        w = np.array(sol["x"], dtype=float).ravel()
        g = np.array(sol["g"], dtype=float).ravel()
        viol = float(max(np.max(np.maximum(lbg - g, 0.0), initial=0.0),
                         np.max(np.maximum(g - ubg, 0.0), initial=0.0)))
        status = str(st.get("return_status", "unknown"))
        ok = status in ("Solve_Succeeded", "Solved_To_Acceptable_Level") and bool(np.all(np.isfinite(w)))
        if len(self._multipliers) > 32:
            self._multipliers.clear()
        self._multipliers[hash(w.tobytes())] = (np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel())
        return RawSolution(w=w, f=float(sol["f"]), g=g, success=ok, return_status=status,
                           iterations=int(st.get("iter_count", -1)), wall_s=wall, max_violation=viol)

    def multipliers_of(self, w: np.ndarray):
        """The multipliers ``(lam_x, lam_g)`` of a solution ``w`` this NLP returned (None if not kept)."""
        return self._multipliers.get(hash(np.asarray(w, dtype=float).ravel().tobytes()))

    def _warm(self):
        """The same NLP with IPOPT set up for a warm start from a solution and its multipliers (small barrier
        parameter, no push into the interior): a re-solve after a small change of the bounds stays with
        that optimum instead of wandering to another one."""
        if self._warm_solver is None:
            opts = {**self._opts, "ipopt": {**self._opts["ipopt"], "warm_start_init_point": "yes", "mu_init": 1e-7,
                                            "warm_start_bound_push": 1e-9, "warm_start_mult_bound_push": 1e-9,
                                            "warm_start_slack_bound_push": 1e-9, "bound_push": 1e-9,
                                            "bound_frac": 1e-9}}
            self._warm_solver = ca.nlpsol("phase_ocp_warm", "ipopt", self._nlp_def, opts)
        return self._warm_solver

    # ------------------------------------------------------------------ read-out
    def grid(self, H: np.ndarray) -> np.ndarray:
        """Interval boundaries ``t_0 = 0 .. t_K = 1`` for phase durations ``H``."""
        L = self.layout
        h = np.asarray(H)[L.phase_of()] * np.tile(self.frac, L.phases)
        return np.concatenate([[0.0], np.cumsum(h)])

    def values(self, w: np.ndarray) -> dict:
        """Objective and cycle quantities of a primal vector (physical units)."""
        xs, *_ = self.layout.split(np.asarray(w))
        out = self.quantities(xs[-1], xs[0])
        J, dqx, dqy, dphi, E = (float(v) for v in out)
        return {"objective": J, "dQ": np.array([dqx, dqy]), "dphi": dphi, "energy": E}

    def unscaled(self, w: np.ndarray) -> dict:
        """Time samples of every variable (boundaries and stages merged, sorted), physical units."""
        L, S = self.layout, self.scales
        xs, X, Z, Z0, U, H = L.split(np.asarray(w))
        if L.phase_controls:
            U = U[L.phase_of()]
        if self.form.kind == "torque":
            U = np.clip(U, -1.0, 1.0)  # IPOPT may relax a bound by ~1e-8: the stored torque keeps it exactly
        H = np.maximum(H, 0.0)
        H = H / H.sum()
        tg = self.grid(H)
        h = np.diff(tg)
        ts = tg[:-1, None] + h[:, None] * self.scheme.tau[None, 1:]
        t = np.concatenate([[0.0], ts.ravel()])
        x = np.vstack([xs[:1], X.reshape(-1, L.na)]) * S.x
        alg = self.form.model.dae.algebraic_solution() if self.form.kind == "torque" else None
        c = np.concatenate([[U[0]], np.repeat(U, L.degree)]) * S.c
        zst = Z.reshape(-1, L.nz) * S.z
        if alg is not None:
            nx = self.form.model.dae.nx
            z0 = alg(xs[0][:nx, None] * S.x[:nx, None], np.atleast_2d(U[0] * S.c))[:, 0]
        else:
            z0 = Z0[0] * S.z
        z = np.vstack([z0, zst])
        out = {n: x[:, i] for i, n in enumerate(self.form.names)}
        out.update({n: z[:, i] for i, n in enumerate(self.form.z_names)})
        out["control"] = c
        tq = self.form.torque.map(t.size)(x.T, z.T, c[None, :])
        out["tau"] = np.array(tq, dtype=float).ravel()
        return {"t": t, "samples": out, "edges": tg, "controls": U * S.c, "H": H}
