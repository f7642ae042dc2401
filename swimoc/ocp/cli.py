"""``swimoc optimize``: periodic gait optimisation from the command line.

::

    swimoc optimize {external,internal} [--objective {thrust,lateral,turn,efficiency}]
        [--rho R] [--eps E] [--torque-max T] [--phi-max P] [--alpha-max A]
        [--intervals K] [--degree d] [--nodes N] [--out DIR] [--json] ...

``--json`` prints exactly one JSON object on stdout (keys: ``success,
return_status, objective_value, dQ, dphi, torque_max, resimulated {dQ, dphi,
...}, first_order {dQ, dphi, ...}, baseline {dQ, dphi, gait, ...},
ratio_vs_baseline, iterations, wall_s`` and the rest of
:meth:`swimoc.ocp.OCPResult.to_dict`); IPOPT's log and progress go to stderr.
Exit status: 0 converged optimum, 1 failed solve (IPOPT failure,
infeasibility, trivial gait; IPOPT's status in the JSON and on stderr),
2 bad input (one line on stderr).

Defaults: external swimmer ``rho = 0.15, eps = 0.4`` and objective
``thrust``; internal swimmer ``rho = 0.2, eps = 0.7`` and objective ``turn``
(the paper's figures).  Without ``--torque-max`` the bound is the peak torque
of the reference sinusoid (external: ``phi = sin(2 pi t)``; internal:
``alpha = 0.3 + 0.8 sin(2 pi t)``), see :func:`reference_torque`.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from swimoc.registry import reference_torque  # noqa: F401  (moved to the registry; re-exported)

__all__ = ["add_optimize_parser", "run_optimize", "reference_torque", "DEFAULTS"]

#: Default (rho, eps, objective) per swimmer.
DEFAULTS = {"external": (0.15, 0.4, "thrust"), "internal": (0.2, 0.7, "turn")}


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def add_optimize_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``optimize`` subcommand to an argparse ``subparsers`` object (sets ``func=run_optimize``)."""
    p = subparsers.add_parser(
        "optimize", help="optimal periodic gait under a torque bound",
        description="Optimise the periodic torque of a swimmer (direct Radau collocation + IPOPT, multi-start), "
                    "compare with the best sinusoid, re-simulate and check against first-order theory.")
    p.add_argument("swimmer", choices=("external", "internal"))
    p.add_argument("--objective", choices=("thrust", "lateral", "turn", "efficiency"), default=None,
                   help="external: thrust | lateral | efficiency (default thrust); internal: turn | thrust | "
                        "efficiency (default turn)")
    p.add_argument("--rho", type=_number, default=None, help="cargo radius / tail length (default 0.15 / 0.2)")
    p.add_argument("--eps", type=_number, default=None, help="Machin number (default 0.4 / 0.7)")
    p.add_argument("--torque-max", type=_number, default=None,
                   help="bound on |tau~| (default: peak torque of the reference sinusoid)")
    p.add_argument("--phi-max", type=_number, default=None, help="external: bound on |phi|")
    p.add_argument("--phi-mean", type=_number, default=0.0, help="external: cycle mean of phi (default 0)")
    p.add_argument("--alpha-max", type=_number, default=None, help="internal: bound on |alpha| (< pi/2, default 1.2)")
    p.add_argument("--sense", type=int, choices=(1, -1), default=1,
                   help="lateral: +1 towards +e_perp; turn: +1 counter-clockwise (default +1)")
    p.add_argument("--min-thrust", type=_number, default=None, help="efficiency: thrust floor")
    p.add_argument("--ramp", type=_number, default=0.05,
                   help="shortest full torque swing as a fraction of the period (rate bound; default 0.05)")
    p.add_argument("--rate-penalty", type=_number, default=0.0, help="quadratic torque-rate penalty weight")
    p.add_argument("--intervals", type=int, default=40, help="collocation intervals (default 40)")
    p.add_argument("--degree", type=int, default=3, help="collocation degree (default 3)")
    p.add_argument("--scheme", choices=("radau", "legendre"), default="radau")
    p.add_argument("--nodes", type=int, default=8, help="tail modes in the optimisation (default 8)")
    p.add_argument("--start", default="auto", help="auto | sine | square1 | square2 | square3 | modulated | "
                                                    "continuation | ... (default auto)")
    p.add_argument("--print-level", type=int, default=0, help="IPOPT print level, to stderr (default 0)")
    p.add_argument("--max-iter", type=int, default=400, help="IPOPT iteration limit")
    p.add_argument("--out", type=Path, default=None, help="write optimal_gait.npz/.json, summary.json, figures")
    p.add_argument("--no-figures", action="store_true", help="with --out: skip the figures")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--verbose", action="store_true", help="progress messages on stderr")
    from swimoc.cli import add_swimmer_file_arg

    add_swimmer_file_arg(p)
    p.set_defaults(func=run_optimize)
    return p


class _BadInput(ValueError):
    pass


def _build(args):
    from swimoc.ocp import DirectCollocation, GaitOCP, IpoptOptions, TorqueRate
    from swimoc.ocp.problem import OBJECTIVES
    from swimoc.ocp.solve import START_NAMES
    from swimoc.params import Params

    rho0, eps0, obj0 = DEFAULTS[args.swimmer]
    rho = rho0 if args.rho is None else args.rho
    eps = eps0 if args.eps is None else args.eps
    objective = obj0 if args.objective is None else args.objective
    for name, v in (("rho", rho), ("eps", eps)):
        if not math.isfinite(v) or v <= 0:
            raise _BadInput(f"--{name} must be a finite number > 0, got {v!r}")
    if objective not in OBJECTIVES[args.swimmer]:
        raise _BadInput(f"--objective {objective} is not valid for the {args.swimmer} swimmer "
                        f"(choose {', '.join(OBJECTIVES[args.swimmer])})")
    if args.torque_max is not None and not (math.isfinite(args.torque_max) and args.torque_max > 0):
        raise _BadInput(f"--torque-max must be a finite number > 0, got {args.torque_max!r}")
    if args.alpha_max is not None and not (0 < args.alpha_max < math.pi / 2):
        raise _BadInput(f"--alpha-max must be in (0, pi/2), got {args.alpha_max!r}")
    if args.swimmer == "external" and args.alpha_max is not None:
        raise _BadInput("--alpha-max applies to the internal swimmer only")
    if args.swimmer == "internal" and args.phi_max is not None:
        raise _BadInput("--phi-max applies to the external swimmer only")
    for name, upper in (("intervals", 5_000), ("nodes", 100), ("degree", 9), ("max_iter", 100_000)):
        v = getattr(args, name)
        if not 1 <= v <= upper:
            raise _BadInput(f"--{name.replace('_', '-')} must be in [1, {upper}], got {v}")
    if args.start not in START_NAMES:
        raise _BadInput(f"--start must be one of {', '.join(START_NAMES)}, got {args.start!r}")
    p = Params.paper(rho, eps)
    if getattr(args, "swimmer_file", None) is not None:
        if args.rho is not None or args.eps is not None:
            raise _BadInput(f"--swimmer fixes the physical parameters; drop --{'rho' if args.rho is not None else 'eps'}")
        from swimoc.units import DimensionalSwimmer

        p = DimensionalSwimmer.from_toml(args.swimmer_file).params
    tmax = args.torque_max if args.torque_max is not None else reference_torque(args.swimmer, p)
    problem = GaitOCP(swimmer=args.swimmer, params=p, objective=objective, tau_max=tmax, phi_max=args.phi_max,
                      alpha_max=args.alpha_max, phi_mean=args.phi_mean if args.swimmer == "external" else 0.0,
                      nodes=args.nodes, torque_rate=TorqueRate(ramp=args.ramp, penalty=args.rate_penalty),
                      sense=args.sense, min_thrust=args.min_thrust)
    if args.swimmer == "internal" and args.phi_mean != 0.0:
        raise _BadInput("--phi-mean applies to the external swimmer only")
    method = DirectCollocation(intervals=args.intervals, degree=args.degree, scheme=args.scheme,
                               ipopt=IpoptOptions(print_level=args.print_level, max_iter=args.max_iter))
    return problem, method


def _human(res) -> str:
    d = res.to_dict()
    pr = res.problem
    lines = [f"{pr.swimmer} swimmer, objective {pr.objective}: rho={pr.params.rho:g} eps={pr.params.eps:g} "
             f"|tau~| <= {pr.tau_max:.6g}; {res.method.intervals} intervals, degree {res.method.degree}, "
             f"{pr.nodes} modes",
             f"  status: {res.return_status} ({'success' if res.success else 'FAILED'}), {res.iterations} IPOPT "
             f"iterations, {res.wall_s:.2f} s, start {res.start_used or '-'}"]
    if res.success:
        b = d["baseline"]
        lines += [f"  objective {res.objective_value:.6g}; best sinusoid {b['objective']:.6g} "
                  f"({b['family']}); ratio {res.ratio_vs_baseline:.4f}",
                  f"  dQ = ({res.dQ[0]:+.6e}, {res.dQ[1]:+.6e})  dphi = {res.dphi:+.6e}",
                  f"  re-simulated objective {d['resimulated'].get('objective')} "
                  f"(error {d['resimulated'].get('objective_error')})",
                  f"  first order {d['first_order'].get('objective')} (ratio {d.get('first_order_ratio')})"]
        for w in res.warnings:
            lines.append(f"  WARNING: {w}")
    else:
        lines.append(f"  {res.message}")
    return "\n".join(lines)


def run_optimize(args) -> int:
    """Run ``swimoc optimize`` from parsed arguments; returns the exit status (0, 1 or 2)."""
    try:
        problem, method = _build(args)
    except ValueError as exc:
        from swimoc.cli import one_line

        print(f"swimoc: error: {one_line(exc)}", file=sys.stderr)
        return 2
    res = problem.solve(method, start=args.start, verbose=args.verbose)
    if args.out is not None:
        from swimoc.ocp.report import plot_result, save_result

        name = f"{problem.swimmer}_{problem.objective}"
        save_result(res, args.out, name)
        if res.success and not args.no_figures:
            plot_result(args.out)
    extra = {}
    if getattr(args, "swimmer_file", None) is not None:
        from swimoc.dimensional import dimensional_block, format_block
        from swimoc.units import DimensionalSwimmer

        sw = DimensionalSwimmer.from_toml(args.swimmer_file)
        extra = {"dimensional": dimensional_block(sw, res if res.success else None),
                 "swimmer_table": sw.to_table(), "dimensional_warnings": sw.validity_warnings()}
        for w in extra["dimensional_warnings"]:
            print(f"swimoc optimize: warning: {w}", file=sys.stderr)
    if args.json:
        from swimoc.provenance import provenance

        print(json.dumps({**res.to_dict(), **extra, "provenance": provenance()}, allow_nan=False))
    else:
        print(_human(res))
        if extra:
            print(format_block(extra["dimensional"]))
    if not res.success:
        from swimoc.cli import one_line

        print(f"swimoc: solver failed: {one_line(f'{res.return_status}: {res.message}')}", file=sys.stderr)
        return 1
    return 0
