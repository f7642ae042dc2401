"""Assembly of an :class:`~swimoc.ocp.result.OCPResult` from a phase-transcription solve."""

from __future__ import annotations

import time

import numpy as np

from swimoc.gaits import PeriodicSpline, PiecewiseConstant
from swimoc.ocp.checks import FirstOrderCheck
from swimoc.ocp.objectives import get_objective
from swimoc.ocp.result import OCPResult, model_phrase
from swimoc.ocp.shooting import cell_averaged, merge_pieces

__all__ = ["assemble", "failure", "problem_statement", "realisation"]


def problem_statement(problem, method, nlp=None) -> str:
    """One sentence saying exactly which problem was solved and how it was transcribed."""
    pr = problem
    what = {"thrust": "head-first displacement per cycle", "lateral": "lateral displacement per cycle",
            "turn": "net cargo rotation per cycle", "efficiency": "thrust per unit actuation work"}[pr.objective]
    fam = pr.family
    cons = [f"|tau~(t)| <= {pr.tau_max:.6g} ({fam.torque_name})"]
    if pr.angle_bound is not None:
        cons.append(f"|{fam.angle}| <= {pr.angle_bound:.4g}")
    if pr.alpha_mean is not None:
        cons.append(f"mean alpha = {pr.alpha_mean:.4g}")
    if pr.objective == "efficiency":
        cons.append("thrust >= the thrust floor")
    P = method.phases
    if method.formulation == "torque":
        drive = "open-loop torque, piecewise constant"
    elif method.phase_controls(problem):
        drive = (f"joint angle driven through its rate, piecewise constant on {P} pieces of free duration (a "
                 f"restricted control space: alpha(t) piecewise linear with at most {P} pieces; the convergence "
                 f"table over the pieces measures what it costs), joint torque computed and bounded at the "
                 f"collocation points and between them")
    else:
        drive = ("joint angle driven through its rate, piecewise constant on every interval, joint torque "
                 "computed and bounded at the collocation points and between them")
    modes = pr.nodes
    return (f"{pr.swimmer} swimmer{model_phrase(pr)}, rho={pr.params.rho:g}, eps={pr.params.eps:g}: maximise the "
            f"{what} subject to "
            f"{', '.join(cons)} and periodicity; no torque-rate limit and no regularisation. Transcription: "
            f"{drive} on {method.phases} phases of free duration (switches anywhere) x graded Radau intervals "
            f"(degree {method.degree}), {modes} tail modes; global search over {method.strokes} stroke families "
            f"and mixed starts; a local optimum of the discretised problem, the best of those found."
            + (f" The pieces were then continued by doubling up to {method.max_pieces} (every piece cut in two, "
               f"the previous optimum feasible, warm-started; stopped when a doubling gained less than "
               f"{method.pieces_rtol:g}): the convergence table's `pieces` rows, with the re-simulated objective "
               f"of each level." if method.max_pieces is not None else "")
            + (" Lateral: the problem with the torque bound alone has no optimum (its value grows as the torque-rate"
               f" limit vanishes, results/external_lateral/bandwidth.json); this optimum holds at most "
               f"{method.strokes} strokes, itself a bandwidth limit." if pr.objective == "lateral" else ""))


def realisation(problem, method, val, open_loop=None) -> str:
    """How the stored optimum must be realised (and whether it is stable that way)."""
    mu = np.abs(np.asarray(val.floquet_multipliers)) if len(val.floquet_multipliers) else np.zeros(1)
    lead = float(np.max(mu)) if mu.size else 0.0
    if method.formulation == "torque":
        s = (f"apply the open-loop torque tau~(t) of `gait` (piecewise constant; switch times in gait.edges). "
             f"Under it the periodic orbit is {'stable' if val.stable else 'UNSTABLE'} (largest non-neutral "
             f"Floquet multiplier |mu| = {lead:.4g}")
        s += ")." if val.stable else ("): open loop it drifts away; realise it with feedback, e.g. a servo on the "
                                     "joint angle alpha(t) (the angle formulation).")
        return s
    s = (f"drive the joint angle alpha(t) of `gait` with a servo (position control); the joint torque it then "
         f"needs stays within the bound. With an ideal servo (alpha prescribed exactly) the tail and cargo are "
         f"{'stable' if val.stable else 'UNSTABLE'} (largest Floquet multiplier of the tail modes |mu| = {lead:.4g}; "
         f"alpha itself is prescribed, multiplier 1 by construction). A finite-gain servo's loop is not analysed "
         f"here.")
    if open_loop is None or open_loop.get("stable") is None:
        return s + " Under the open-loop joint torque the same orbit need not be stable (not analysed)."
    ol = open_loop
    return s + (f" Under the open-loop joint torque (the servo's joint torque tau~(t) applied as a fixed signal, "
                f"without feedback) the orbit is "
                f"{'stable' if ol['stable'] else 'UNSTABLE'} (largest Floquet multiplier |mu| = {ol['leading']:.4g}"
                + (")." if ol["stable"] else "): it must be realised with the servo."))


def open_loop_stability(problem, val, edges, rates) -> dict | None:
    """Floquet stability of an angle-formulation optimum under its open-loop joint torque.

    The servo orbit is also a periodic orbit of the torque drive under the joint torque it needs; its
    multipliers under that torque applied open loop are the eigenvalues of the torque drive's monodromy
    linearised along the servo orbit (:class:`~swimoc.ocp.open_loop.OpenLoopLinearisation`: one period of
    the servo orbit from the re-simulated state, CVODES at the re-simulation's tolerance, with the torque
    drive's variational equation at the servo's exact joint torque).  ``periodicity_residual``,
    ``dphi_difference`` (relative) and ``alpha_drift`` say how closely that period reproduces the
    re-simulated orbit.  None if the re-simulation has no orbit.

    Parameters
    ----------
    problem : GaitOCP
    val : Validation
        The re-simulation (its ``orbit`` and ``modes``).
    edges, rates : arrays
        The optimum's piece boundaries and joint-angle rates (``PhaseNLP.unscaled``).
    """
    from swimoc.ocp.open_loop import OpenLoopLinearisation
    from swimoc.ocp.shooting import Shooting

    orb = getattr(val, "orbit", None)
    if orb is None:
        return None
    tr = orb.trajectory
    x0 = {n: float(tr.x[i, 0]) for i, n in enumerate(tr.x_names)}
    x0.update({n: float(tr.u[i, 0]) for i, n in enumerate(tr.u_names)})
    scale = {n: max(float(np.max(np.abs(tr.x[i]))), 1e-12) for i, n in enumerate(tr.x_names)}
    scale["alpha"] = max(float(np.max(np.abs(tr.u[list(tr.u_names).index("alpha")]))), 1e-12)
    rates = np.asarray(rates, float)
    try:
        sh = Shooting(problem, "angle", val.modes, scale, max(float(np.max(np.abs(rates))), 1e-12))
        lin = OpenLoopLinearisation(sh)
        res = lin.period(edges, rates, x0)
    except Exception as exc:  # noqa: BLE001 - reported, never an answer
        return {"stable": None, "floquet_multipliers": [], "leading": None, "status": f"failed: {exc}"}
    mu = np.asarray(res["floquet_multipliers"], complex)
    ref = abs(val.dphi) if abs(val.dphi) > 0 else 1.0
    dphi = float(res["x_end"]["phi"] - res["x_start"]["phi"])
    return {"stable": bool(res["stable"]), "leading": float(np.max(np.abs(mu))) if mu.size else None,
            "floquet_multipliers": [[float(m.real), float(m.imag)] for m in mu],
            "dphi": dphi, "dphi_difference": float(abs(dphi - val.dphi) / ref),
            "alpha_drift": float(abs(res["x_end"]["alpha"] - res["x_start"]["alpha"])),
            "periodicity_residual": float(res["periodicity_residual"]),
            "note": "the open-loop torque is the servo's exact joint torque (its fast response right after every "
                    "rate switch included), so the period reproduces the servo orbit (periodicity_residual, "
                    "dphi_difference); the multipliers are those of the torque drive linearised along it",
            "method": f"monodromy of the torque drive linearised along the servo orbit (one period, CVODES rtol "
                      f"{sh.rtol:g} with the variational equation, {val.modes} modes, {res['pieces']} pieces of "
                      f"constant joint-angle rate) under the servo's joint torque"}


def _first_order(problem, gait, samples, t):
    from swimoc.ocp.validate import first_order

    try:
        if isinstance(gait, PiecewiseConstant):
            gait = cell_averaged(gait)
        return first_order(problem, gait, samples, t)
    except (ValueError, RuntimeError) as exc:
        return FirstOrderCheck(status=f"first-order theory not applicable: {exc}")


def _rate_cap_warning(nlp, rates) -> list[str]:
    """A warning (in a list; empty if none) when the optimum's joint-angle rate reaches the box the NLP put on
    it (:data:`~swimoc.ocp.phase_nlp.RATE_CAP`, read off the NLP's own bounds), a bound the physical problem
    does not have."""
    o = nlp.layout.offsets
    box = float(np.max(nlp.ubw[o["U"]:o["H"]]))  # in units of the rate scale (the best sinusoid's peak rate)
    cap = box * float(nlp.scales.c)
    peak = float(np.max(np.abs(rates))) if np.size(rates) else 0.0
    if peak < (1.0 - 1e-3) * cap:
        return []
    return [f"the joint-angle rate reached the NLP's box |alphadot| <= {cap:.4g} ({box:g} x the "
            f"best sinusoid's peak rate), which is not part of the physical problem: the optimum may lie beyond it"]


def assemble(problem, method, best, baseline, cands, table, val, scale, t_all, torque_factor: float = 1.0,
             notes: tuple = (), limit_estimate=None) -> OCPResult:
    """The result of a solved phase NLP (success requires the re-simulation checks).

    ``notes``: warnings of the search itself (e.g. an unconverged continuation over the pieces), carried
    into ``warnings`` and the message.  ``limit_estimate``: the continuation's
    :class:`~swimoc.ocp.extrapolation.LimitEstimate` over the pieces (or None), carried into the result.

    ``torque_factor`` < 1: the NLP's joint-torque rows were backed off to that fraction of the bound so that
    the re-simulated torque holds the bound between the collocation points (said in ``problem_solved``).
    """
    nlp, w = best.nlp, best.w
    v = nlp.values(w)
    u = nlp.unscaled(w)
    t, smp = u["t"], u["samples"]
    e, c = merge_pieces(u["edges"], u["controls"])
    open_loop = None
    if method.formulation == "torque":
        gait = PiecewiseConstant(e, c)
        fo = _first_order(problem, gait, smp, t)
    else:
        tg = u["edges"]
        ag = np.interp(tg, t, smp["alpha"])
        gait = PeriodicSpline(tg[:-1], ag[:-1], degree=1)
        fo = FirstOrderCheck(status="angle formulation: see the torque formulation's first-order check")
        open_loop = open_loop_stability(problem, val, u["edges"], u["controls"]) if np.isfinite(val.objective) \
            else None
    warns, status, success = list(notes), best.return_status, True
    if method.formulation == "angle":
        warns.extend(_rate_cap_warning(nlp, u["controls"]))
    if val.status:
        warns.append(val.status)
    if not np.isfinite(val.objective):
        success, status = False, "resimulation_failed"
    elif val.bound_excess > 1e-3 or val.angle_excess > 1e-3:
        success, status = False, "bound_violated"
        warns.append(f"the re-simulated orbit exceeds a bound: torque by {val.bound_excess:.3g}, angle by "
                     f"{val.angle_excess:.3g} (relative)")
    elif not val.ok:
        success, status = False, "resimulation_mismatch"
        warns.append(f"re-simulation disagrees by {val.objective_error:.3g}")
    mesh_err = abs(table[-1].objective - table[-2].objective) if len(table) >= 2 else float("nan")
    if val.stable is False and method.formulation == "torque":
        warns.append("the optimum is an unstable periodic orbit under its open-loop torque (see realisation)")
    J = v["objective"]
    ratio = J / baseline.objective if baseline is not None and baseline.objective else float("nan")
    msg = "converged" if success else "failed validation"
    if warns:
        msg += "; " + "; ".join(warns)
    bound = None
    if get_objective(problem.objective).displacement:  # a displacement: the first-order bound where one is known
        bound = problem.family.theory(problem.params).thrust_bound(problem.tau_max)
    fo = fo.compared_with(val.objective)
    res = OCPResult(
        problem=problem, method=method, success=success, return_status=status, message=msg,
        iterations=int(sum(x.iterations for x in cands)), wall_s=time.perf_counter() - t_all, objective_value=J,
        dQ=v["dQ"], dphi=v["dphi"], energy=v["energy"], torque_max=float(np.max(np.abs(smp["tau"]))), t=t,
        samples=smp, knots=u["edges"], tau_knots=u["controls"], rates=np.zeros(0), baseline=baseline,
        ratio_vs_baseline=float(ratio), resimulated=val, first_order=fo, leading_order_bound=bound,
        start_used=best.start, starts=tuple(cands), nlp_size={"variables": nlp.n_w, "constraints": nlp.n_g,
                                                             "intervals": nlp.layout.K, "phases": nlp.layout.phases},
        warnings=tuple(warns), objective_scale=scale, torque_gait=gait, convergence=tuple(table),
        formulation=method.formulation, problem_solved=problem_statement(problem, method) + (
            f" The NLP's joint-torque rows were held to {torque_factor:.5f} x the bound so that the re-simulated "
            f"torque holds the bound between the collocation points." if torque_factor != 1.0 else ""),
        realisation=realisation(problem, method, val, open_loop), stable=val.stable,
        floquet_multipliers=tuple(val.floquet_multipliers), open_loop=open_loop, limit_estimate=limit_estimate)
    object.__setattr__(res, "_mesh_error", mesh_err)
    return res


def failure(problem, method, status, message, baseline, cands, t_all) -> OCPResult:
    """A failed solve (no gait)."""
    empty = np.zeros(0)
    return OCPResult(problem=problem, method=method, success=False, return_status=status, message=message,
                     iterations=int(sum(c.iterations for c in cands)), wall_s=time.perf_counter() - t_all,
                     objective_value=float("nan"), dQ=np.full(2, np.nan), dphi=float("nan"), energy=float("nan"),
                     torque_max=float("nan"), t=empty, samples={}, knots=empty, tau_knots=empty, rates=empty,
                     baseline=baseline, starts=tuple(cands), formulation=method.formulation,
                     problem_solved=problem_statement(problem, method))
