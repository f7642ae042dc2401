"""Evaluator ``optimal``: torque-bounded optimal gaits (needs :mod:`swimoc.ocp`).

Each point solves ``GaitOCP(swimmer, params, objective, tau_max, nodes).solve(
DirectCollocation(intervals, degree), start=...)`` and stores the objective,
the displacement and rotation of the optimum, its peak torque, the best
sinusoid's objective and the gain ``ratio_vs_baseline`` (optimal over the best
sinusoid under the same torque bound), the optimal torque gait (a gait spec)
and IPOPT's return status.

Warm start.  Points are solved in order along ``[ocp].warm_start_axis`` (one
chunk = one line).  ``[ocp].warm_start``:

``"solution"``  the neighbour's optimum (its re-simulated orbit interpolated
                onto this point's NLP) is solved as the extra start ``'warm'``
                beside the starts of ``[ocp].start``; the best optimum wins, so
                the line follows a branch of optima where it stays best;

``"start"``     the start *name* that won for the neighbour is tried alone
                first (one NLP instead of the multi-start), ``[ocp].start`` only
                if it fails: fast, but it can settle in a poorer local optimum
                (external thrust at eps = 0.1, tau_max = 5: gain 1.10 where the
                multi-start finds about 2.1);

``"none"``      every point from ``[ocp].start``.

``[ocp].method = "phase"`` solves the physical problem (``|tau~| <= tau_max``
and nothing else) by :class:`~swimoc.ocp.options.PhaseCollocation`
(``strokes``, ``per_phase``; its own global search, so no warm start).  Along
each line the point is compared with its neighbour at the smaller bound:
``opt_monotone`` / ``gain_monotone`` are 1 where the objective / gain did not
decrease, 0 where it did, and ``opt_note`` says by how much (more torque never
hurts the objective; the gain may fall because the best sinusoid gains too).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

__all__ = ["check_available", "solve_point"]


def check_available(defn=None) -> None:
    """Raise ValueError if :mod:`swimoc.ocp` is missing, or if ``defn``'s OCP settings are not valid for it."""
    try:
        from swimoc.ocp import GaitOCP  # noqa: F401
        from swimoc.ocp.solve import START_NAMES
    except ImportError:
        raise ValueError("evaluator 'optimal' needs swimoc.ocp (GaitOCP), which is not available") from None
    if defn is None:
        return
    objectives = [defn.ocp.objective] if defn.ocp.objective is not None else list(defn.axis("objective").values)
    from swimoc.registry import swimmer

    valid = swimmer(defn.swimmer).objectives
    for obj in objectives:
        if obj not in valid:
            raise ValueError(f"atlas definition: [ocp].objective: {obj!r} is not valid for the {defn.swimmer} "
                             f"swimmer; choose one of {', '.join(valid)}")
    if defn.ocp.start not in START_NAMES:
        raise ValueError(f"atlas definition: [ocp].start: must be one of {', '.join(START_NAMES)}; "
                         f"got {defn.ocp.start!r}")


def solve_point(defn, point: Mapping[str, Any], warm):
    """Solve the optimal-control problem of one point.

    Parameters
    ----------
    defn : SweepDefinition
    point : mapping
        The point's parameters (``rho``, ``eps``, ``rf_over_L``, ``tau_max``, ``objective``, ...).
    warm : str, OCPResult or None
        The previous point on the line: the start that won for it
        (``warm_start = "start"``) or its result (``"solution"``).

    Returns
    -------
    (dict, dict, str)
        Float outputs, string outputs, and what to pass on to the next point.

    Raises
    ------
    swimoc.atlas.point.PointFailure
        ``solver_failed`` with IPOPT's return status if no start converged.
    """
    from swimoc.atlas.point import PointFailure, make_params
    from swimoc.ocp import DirectCollocation, GaitOCP

    p = make_params(point)
    if defn.ocp.method == "phase":
        return _solve_phase(defn, point, p, warm)
    ocp = GaitOCP(swimmer=defn.swimmer, params=p, objective=point["objective"], tau_max=point["tau_max"],
                  nodes=defn.resolution.nodes)
    method = DirectCollocation(intervals=defn.ocp.intervals, degree=defn.ocp.degree)
    tried = []
    res = None
    mode = defn.ocp.warm_start
    use_warm = mode == "start" and isinstance(warm, str) and warm != defn.ocp.start
    warm_result = warm if mode == "solution" and not isinstance(warm, str) else None
    for start in ([warm] if use_warm else []) + [defn.ocp.start]:
        try:
            res = ocp.solve(method, start=start, warm=warm_result)
        except ValueError as exc:  # e.g. a start this problem cannot use: fall back to the next
            tried.append(f"{start}: {exc}")
            continue
        tried.append(f"{start}: {res.return_status}")
        if res.success:
            break
    if res is None or not res.success:
        raise PointFailure("solver_failed", "no start converged (" + "; ".join(tried) + ")"
                            + (f": {res.message}" if res is not None else ""))
    vals, strings = _record(res, point, warm)
    # pass on the winning start; 'sine+refined' (re-solved on a refined mesh) started as 'sine'
    from swimoc.ocp.solve import START_NAMES

    if mode == "solution":
        return vals, strings, res
    winner = str(res.start_used or "").split("+")[0]
    return vals, strings, (winner if winner in START_NAMES and winner != "auto" else None)


def _previous(warm):
    """(tau_max, objective, gain) of the previous point on the line, or None."""
    if isinstance(warm, dict):
        return warm.get("tau_max"), warm.get("objective"), warm.get("gain")
    if warm is not None and hasattr(warm, "objective_value"):
        return float(warm.problem.tau_max), float(warm.objective_value), float(warm.ratio_vs_baseline)
    return None


def _record(res, point, warm) -> tuple[dict, dict]:
    """The atlas variables (numbers, strings) of one OCP result, with its monotonicity along the line."""
    base = getattr(res.baseline, "objective", math.nan)
    vals = {
        "opt_objective": float(res.objective_value),
        "opt_dQ_x": float(res.dQ[0]),
        "opt_dQ_y": float(res.dQ[1]),
        "opt_dphi": float(res.dphi),
        "opt_torque_max": float(res.torque_max),
        "opt_baseline": float(base) if base is not None else math.nan,
        "gain": float(res.ratio_vs_baseline),
        "opt_resim_objective": float(res.resimulated.get("objective", math.nan)),
    }
    vals.update(_monotone(point, vals, warm))
    strings = {"opt_gait": res.gait.spec(), "opt_return_status": str(res.return_status),
               "opt_start": str(res.start_used), "opt_problem": str(res.problem_solved), "opt_note": _note(vals)}
    return vals, strings


def _monotone(point, vals, warm) -> dict:
    """``opt_monotone``, ``gain_monotone`` against the previous point on the line (NaN if none)."""
    prev = _previous(warm)
    out = {"opt_monotone": math.nan, "gain_monotone": math.nan, "_prev_objective": math.nan, "_prev_gain": math.nan}
    if prev is None or prev[0] is None or not prev[0] < float(point["tau_max"]):
        return out
    out["_prev_objective"], out["_prev_gain"] = float(prev[1]), float(prev[2])
    out["opt_monotone"] = float(vals["opt_objective"] >= prev[1])
    out["gain_monotone"] = float(vals["gain"] >= prev[2])
    return out


def _note(vals) -> str:
    """Say why a point is not monotone along its line; pops the helper keys of :func:`_monotone`."""
    po, pg = vals.pop("_prev_objective", math.nan), vals.pop("_prev_gain", math.nan)
    notes = []
    if vals.get("opt_monotone") == 0.0:
        notes.append(f"objective {vals['opt_objective']:.6g} < {po:.6g} at the smaller bound: a poorer local "
                     "optimum (the neighbour's gait is feasible here)")
    if vals.get("gain_monotone") == 0.0:
        notes.append(f"gain {vals['gain']:.4g} < {pg:.4g} at the smaller bound"
                     + ("" if vals.get("opt_monotone") == 0.0 else
                        ": the objective grew, the best sinusoid grew faster"))
    return "; ".join(notes)


def _solve_phase(defn, point, p, warm):
    """One point by the physical default (:class:`~swimoc.ocp.options.PhaseCollocation`)."""
    from swimoc.atlas.point import PointFailure
    from swimoc.ocp import GaitOCP
    from swimoc.ocp.options import PhaseCollocation

    ocp = GaitOCP(swimmer=defn.swimmer, params=p, objective=point["objective"], tau_max=point["tau_max"],
                  nodes=defn.resolution.nodes)
    method = PhaseCollocation(strokes=defn.ocp.strokes, per_phase=defn.ocp.per_phase, degree=defn.ocp.degree)
    res = ocp.solve(method)
    if not res.success:
        raise PointFailure("solver_failed", f"{res.return_status}: {res.message}")
    vals, strings = _record(res, point, warm)
    nxt = {"tau_max": float(point["tau_max"]), "objective": vals["opt_objective"], "gain": vals["gain"]}
    prev = _previous(warm)
    if prev is not None and prev[0] is not None and prev[0] < nxt["tau_max"]:
        # carry the best so far, so a dip is measured against the line's best, not just its last point
        nxt["objective"] = max(nxt["objective"], float(prev[1]))
        nxt["gain"] = max(nxt["gain"], float(prev[2]))
    return vals, strings, nxt
