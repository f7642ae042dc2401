"""The physical problem of a smooth optimum: the torque-rate transcription with no rate limit, mesh-refined.

Where the optimal torque is smooth (the external swimmer's **efficiency**,
thrust per actuation work: its optimum trades amplitude for stroke rate and
never switches), no regularisation is needed: the torque-rate collocation of
:mod:`swimoc.ocp.solve` is solved with ``TorqueRate(ramp=None)`` (the torque
is a continuous piecewise-linear function of time, its rate unbounded, so the
only constraint is ``|tau~| <= tau_max``) on a sequence of meshes
``K_1 < K_2 < ...``, each level warm-started from the last.  The result is
the finest level, with its convergence table (regularisation 'none', K,
objective, peak torque rate) and the measured relative change of the last
step, which must be below :data:`CONVERGED_RTOL`; the peak torque rate must
stay bounded as the mesh is refined (a chattering optimum's grows like K).

This is a restriction of the control space only by the mesh (continuous
piecewise-linear torques on K intervals), which vanishes as K grows; it is
*not* the phase transcription (:class:`~swimoc.ocp.options.PhaseCollocation`),
whose piecewise-constant efficiency NLP disagreed with its own re-simulation
by ~45 % (0.0041 against 0.0028) at rho = 0.15, eps = 0.4.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from swimoc.ocp.options import DirectCollocation, IpoptOptions, TorqueRate
from swimoc.ocp.records import ConvergenceRow

__all__ = ["MeshContinuation", "solve_unregularised", "CONVERGED_RTOL", "RATE_GROWTH_MAX"]

#: Relative change of the objective over the last mesh doubling below which the limit counts as converged.
CONVERGED_RTOL = 2e-3
#: Peak torque rate may grow at most by this factor per mesh doubling (a chattering optimum's doubles).
RATE_GROWTH_MAX = 1.5


@dataclass(frozen=True)
class MeshContinuation:
    """Mesh sequence of :func:`solve_unregularised`.

    Parameters
    ----------
    intervals : tuple of int
        Increasing collocation intervals K of the levels (each warm-started from the last).
    degree : int
        Radau degree.
    ipopt : IpoptOptions
        IPOPT controls of every level.
    """

    intervals: tuple[int, ...] = (20, 40, 80)
    degree: int = 3
    ipopt: IpoptOptions = IpoptOptions()

    def __post_init__(self) -> None:
        ks = tuple(int(k) for k in self.intervals)
        if not ks or any(k < 4 for k in ks) or any(b <= a for a, b in zip(ks, ks[1:])):
            raise ValueError(f"intervals must be increasing integers >= 4, got {self.intervals!r}")
        object.__setattr__(self, "intervals", ks)

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"kind": "mesh_continuation", "intervals": list(self.intervals), "degree": self.degree,
                "torque_rate": None, "ipopt": self.ipopt.to_dict() if hasattr(self.ipopt, "to_dict") else None}


def _peak_rate(res) -> float:
    r = np.asarray(res.rates, dtype=float)
    return float(np.max(np.abs(r))) if r.size else float("nan")


def statement(problem, method: DirectCollocation, table) -> str:
    """One sentence: the physical problem, how it was transcribed, and how it converged."""
    pr = problem
    last = table[-1]
    change = (abs(last.objective - table[-2].objective) / abs(last.objective)) if len(table) > 1 else float("nan")
    return (f"{pr.swimmer} swimmer, rho={pr.params.rho:g}, eps={pr.params.eps:g}: maximise {pr.objective} "
            f"subject to |tau~(t)| <= {pr.tau_max:.6g}"
            + (", thrust >= the thrust floor" if pr.objective == "efficiency" else "")
            + " and periodicity; no torque-rate limit and no regularisation (physical). Transcription: torque-rate"
            f" Radau collocation (degree {method.degree}) with the rate unbounded, continuous piecewise-linear "
            f"torque, {pr.nodes} tail modes, meshes K = {', '.join(str(r.intervals) for r in table)} warm-started "
            f"(relative change of the last doubling {change:.2g}); a local optimum of the discretised problem, "
            "the best of the starts tried.")


def solve_unregularised(problem, continuation: MeshContinuation | None = None, verbose: bool = False):
    """Solve ``problem`` without any torque-rate limit by mesh continuation (see module docs).

    Parameters
    ----------
    problem : GaitOCP
        Its ``torque_rate`` must be None.
    continuation : MeshContinuation, optional
        The meshes (default K = 20, 40, 80).
    verbose : bool
        Progress on stderr.

    Returns
    -------
    OCPResult
        The finest level's optimum with ``convergence`` (rows: regularisation 'none', modes, K, objective,
        iterations), ``problem_solved``; ``success`` False (``'not_converged'``) if the objective changed
        by more than :data:`CONVERGED_RTOL` in the last doubling or the peak torque rate kept growing.
    """
    from swimoc.ocp.solve import START_NAMES, solve_ocp

    if problem.torque_rate is not None:
        raise ValueError("solve_unregularised solves the problem without a torque-rate limit; torque_rate must be None")
    cont = MeshContinuation() if continuation is None else continuation
    free = replace(problem, torque_rate=TorqueRate(ramp=None))
    t0 = time.perf_counter()
    table, rates, prev, res, first = [], [], None, None, "auto"
    iters = 0
    for K in cont.intervals:
        method = DirectCollocation(intervals=K, degree=cont.degree, ipopt=cont.ipopt)
        # the first level runs every start; the finer ones the winner's start family plus the warm start
        res = solve_ocp(free, method, start=first, verbose=verbose, refine=False, warm=prev)
        iters += int(res.iterations)
        if not res.success:
            break
        if prev is None:
            won = str(res.start_used).split("+")[0]
            first = won if won in START_NAMES and won not in ("auto", "warm") else "auto"
        rates.append(_peak_rate(res))
        table.append(ConvergenceRow("none", problem.nodes, 0, K, float(res.objective_value), int(res.iterations),
                                    rates[-1]))
        prev = res
    if prev is None:
        return res
    res = prev
    method = DirectCollocation(intervals=table[-1].intervals, degree=cont.degree, ipopt=cont.ipopt)
    warns = list(res.warnings)
    ok, status = True, res.return_status
    if len(table) < len(cont.intervals):
        warns.append(f"mesh continuation stopped at K = {table[-1].intervals}: the next level failed")
    if len(table) >= 2:
        change = abs(table[-1].objective - table[-2].objective) / abs(table[-1].objective)
        growth = rates[-1] / rates[-2] if rates[-2] > 0 else float("inf")
        if change > CONVERGED_RTOL:
            ok, status = False, "not_converged"
            warns.append(f"the objective still changed by {change:.3g} (> {CONVERGED_RTOL:g}) in the last mesh "
                         "doubling: no converged optimum of the unregularised problem")
        if growth > RATE_GROWTH_MAX:
            ok, status = False, "not_converged"
            warns.append(f"the peak torque rate grew by {growth:.3g}x in the last mesh doubling (chattering): "
                         "the unregularised problem has no smooth optimum here")
    else:
        ok, status = False, "not_converged"
        warns.append("only one mesh level: convergence not measured")
    msg = ("converged" if ok else "failed the convergence check") + ("; " + "; ".join(warns) if warns else "")
    out = replace(res, success=bool(res.success and ok), return_status=status, message=msg, method=method,
                  convergence=tuple(table), warnings=tuple(warns), wall_s=time.perf_counter() - t0,
                  iterations=iters, problem_solved=statement(problem, method, table))
    return out
