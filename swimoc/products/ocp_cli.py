"""``swimoc optimize``: periodic gait optimisation from the command line (products layer: it stores and draws).

::

    swimoc optimize {external,internal} [--objective {thrust,lateral,turn,efficiency}]
        [--rho R] [--eps E] [--tau-bound T] [--phi-max P] [--alpha-max A]
        [--per-phase m] [--strokes M] [--pieces P] [--max-pieces P] [--formulation {torque,angle}] [--ramp R --intervals K]
        [--degree d] [--modes N] [--out DIR] [--json] ...

Default: the physical problem ``|tau~| <= tau_bound`` and nothing else, solved by the switching-time
transcription (:class:`~swimoc.ocp.options.PhaseCollocation`) with its global search.  ``--ramp``
states an actuator torque-rate limit instead (the older :class:`~swimoc.ocp.options.DirectCollocation`).

``--json`` prints exactly one JSON object on stdout (keys: ``success,
return_status, objective_value, dQ, dphi, torque_max, resimulated {dQ, dphi,
...}, first_order {dQ, dphi, ...}, baseline {dQ, dphi, gait, ...},
ratio_vs_baseline, iterations, wall_s``, ``limit_estimate`` (with ``--max-pieces``: the limit over the
pieces extrapolated from the measured rate, ``{limit, error, ratio, order, ratios, asymptotic, levels}``,
or null) and the rest of :meth:`swimoc.ocp.OCPResult.to_dict`); IPOPT's log and progress go to stderr.
Exit status: 0 converged optimum, 1 failed solve (IPOPT failure,
infeasibility, trivial gait; IPOPT's status in the JSON and on stderr),
2 bad input (one line on stderr).

Defaults come from the swimmer registry (:mod:`swimoc.registry`): the
family's ``paper_params`` and first objective -- external swimmer ``rho =
0.15, eps = 0.4`` and objective ``thrust``; internal swimmer ``rho = 0.2, eps
= 0.7`` and objective ``turn`` (the paper's figures).  Without
``--tau-bound`` the bound is the peak torque of the family's reference
sinusoid (external: ``phi = sin(2 pi t)``; internal: ``alpha = 0.3 + 0.8
sin(2 pi t)``), see :func:`swimoc.registry.reference_torque`.

This module was ``swimoc.ocp.cli`` (kept as a deprecated alias): it writes
results through :mod:`swimoc.products.ocp_report`, so it sits above the
optimiser, which does not import the products layer.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from swimoc.cli_common import add_swimmer_file_arg, one_line
from swimoc.registry import all_objectives, reference_torque, swimmer, swimmer_names

__all__ = ["add_optimize_parser", "run_optimize", "defaults", "DEFAULTS"]


def defaults(name: str) -> tuple[float, float, str]:
    """Default ``(rho, eps, objective)`` of swimmer family ``name`` (its paper parameters, first objective)."""
    fam = swimmer(name)
    return (*fam.paper_params, fam.default_objective)


#: Default ``(rho, eps, objective)`` per swimmer registered at import (use :func:`defaults` for later ones).
DEFAULTS = {n: defaults(n) for n in swimmer_names()}


def _angle_users(angle: str) -> str:
    return ", ".join(n for n in swimmer_names() if swimmer(n).angle == angle) or "no"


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
    p.add_argument("swimmer", choices=swimmer_names())
    p.add_argument("--objective", choices=all_objectives(), default=None,
                   help="; ".join(f"{n}: {' | '.join(swimmer(n).objectives)} (default {swimmer(n).default_objective})"
                                  for n in swimmer_names()))
    p.add_argument("--rho", type=_number, default=None,
                   help="cargo radius / tail length (default " + " / ".join(f"{swimmer(n).paper_params[0]:g}"
                                                                            for n in swimmer_names()) + ")")
    p.add_argument("--eps", type=_number, default=None,
                   help="Machin number (default " + " / ".join(f"{swimmer(n).paper_params[1]:g}"
                                                               for n in swimmer_names()) + ")")
    p.add_argument("--tau-bound", "--torque-max", dest="torque_max", type=_number, default=None,
                   help="bound on |tau~| (default: peak torque of the reference sinusoid); --torque-max is the "
                        "old name")
    p.add_argument("--phi-max", type=_number, default=None, help="external: bound on |phi|")
    p.add_argument("--phi-mean", type=_number, default=0.0, help="external: cycle mean of phi (default 0)")
    p.add_argument("--alpha-max", type=_number, default=None, help="internal: bound on |alpha| (< pi/2, default 1.2)")
    p.add_argument("--sense", type=int, choices=(1, -1), default=1,
                   help="lateral: +1 towards +e_perp; turn: +1 counter-clockwise (default +1)")
    p.add_argument("--min-thrust", type=_number, default=None, help="efficiency: thrust floor")
    p.add_argument("--ramp", type=_number, default=None,
                   help="actuator torque-rate limit: shortest full torque swing as a fraction of the period. "
                        "Default: none (the physical problem |tau~| <= tau_bound only, phase transcription)")
    p.add_argument("--rate-penalty", type=_number, default=0.0,
                   help="with --ramp: quadratic torque-rate penalty weight")
    p.add_argument("--intervals", type=int, default=40, help="with --ramp: collocation intervals (default 40); a smooth physical objective "
                   "(external efficiency): the meshes K/2, K, 2K")
    p.add_argument("--per-phase", type=int, default=None,
                   help="physical problem: Radau intervals per phase of the switching-time transcription "
                        "(default 6; internal swimmer 4)")
    p.add_argument("--strokes", type=int, default=None,
                   help="physical problem: stroke families 1..M (default 4; internal swimmer 3)")
    p.add_argument("--pieces", type=int, default=None,
                   help="physical problem: pieces of constant control per period (default 2 x strokes; internal "
                        "swimmer 12: the joint-angle rate on 12 pieces of free duration)")
    p.add_argument("--max-pieces", type=int, default=None,
                   help="physical problem: continue the optimum over the pieces by doubling them up to this many "
                        "(every piece cut in two, warm-started; the result reports the limit extrapolated from the "
                        "measured rate; default: the family's, internal swimmer 48; none for the torque "
                        "formulation); 0: none (the search's pieces, stated as a restricted control space)")
    p.add_argument("--formulation", choices=("torque", "angle"), default=None,
                   help="physical problem: 'torque' (open-loop torque; the external default) or 'angle' "
                        "(joint angle driven through its rate, joint torque bounded; the internal default)")
    p.add_argument("--degree", type=int, default=3, help="collocation degree (default 3)")
    p.add_argument("--scheme", choices=("radau", "legendre"), default="radau")
    p.add_argument("--modes", "--nodes", dest="nodes", type=int, default=4,
                   help="tail modes in the optimisation (default 4; --nodes is the old name)")
    p.add_argument("--start", default="auto", help="with --ramp: auto | sine | square1 | square2 | square3 | "
                                                    "modulated | continuation | ... (default auto)")
    p.add_argument("--model", choices=("linear", "nonlinear"), default="linear",
                   help="swimmer model: linear (the paper's small-deflection tail, default) or nonlinear "
                        "(geometrically nonlinear tail); optimisation and re-simulation both use it")
    p.add_argument("--print-level", type=int, default=0, help="IPOPT print level, to stderr (default 0)")
    p.add_argument("--max-iter", type=int, default=None,
                   help="IPOPT iteration limit (default 300, internal swimmer 600 / 400 with --ramp)")
    p.add_argument("--out", type=Path, default=None, help="write optimal_gait.npz/.json, summary.json, figures")
    p.add_argument("--no-figures", action="store_true", help="with --out: skip the figures")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--verbose", action="store_true", help="progress messages on stderr")
    add_swimmer_file_arg(p)
    p.set_defaults(func=run_optimize)
    return p


class _BadInput(ValueError):
    pass


def _build(args):
    from swimoc.ocp import DirectCollocation, GaitOCP, IpoptOptions, TorqueRate
    from swimoc.ocp.options import PhaseCollocation
    from swimoc.ocp.solve import START_NAMES
    from swimoc.params import Params

    fam = swimmer(args.swimmer)
    rho0, eps0, obj0 = defaults(args.swimmer)
    rho = rho0 if args.rho is None else args.rho
    eps = eps0 if args.eps is None else args.eps
    objective = obj0 if args.objective is None else args.objective
    for name, v in (("rho", rho), ("eps", eps)):
        if not math.isfinite(v) or v <= 0:
            raise _BadInput(f"--{name} must be a finite number > 0, got {v!r}")
    if objective not in fam.objectives:
        raise _BadInput(f"--objective {objective} is not valid for the {args.swimmer} swimmer "
                        f"(choose {', '.join(fam.objectives)})")
    if args.torque_max is not None and not (math.isfinite(args.torque_max) and args.torque_max > 0):
        raise _BadInput(f"--torque-max must be a finite number > 0, got {args.torque_max!r}")
    if args.alpha_max is not None and not (0 < args.alpha_max < math.pi / 2):
        raise _BadInput(f"--alpha-max must be in (0, pi/2), got {args.alpha_max!r}")
    if fam.angle != "alpha" and args.alpha_max is not None:
        raise _BadInput(f"--alpha-max applies to the {_angle_users('alpha')} swimmer only")
    if fam.angle != "phi" and args.phi_max is not None:
        raise _BadInput(f"--phi-max applies to the {_angle_users('phi')} swimmer only")
    for name, upper in (("intervals", 5_000), ("nodes", 100), ("degree", 9), ("max_iter", 100_000)):
        v = getattr(args, name)
        if v is not None and not 1 <= v <= upper:
            raise _BadInput(f"--{name.replace('_', '-')} must be in [1, {upper}], got {v}")
    if args.start not in START_NAMES:
        raise _BadInput(f"--start must be one of {', '.join(START_NAMES)}, got {args.start!r}")
    physical = dict(fam.ocp_physical_method)
    formulation = args.formulation or physical.get("formulation", "torque")
    if args.formulation not in (None, "torque") and args.ramp is not None:
        raise _BadInput(f"--formulation {args.formulation} is a formulation of the physical problem (phase "
                        "transcription); drop --ramp")
    if args.formulation not in (None, "torque") and args.start != "auto":
        raise _BadInput(f"--formulation {args.formulation} runs its own global search; drop --start")
    if args.ramp is None and objective not in fam.physical_objectives and args.formulation in (None, "torque"):
        # only the external thrust is solved on the physical default so far: say so
        print(f"swimoc optimize: note: {args.swimmer} {objective} is optimised with the actuator torque-rate "
              "limit ramp = 0.05 (the unregularised problem is not yet solved reliably there); the result "
              "states it", file=sys.stderr)
        args.ramp = 0.05
    if args.ramp is None and args.start != "auto":
        # a named start belongs to the rate-limited transcription: keep old command lines working, and say so
        print(f"swimoc optimize: note: --start {args.start} selects the torque-rate transcription with the "
              "actuator limit ramp = 0.05 (the physical problem runs its own global search; give --ramp to "
              "choose the limit)", file=sys.stderr)
        args.ramp = 0.05
    if args.ramp is not None and not (math.isfinite(args.ramp) and 0 < args.ramp <= 1):
        raise _BadInput(f"--ramp must be in (0, 1], got {args.ramp!r}")
    if formulation not in fam.ocp_formulations:
        users = ", ".join(n for n in swimmer_names() if formulation in swimmer(n).ocp_formulations)
        raise _BadInput(f"--formulation {formulation} applies to the {users} swimmer only")
    p = Params.paper(rho, eps)
    if getattr(args, "swimmer_file", None) is not None:
        if args.rho is not None or args.eps is not None:
            raise _BadInput(f"--swimmer fixes the physical parameters; drop --{'rho' if args.rho is not None else 'eps'}")
        from swimoc.units import DimensionalSwimmer

        p = DimensionalSwimmer.from_toml(args.swimmer_file).params
    tmax = args.torque_max if args.torque_max is not None else reference_torque(args.swimmer, p)
    problem = GaitOCP(swimmer=args.swimmer, params=p, objective=objective, tau_max=tmax, phi_max=args.phi_max,
                      alpha_max=args.alpha_max, phi_mean=args.phi_mean if fam.angle == "phi" else 0.0,
                      nodes=args.nodes,
                      torque_rate=None if args.ramp is None else TorqueRate(ramp=args.ramp, penalty=args.rate_penalty),
                      sense=args.sense, min_thrust=args.min_thrust, model=getattr(args, "model", "linear"))
    if fam.angle != "phi" and args.phi_mean != 0.0:
        raise _BadInput(f"--phi-mean applies to the {_angle_users('phi')} swimmer only")
    if args.ramp is None and objective in fam.smooth_objectives and formulation == "torque":
        # a smooth physical optimum (external efficiency): no rate limit, meshes K, 2K, 4K warm-started
        from swimoc.ocp.unregularised import MeshContinuation

        K = max(4, args.intervals // 2)
        method = MeshContinuation(intervals=(K, 2 * K, 4 * K), degree=args.degree,
                                  ipopt=IpoptOptions(print_level=args.print_level, max_iter=args.max_iter or 400))
    elif args.ramp is None:
        if args.formulation is not None and args.formulation != physical.get("formulation", "torque"):
            physical = {}  # another formulation than the family's default: PhaseCollocation's own defaults
        given = {"strokes": args.strokes, "per_phase": args.per_phase, "pieces": args.pieces}
        physical.update({k: v for k, v in given.items() if v is not None})
        mp = getattr(args, "max_pieces", None)
        if mp is not None:
            physical["max_pieces"] = None if mp == 0 else mp
        elif args.pieces is not None and physical.get("max_pieces") is not None:
            if physical["max_pieces"] < args.pieces:  # more pieces asked for than the default continuation reaches
                physical["max_pieces"] = None
        iters = args.max_iter or dict(physical.get("ipopt") or {}).get("max_iter", 300)
        physical.update(degree=args.degree, formulation=formulation,
                        ipopt=IpoptOptions(print_level=args.print_level, max_iter=iters))
        try:
            method = PhaseCollocation(**physical)
        except ValueError as exc:
            raise _BadInput(str(exc)) from None
    else:
        method = DirectCollocation(intervals=args.intervals, degree=args.degree, scheme=args.scheme,
                                   ipopt=IpoptOptions(print_level=args.print_level, max_iter=args.max_iter or 400))
    return problem, method


def _human(res) -> str:
    d = res.to_dict()
    pr = res.problem
    lines = [f"{pr.swimmer} swimmer, objective {pr.objective}: rho={pr.params.rho:g} eps={pr.params.eps:g} "
             f"|tau~| <= {pr.tau_max:.6g}; {res.method.intervals} intervals, degree {res.method.degree}, "
             f"{pr.nodes} modes",
             f"  problem solved: {res.problem_solved or 'see problem'}",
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
        if res.stable is not None:
            lines.append(f"  stable: {res.stable}; realisation: {res.realisation}")
        for row in res.convergence:
            lines.append(f"  convergence: {row.regularisation} modes={row.modes} K={row.intervals} "
                         f"objective {row.objective:.7g}")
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
        print(f"swimoc: error: {one_line(exc)}", file=sys.stderr)
        return 2
    mp = getattr(method, "max_pieces", None)
    if mp is not None and not args.verbose:  # a long solve: say what it does and how to follow it
        print(f"swimoc optimize: global search on {method.pieces} pieces, then the continuation over the pieces "
              f"up to {mp} (a minute or more; --verbose shows progress, --max-pieces 0 stops after the search)",
              file=sys.stderr, flush=True)
    res = problem.solve(method, start=args.start, verbose=args.verbose)
    if args.out is not None:
        from swimoc.products.ocp_report import plot_result, save_result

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
        print(f"swimoc: solver failed: {one_line(f'{res.return_status}: {res.message}')}", file=sys.stderr)
        return 1
    return 0
