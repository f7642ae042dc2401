"""The bandwidth-limited headline of a problem without an unregularised optimum (external lateral steering).

``problems/external_lateral_bandwidth.py`` stores the objective against the
actuator torque-rate limit (``bandwidth.json``: ramp, K, objective, re-simulated
objective, iterations).  :func:`attach_bandwidth` makes that study the
convergence table of the headline optimum (solved at one stated limit) and
states the problem exactly: the bandwidth-limited problem, and the measured
evidence that the torque bound alone has no optimum.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from swimoc.ocp.records import ConvergenceRow
from swimoc.products.store import read_json

__all__ = ["attach_bandwidth", "bandwidth_rows", "bandwidth_statement", "BANDWIDTH_TAG"]

#: The words of :func:`bandwidth_statement` that mark a stored result as the bandwidth-limited problem
#: (read by :func:`swimoc.products.ocp_table.table_row`).
BANDWIDTH_TAG = "BANDWIDTH-LIMITED"


def bandwidth_rows(study: dict, modes: int) -> tuple[ConvergenceRow, ...]:
    """The study's successful rows as convergence rows (regularisation ``'ramp R (actuator)'``)."""
    return tuple(ConvergenceRow(f"ramp {r['ramp']:g} (actuator)", int(modes), 0, int(r["intervals"]),
                                float(r["objective"]), int(r["iterations"]))
                 for r in study["rows"] if r.get("success"))


def bandwidth_statement(problem, method, study: dict, source: str) -> str:
    """One paragraph: the bandwidth-limited problem solved, and the measured growth without the limit."""
    pr = problem
    tr = pr.rate_limit
    ok = [r for r in study["rows"] if r.get("success")]
    growth = (ok[-1]["objective"] / ok[-2]["objective"] - 1.0) if len(ok) >= 2 else float("nan")
    trend = ", ".join(f"{r['ramp']:g}: {r['objective']:.4g}" for r in ok)
    verdict = ("keeps growing at every step" if study.get("unregularised_well_posed") is False
               else "does not grow at every step (see the study)")
    return (f"{pr.swimmer} swimmer, rho={pr.params.rho:g}, eps={pr.params.eps:g}: the {BANDWIDTH_TAG} lateral "
            f"problem: maximise the lateral displacement per cycle subject to |tau~(t)| <= {pr.tau_max:.6g}, the "
            f"stated actuator torque-rate limit (a full swing takes >= {tr.ramp:g} of the period, "
            f"|dtau~/dt| <= {tr.rate_max(pr.tau_max):.4g}) and periodicity; torque-rate collocation "
            f"(K={getattr(method, 'intervals', '?')}, degree {getattr(method, 'degree', '?')}), {pr.nodes} tail "
            f"modes; a local optimum of the discretised problem, the best of the starts tried. Without the rate "
            f"limit the problem has no optimum: its value {verdict} as the limit vanishes with the mesh refined "
            f"(ramp: objective {trend}; last step {100 * growth:+.1f} %; {source}), so only a stated "
            f"bandwidth is a well-posed problem.")


def attach_bandwidth(res, path: str | Path, source: str = "results/external_lateral/bandwidth.json"):
    """``res`` with the stored bandwidth study as its convergence table and the exact problem statement.

    Parameters
    ----------
    res : OCPResult
        The headline optimum, solved with a stated ``TorqueRate(ramp)``.
    path : path
        The study's ``bandwidth.json``.
    source : str
        How the statement names the study.

    Returns
    -------
    OCPResult
        Unchanged (a warning added) if the study is missing, or if the result has no rate limit.
    """
    p = Path(path)
    if res.problem.rate_limit.ramp is None:
        return res
    if not p.exists():
        return replace(res, warnings=tuple(res.warnings) + (f"no bandwidth study at {p}: run "
                                                            "problems/external_lateral_bandwidth.py",))
    study = read_json(p)
    return replace(res, convergence=bandwidth_rows(study, res.problem.nodes),
                   problem_solved=bandwidth_statement(res.problem, res.method, study, source))
