"""Independent re-simulation of a piecewise-constant control: periodic shooting with CVODES.

The optimiser's control (the torque, or the joint-angle rate of the angle
formulation) is constant on pieces whose ends are the switch times, so the
orbit is integrated *exactly across* the switches: one adaptive stiff
integration (CVODES, BDF, tolerances 1e-10 on the scaled states) per piece,
with more tail modes than the optimiser used and the algebraic unknowns
eliminated in closed form (the balances are affine in them).  Newton on the
periodic states (``x(1) = x(0)``) with the exact monodromy matrix (the
variational equation integrated with the state, under the same tolerances)
gives the orbit, its cycle quantities and
its **Floquet multipliers** (eigenvalues of the monodromy on the periodic
states; only the block of the periodic states and the states they depend on
is integrated).  The angle formulation's Newton starts after one period of
the state alone: under the servo the tail relaxes within a period.  Neutral
directions are named: the external swimmer's orientation ``phi`` (multiplier
1 exactly: the dynamics do not depend on it).

:func:`orbit_stability` is the small stand-in for the solvers' Floquet
analysis (``OrbitResult.floquet_multipliers``) until that lands.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from swimoc.ocp.formulation import Formulation
from swimoc.ocp.objectives import CycleValues, get_objective

__all__ = ["Shooting", "ShootingOrbit", "merge_pieces", "cell_averaged", "orbit_stability", "shoot_cached"]

#: Output samples per piece (bound checks, stored orbit).
SAMPLES_PER_PIECE = 24


def merge_pieces(edges: np.ndarray, controls: np.ndarray, rtol: float = 1e-9):
    """Drop empty intervals and merge consecutive equal controls: ``(edges, values)`` of the pieces."""
    edges, controls = np.asarray(edges, float), np.asarray(controls, float)
    ok = np.diff(edges) > 1e-13
    left, vals = edges[:-1][ok], controls[ok]
    top = max(float(np.max(np.abs(vals))), 1e-300)
    keep = [0]
    for k in range(1, vals.size):
        if abs(vals[k] - vals[keep[-1]]) > rtol * top:
            keep.append(k)
    e = np.concatenate([left[keep], [1.0]])
    e[0] = 0.0
    return e, vals[keep]


def cell_averaged(gait, n: int = 4096, zero_mean: bool = True):
    """A piecewise-linear stand-in of a step gait, sampled on ``j / n``: its value at ``j / n`` is the exact
    average of the steps over the cell ``[(j - 1/2) / n, (j + 1/2) / n]``.

    Spectral methods sample a gait at ``j / n``; point samples of a step misplace each jump by up to a
    cell, and the sampled mean of a zero-mean torque is then off by ``~1/n`` of its peak, enough for the
    external swimmer to drift (no periodic orbit).  Cell averages keep every integral of the torque exact
    (``zero_mean``: minus the cycle mean, the optimiser's periodicity residual) and never exceed the steps'
    peak.

    Parameters
    ----------
    gait : PiecewiseConstant
    n : int
        Samples per period.
    zero_mean : bool
        Subtract the exact cycle mean.

    Returns
    -------
    PeriodicSpline
    """
    from swimoc.gaits import PeriodicSpline

    e, v = np.asarray(gait.edges, float), np.asarray(gait.values, float)
    cum = np.concatenate([[0.0], np.cumsum(np.diff(e) * v)])
    total = float(cum[-1])
    edges = (np.arange(n + 1) - 0.5) / n

    def prim(x):
        return np.interp(np.mod(x, 1.0), e, cum) + np.floor(x) * total
    avg = (prim(edges[1:]) - prim(edges[:-1])) * n
    if zero_mean:
        avg -= total
    return PeriodicSpline(np.arange(n) / n, avg, degree=1)


@dataclass(frozen=True, eq=False)
class ShootingOrbit:
    """A periodic orbit found by shooting (physical units)."""

    t: np.ndarray = field(repr=False)
    samples: dict = field(repr=False)
    dQ: np.ndarray
    dphi: float
    energy: float
    objective: float
    monodromy: np.ndarray = field(repr=False)  # d x(1) / d x(0), scaled states (shooting: nan outside Shooting.var)
    floquet_multipliers: np.ndarray
    neutral: dict
    stable: bool
    newton_iterations: int
    periodicity_residual: float
    torque_peak: float
    modes: int
    wall_s: float
    result: object = field(repr=False, default=None)


def to_orbit_result(orb: "ShootingOrbit", model) -> object:
    """An :class:`~swimoc.solvers.result.OrbitResult` holding a shooting orbit (for storage and figures)."""
    from swimoc.solvers.result import OrbitResult, Trajectory

    dae = model.dae
    t, smp = orb.t, orb.samples
    close = t[-1] >= 1.0
    sl = slice(0, -1) if close else slice(None)
    tt = t[sl]
    _, idx = np.unique(tt, return_index=True)
    tt = tt[idx]

    def col(n):
        return np.asarray(smp[n])[sl][idx]
    x = np.vstack([col(n) for n in dae.x_names])
    z = np.vstack([col(n) for n in dae.z_names])
    u = np.vstack([col(n) for n in dae.u_names])
    outs = dae.evaluate_outputs(x, z, u)
    traj = Trajectory(t=tt, x=x, z=z, u=u, outputs=outs, x_names=dae.x_names, z_names=dae.z_names,
                      u_names=dae.u_names)
    tq = col("tau")
    return OrbitResult(dQ=np.asarray(orb.dQ, float), dphi=float(orb.dphi), trajectory=traj, torque=tq,
                       torque_max=float(np.max(np.abs(tq))), method="shooting", discretisation={"modes": orb.modes},
                       residual=float(orb.periodicity_residual), convergence={}, model=model.describe(),
                       basis=getattr(model, "basis", None), wall_s=orb.wall_s)


def orbit_stability(monodromy: np.ndarray, periodic_idx, neutral_idx) -> tuple[np.ndarray, dict, bool]:
    """Floquet multipliers of the periodic states, the named neutral ones, and ``stable``.

    ``stable`` holds when every non-neutral multiplier has modulus < 1.
    """
    M = np.asarray(monodromy)
    act = [i for i in periodic_idx if i not in neutral_idx.values()]
    mu = np.linalg.eigvals(M[np.ix_(act, act)]) if act else np.zeros(0)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    neutral = {name: float(M[i, i]) for name, i in neutral_idx.items()}
    stable = bool(mu.size == 0 or np.max(np.abs(mu)) < 1.0)
    return mu, neutral, stable


def _dependence_closure(jac, start) -> list[int]:
    """The states ``start`` and every state their right-hand sides depend on, recursively (sorted):
    ``jac`` is the Jacobian of the right-hand side (its sparsity pattern is used)."""
    sp = jac.sparsity()
    rows, cols = sp.get_triplet()
    deps: dict[int, set] = {}
    for r, c in zip(rows, cols):
        deps.setdefault(int(r), set()).add(int(c))
    out, todo = set(start), list(start)
    while todo:
        for j in deps.get(todo.pop(), ()):
            if j not in out:
                out.add(j)
                todo.append(j)
    return sorted(out)


class Shooting:
    """Shooting re-simulation of ``problem`` in formulation ``kind`` with ``modes`` tail modes."""

    def __init__(self, problem, kind: str, modes: int, x_scale: dict, c_scale: float, rtol: float = 1e-10) -> None:
        self.problem = problem
        form = Formulation.build(problem, kind, modes)
        self.form, self.modes = form, modes
        na, nz = form.na, form.nz
        S = np.array([x_scale.get(n, max(x_scale.values())) for n in form.names])
        self.S = S
        xh, ch, h = ca.SX.sym("xh", na), ca.SX.sym("ch"), ca.SX.sym("h")
        c = float(c_scale) * ch
        x = ca.DM(S) * xh
        zs = ca.SX.sym("z", nz)
        g = form.alg(x, zs, c)
        Jz = ca.jacobian(g, zs)
        z_expr = -ca.solve(Jz, ca.substitute(g, zs, ca.DM.zeros(nz)))
        rhs = ca.substitute(form.ode(x, zs, c), zs, z_expr) / ca.DM(S)
        self.z_of = ca.Function("z_of", [xh, ch], [z_expr])
        tau_expr = ca.substitute(form.torque(x, zs, c), zs, z_expr)
        self.tau_of = ca.Function("tau_of", [xh, ch], [tau_expr])
        self._sym = (xh, ch, h, x, rhs, tau_expr)  # for swimoc.ocp.open_loop
        self.rtol = float(rtol)
        grid = list(np.linspace(0.0, 1.0, SAMPLES_PER_PIECE + 1)[1:])
        opts = {"abstol": rtol, "reltol": rtol, "max_num_steps": 200000}
        # the state and its variational equation Phi' = (df/dx) Phi, Phi(0) = I, as one ODE: Phi at the
        # piece's end is the piece's exact Jacobian (a third of the cost of the integrator's own forward
        # sensitivities, measured; both under the same tolerances).  Only the block of the periodic states
        # and of every state their dynamics depend on (``var``, closed under that dependence: the swimmer's
        # equations do not involve its position, orientation or the quadratures) is integrated: the Newton
        # step and the Floquet multipliers need no other entry
        f = h * rhs
        per = [i for i, p in enumerate(form.periodic) if p]
        var = _dependence_closure(ca.jacobian(rhs, xh), per)
        self.var = var
        nv = len(var)
        xv = ca.vertcat(*[xh[i] for i in var])
        Phi = ca.SX.sym("Phi", nv, nv)
        F = ca.integrator("piece", "cvodes", {"x": ca.vertcat(xh, ca.vec(Phi)), "p": ca.vertcat(ch, h),
                                              "ode": ca.vertcat(f, ca.vec(ca.mtimes(ca.jacobian(f[var], xv), Phi)))},
                          0.0, grid, opts)
        X0, P = ca.MX.sym("x0", na), ca.MX.sym("p", 2)
        out = F(x0=ca.vertcat(X0, ca.vec(ca.DM.eye(nv))), p=P)["xf"]
        self.step = ca.Function("step", [X0, P], [out[:na, :], ca.reshape(out[na:, -1], nv, nv)])
        self.c_scale = float(c_scale)
        # the angle formulation's servo loop (alpha prescribed) relaxes the tail within a period (multipliers
        # ~1e-20 and smaller): one period of the state alone (a tenth of the cost of one with its variational
        # equation) from the optimiser's guess lands on the orbit, and the Newton needs one period fewer
        self.relax = None
        if kind == "angle":
            R = ca.integrator("relax", "cvodes", {"x": xh, "p": ca.vertcat(ch, h), "ode": f}, 0.0, 1.0, opts)
            self.relax = ca.Function("relax", [X0, P], [R(x0=X0, p=P)["xf"]])
        # a periodic phi (the clamped tail's beat angle): a rotation of the swimmer is a neutral direction
        self.neutral = {"orientation (phi)": form.index("phi")} if not problem.family.turns else {}
        if kind == "angle":
            # the servo prescribes alpha(t) (alpha(1) = alpha(0) is a property of the control, its monodromy
            # entry is 1 exactly): not a dynamic state of the closed loop, so neither solved for nor a multiplier
            self.neutral["joint angle alpha (prescribed by the servo)"] = form.index("alpha")
        self.periodic = per
        self.newton = [i for i in per if i not in self.neutral.values()]

    def _period(self, x0h, pieces):
        """One period: end state, monodromy (scaled states; the entries outside the ``var`` block are nan:
        not integrated), sample times and samples."""
        e, v = pieces
        x = x0h.copy()
        Mv = np.eye(len(self.var))
        ts, xsamp = [0.0], [x.copy()]
        for k in range(v.size):
            h = e[k + 1] - e[k]
            xf, J = self.step(x, [v[k] / self.c_scale, h])
            xf = np.array(xf)
            Mv = np.array(J) @ Mv
            ts += list(e[k] + h * np.linspace(0, 1, SAMPLES_PER_PIECE + 1)[1:])
            xsamp += list(xf.T)
            x = xf[:, -1].copy()
        M = np.full((x.size, x.size), np.nan)
        M[np.ix_(self.var, self.var)] = Mv
        return x, M, np.array(ts), np.array(xsamp)

    def orbit(self, edges, controls, x0: dict, max_newton: int = 12, tol: float = 1e-11) -> ShootingOrbit:
        """The periodic orbit under the piecewise-constant control, from the optimiser's initial state ``x0``
        (angle formulation: first carried through one period of the state alone, which the servo loop's
        relaxation brings onto the orbit; then Newton with the monodromy)."""
        t0 = time.perf_counter()
        form, S = self.form, self.S
        pieces = merge_pieces(edges, controls)
        x = np.array([x0.get(n, 0.0) for n in form.names], dtype=float) / S
        for n in ("Qx", "Qy", "I_phi", "I_alpha", "E"):
            if n in form.names:
                x[form.index(n)] = 0.0
        if self.problem.phi_anchor == "start":
            x[form.index("phi")] = 0.0
        nw = self.newton
        if self.relax is not None:
            xr = x.copy()
            for k in range(pieces[1].size):
                xr = np.array(self.relax(xr, [pieces[1][k] / self.c_scale, pieces[0][k + 1] - pieces[0][k]]),
                              dtype=float).ravel()
            if np.all(np.isfinite(xr[nw])):
                x[nw] = xr[nw]
        res = math.inf
        it = 0
        for it in range(1, max_newton + 1):
            xe, M, ts, xsm = self._period(x, pieces)
            r = xe[nw] - x[nw]
            res = float(np.max(np.abs(r)))
            if res < tol:
                break
            A = M[np.ix_(nw, nw)] - np.eye(len(nw))
            x[nw] -= np.linalg.solve(A, r)
        xs_phys = xsm * S
        smp = {n: xs_phys[:, i] for i, n in enumerate(form.names)}
        cvals = np.concatenate([[pieces[1][0]]] + [np.full(SAMPLES_PER_PIECE, v) for v in pieces[1]])
        tau = np.array(self.tau_of.map(ts.size)(xsm.T, cvals[None, :] / self.c_scale)).ravel()
        zz = np.array(self.z_of.map(ts.size)(xsm.T, cvals[None, :] / self.c_scale))
        for i, n in enumerate(form.z_names):
            smp[n] = zz[i]
        smp["tau"], smp["control"] = tau, cvals
        if form.kind == "angle":
            smp["alphadot"] = cvals
        pr = self.problem
        end = xs_phys[-1]
        dq = np.array([end[form.index("Qx")], end[form.index("Qy")]])
        dphi = float(end[form.index("phi")] - xs_phys[0, form.index("phi")]) if pr.family.turns else 0.0
        if pr.phi_anchor == "mean":
            rot = pr.phi_mean - float(end[form.index("I_phi")])
            c, s = math.cos(rot), math.sin(rot)
            dq = np.array([c * dq[0] - s * dq[1], s * dq[0] + c * dq[1]])
        energy = float(end[form.index("E")])
        q = CycleValues(dq[0], dq[1], dphi, energy, tuple(float(a) for a in pr.axis()), pr.sense)
        J = float(get_objective(pr.objective).value(q))
        mu, neutral, stable = orbit_stability(M, self.periodic, self.neutral)
        orb = ShootingOrbit(t=ts, samples=smp, dQ=dq, dphi=dphi, energy=energy, objective=J, monodromy=M,
                            floquet_multipliers=mu, neutral=neutral, stable=stable, newton_iterations=it,
                            periodicity_residual=res, torque_peak=float(np.max(np.abs(tau))), modes=self.modes,
                            wall_s=time.perf_counter() - t0)
        try:
            result = to_orbit_result(orb, form.model)
        except (KeyError, ValueError):
            result = None
        return ShootingOrbit(**{**orb.__dict__, "result": result})


def shoot_cached(shooters: dict, problem, nlp, modes: int, u: dict, max_newton: int = 12, tol: float = 1e-11):
    """The shooting orbit of a candidate's control ``u`` (``nlp.unscaled``) with ``modes`` tail modes.

    ``shooters`` is the search's: one :class:`Shooting` per (formulation, modes), built
    with the first NLP's scales (every level shares them), and every orbit found, by its control: the
    ranking, the warm starts and the validation ask for the same control at the same modes, and an orbit
    already periodic to ``tol`` is returned instead of integrated again (a looser one is the next Newton
    start)."""
    key = (nlp.form.kind, int(modes))
    if key not in shooters:
        xscale = {n: float(s) for n, s in zip(nlp.form.names, nlp.scales.x)}
        shooters[key] = Shooting(problem, key[0], key[1], xscale, nlp.scales.c)
    e, v = np.asarray(u["edges"], float), np.asarray(u["controls"], float)
    okey = ("orbit",) + key + (e.tobytes(), v.tobytes())
    hit = shooters.get(okey)
    if hit is not None and hit.periodicity_residual < tol:
        return hit
    src = hit.samples if hit is not None else u["samples"]
    orb = shooters[key].orbit(e, v, {n: float(np.asarray(val)[0]) for n, val in src.items()},
                              max_newton=max_newton, tol=tol)
    if hit is None or orb.periodicity_residual < hit.periodicity_residual:
        shooters[okey] = orb
    return orb
