"""The Markdown table of gait optimisations (``results/ocp_table.md``), from the stored ``summary.json`` files."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable

from swimoc.products.ocp_bandwidth import BANDWIDTH_TAG
from swimoc.products.store import read_json

__all__ = ["write_table", "table_row", "TABLE_COLUMNS", "PROBLEM_NAMES"]

#: Columns of :func:`write_table`.
TABLE_COLUMNS = ("problem", "objective", "optimal", "best sine", "ratio", "tau_max", "eps", "rho", "mesh",
                 "IPOPT it", "wall s", "NLP vars/cons", "resim err", "first-order ratio", "start", "stable",
                 "problem solved")

#: The optimisation problems with a script in ``problems/`` (and a row in ``results/ocp_table.md``).
PROBLEM_NAMES = ("external_thrust", "external_lateral", "external_efficiency", "internal_turn", "internal_thrust")


def _g(v, fmt: str = ".4g") -> str:
    return "–" if v is None else format(v, fmt)


def _solved(prob: dict, summary: dict | None = None) -> str:
    tr = prob.get("torque_rate")
    if not tr or tr.get("ramp") is None and not tr.get("penalty"):
        if (summary or {}).get("formulation") == "angle":
            amax = prob.get("alpha_max")
            bound = f", |alpha| <= {amax:g}" if amax is not None else ""
            return (f"physical: |tau~| <= bound{bound} only (angle formulation: servo-driven joint angle, "
                    "torque bounded)")
        return "physical: |tau~| <= bound only"
    if BANDWIDTH_TAG in str((summary or {}).get("problem_solved", "")):
        return (f"bandwidth limit (actuator): full swing >= {tr['ramp']:g} of the period; the bound alone has no "
                "optimum (convergence table)")
    return f"rate limit: full swing >= {tr['ramp']:g} of the period (actuator)"


def table_row(summary: dict) -> list[str]:
    """One Markdown table row (the cells of :data:`TABLE_COLUMNS`) from a ``summary.json`` dict."""
    prob = summary["problem"]
    m = summary["method"]
    base = summary.get("baseline") or {}
    rs = summary.get("resimulated") or {}
    size = summary.get("nlp_size") or {}
    K = size.get("intervals", m.get("intervals"))
    kind = "phases" if m.get("kind") == "phase_collocation" else "rate-limited"
    conv = summary.get("convergence") or []
    tr = prob.get("torque_rate") or {}
    if kind != "phases" and conv and tr.get("ramp") is None and all(r.get("regularisation") == "none" for r in conv):
        # the mesh continuation of a smooth physical optimum (no rate limit)
        kind = "unregularised"
        K = ",".join(str(r["intervals"]) for r in conv)
    if kind == "phases" and m.get("formulation") == "angle" and m.get("pieces"):
        kind = f"phases (angle, {m['pieces']} pieces)"
    mesh = f"{kind} K={K} d={m['degree']} {m.get('scheme', 'radau')}, N={prob['nodes']}"
    return [summary.get("name", f"{prob['swimmer']}_{prob['objective']}"), prob["objective"],
            _g(summary.get("objective_value")), _g(base.get("objective")), _g(summary.get("ratio_vs_baseline"), ".3f"),
            _g(prob["tau_max"]), _g(prob["params"]["eps"], "g"), _g(prob["params"]["rho"], "g"), mesh,
            str(summary.get("iterations", "–")), _g(summary.get("wall_s"), ".1f"),
            f"{size.get('variables', '–')}/{size.get('constraints', '–')}",
            _g(rs.get("objective_error"), ".2e"),
            "n/a" if summary.get("formulation") == "angle" and summary.get("first_order_ratio") is None
            else _g(summary.get("first_order_ratio"), ".3f"),
            summary.get("start_used", ""), _stable(summary), _solved(prob, summary)]


def _stable(summary: dict) -> str:
    """The *stable* cell: under the realising drive, and open loop where that is a servo."""
    cell = str(summary.get("stable", "–"))
    ol = summary.get("open_loop_stability")
    if summary.get("formulation") == "angle" and ol:
        lead = ol.get("leading")
        cell += f" (servo); open-loop torque: {ol.get('stable')}" + (f" (mu {lead:.4g})" if lead is not None else "")
    return cell


_PREAMBLE = [
    "* *optimal*, *best sine*: the objective per period (thrust, lateral: displacement in tail "
    "lengths; turn: rad; efficiency: thrust / actuation work, units 1/(xi_perp omega L^2)).",
    "* *best sine*: best sinusoidal ANGLE gait whose actual peak torque is <= tau_max (lateral: best "
    "velocity-modulated sinusoid with the same mean; internal: offset sinusoid), same tail modes "
    "(see `swimoc/ocp/baseline.py`). *ratio* = optimal / best sine.",
    "* *resim err*: relative objective error of the optimiser against the periodic orbit of the optimal "
    "torque at finer resolution (external: spectral, N+8 modes, 4096 samples; internal: collocation, "
    "N+4 modes, 2K intervals, degree d+1).",
    "* *first-order ratio*: first-order prediction / re-simulated objective (external: on "
    "phi0 = phi_in + T0^-1 int tau~; internal: on alpha0 from the leading-order joint torque; n/a: no "
    "first-order check for the angle formulation yet).",
    "* *problem solved*: `physical` = `|tau~| <= tau_max` and nothing else, by the switching-time "
    "transcription (`PhaseCollocation`, mesh `phases`, re-simulated by the spectral orbit of the exact "
    "piecewise-constant torque with 4 more modes; convergence table in `summary.json`) or, for a smooth "
    "optimum (external efficiency), by the torque-rate collocation with the rate unbounded on the meshes "
    "listed (mesh `unregularised K=...`, each warm-started, `swimoc.ocp.unregularised`); `rate limit` = an "
    "actuator torque-rate limit stated as part of the problem (`TorqueRate(ramp=0.05)`: a full swing takes "
    "5 % of the period), not the physical optimum; `bandwidth limit` = the same, for a problem whose torque "
    "bound alone has no optimum (external lateral: its convergence table is the objective against the "
    "limit, `results/external_lateral/bandwidth.json`).  *stable*: Floquet stability of the optimum's re-simulated "
    "orbit under the drive that realises it: its open-loop torque, or for the angle formulation an ideal "
    "servo on the joint angle, with the open-loop torque's verdict and leading multiplier beside it.",
]


def write_table(results_dir: str | Path, names: Iterable[str] = PROBLEM_NAMES, path: str | Path | None = None) -> Path:
    """Write the Markdown table of the optimisations ``names`` found under ``results_dir``.

    Parameters
    ----------
    results_dir : path
        Directory holding ``<name>/summary.json`` (missing names are skipped).
    names : iterable of str
        Rows, in order (default :data:`PROBLEM_NAMES`).
    path : path, optional
        The table file (default ``results_dir/ocp_table.md``).

    Returns
    -------
    Path
        The written table.  Failed solves and warnings are listed under *Notes*.
    """
    root = Path(results_dir)
    rows = []
    notes = []
    for n in names:
        f = root / n / "summary.json"
        if not f.exists():
            continue
        s = read_json(f)
        s.setdefault("name", n)
        rows.append(table_row(s))
        if s.get("warnings"):
            notes.append(f"* `{n}`: " + "; ".join(s["warnings"]))
        if not s.get("success"):
            notes.append(f"* `{n}`: FAILED ({s.get('return_status')}): {s.get('message')}")
    lines = ["# Optimal gaits vs the best sinusoid", "",
             "Generated by `problems/*.py` (swimoc.products.ocp_report.write_table) from "
             "`results/<name>/summary.json`.", "", *_PREAMBLE, "",
             "| " + " | ".join(TABLE_COLUMNS) + " |", "|" + "---|" * len(TABLE_COLUMNS)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    if notes:
        lines += ["", "Notes:", ""] + notes
    out = Path(path) if path is not None else root / "ocp_table.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return out
