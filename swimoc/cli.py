"""Command-line interface: ``swimoc simulate | optimize | atlas``.

``--json`` prints exactly one JSON object on stdout (a public interface: keys
are stable); progress, logs and solver chatter go to stderr.  Bad input ends
with a one-line error on stderr and exit status 2; a solver failure with
exit status 1.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

import numpy as np

from swimoc.cli_common import (ArgumentParser, CLIError, add_swimmer_file_arg, one_line,  # noqa: F401
                               report_error, swimmer_from_args)
from swimoc.registry import DRIVES, swimmer_names

__all__ = ["main", "build_parser", "simulate_summary"]


def _finite(name: str):
    def conv(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not np.isfinite(v):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return v

    return conv


def _int_or_auto(name: str):
    def conv(text: str):
        if text == "auto":
            return "auto"
        try:
            return int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer or 'auto', got {text!r}") from None

    return conv


#: Upper bounds on resolution arguments (memory and time grow with them; far above any converged need).
RESOLUTION_BOUNDS = {"modes": 200, "n_time": 2**20, "intervals": 20_000, "degree": 9, "cycles": 100_000}


def check_bounded(name: str, value, upper: int, lower: int = 0) -> None:
    """Raise :class:`CLIError` naming ``name`` if the integer ``value`` is outside ``[lower, upper]``.

    Non-integers (e.g. ``"auto"``) and None are left to the callee.
    """
    if isinstance(value, int) and not isinstance(value, bool) and not lower <= value <= upper:
        raise CLIError(f"{name} must be in [{lower}, {upper}], got {value}")


def _add_params_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--rho", type=_finite("rho"), default=None,
                   help="cargo radius / tail length a/L (> 0; required unless --swimmer)")
    p.add_argument("--eps", type=_finite("eps"), default=None,
                   help="Machin number xi_perp omega L^4 / B (> 0; required unless --swimmer)")
    p.add_argument("--rf-over-L", dest="rf_over_L", type=_finite("rf_over_L"), default=None,
                   help="tail slenderness r_f/L (default 1e-3, the paper's)")
    p.add_argument("--lambda-par", type=_finite("lambda_par"), default=None, help="Cox constant (default -0.5)")
    p.add_argument("--lambda-perp", type=_finite("lambda_perp"), default=None, help="Cox constant (default 0.5)")
    add_swimmer_file_arg(p)


def _add_simulate(sub) -> None:
    p = sub.add_parser("simulate", help="periodic orbit of a swimmer under a periodic gait",
                       description="Find the periodic regime directly and report the per-cycle displacement "
                                   "and rotation, numerically and by the first-order (small eps) theory.")
    p.add_argument("swimmer", choices=swimmer_names())
    _add_params_args(p)
    p.add_argument("--drive", choices=DRIVES, default="angle",
                   help="prescribed angle (phi or alpha) or prescribed torque tau~ (default angle)")
    p.add_argument("--gait", required=True,
                   help="gait SPEC: sine:amplitude=A[,offset=O,phase=P] | expr:<f(t)> | "
                        "fourier:a0=..,cos=c1;c2,sin=s1;s2 | file:<path.csv|.npz>; for --drive torque the "
                        "SPEC is tau~(t)")
    p.add_argument("--modes", "--nodes", dest="modes", type=int, default=None,
                   help="tail modes (default: the swimmer's, 10 external, 8 internal; --nodes is the old name)")
    p.add_argument("--method", choices=("auto", "spectral", "collocation"), default="auto",
                   help="periodic-orbit solver (auto: spectral for external, collocation for internal)")
    p.add_argument("--model", choices=("linear", "nonlinear"), default="linear",
                   help="tail model: 'linear' (the paper's small-deflection model, default) or 'nonlinear' "
                        "(geometrically exact inextensible tail, swimoc.physics.nonlinear)")
    p.add_argument("--n-time", type=_int_or_auto("n_time"), default=None,
                   help="time samples per period (spectral); default auto: refined until --rtol holds")
    p.add_argument("--intervals", type=_int_or_auto("intervals"), default=None,
                   help="collocation intervals per period; default auto: refined until --rtol holds")
    p.add_argument("--rtol", type=_finite("rtol"), default=None,
                   help="relative tolerance of the error estimate on dQ and dphi (default 1e-6)")
    p.add_argument("--degree", type=int, default=3, help="Radau collocation degree (default 3)")
    p.add_argument("--phi-mean", type=_finite("phi_mean"), default=0.0,
                   help="external torque drive: cycle mean of phi (default 0)")
    p.add_argument("--cycles", type=int, default=0,
                   help="also report the cycle-start points of the path over N cycles (and its circle)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=_run_simulate)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``swimoc`` argument parser with all subcommands (or, with ``only='simulate'`` or ``'atlas'``, that one).

    ``main`` builds the simulate-only parser when the command line starts with
    ``simulate``: the optimize and atlas layers (SciPy's optimizers, xarray,
    matplotlib) are then not imported, which keeps ``swimoc simulate`` fast;
    likewise ``swimoc atlas ...`` imports neither the optimize nor the planning layer.
    """
    parser = ArgumentParser(prog="swimoc", description="Optimal control of elastic flagellar microswimmers.")
    from swimoc import __version__

    parser.add_argument("--version", action="version", version=f"swimoc {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    _add_simulate(sub)
    if only == "simulate":
        return parser
    if only == "atlas":  # the atlas layer alone: no optimizer (SciPy) or planning import on that path
        try:
            from swimoc.atlas.cli import add_atlas_parser
        except ImportError:  # pragma: no cover - the full parser says what is available
            return build_parser()
        add_atlas_parser(sub)
        return parser
    try:
        from swimoc.products.ocp_cli import add_optimize_parser
    except ImportError:  # pragma: no cover - optional layer missing
        pass
    else:
        add_optimize_parser(sub)
    try:
        from swimoc.atlas.cli import add_atlas_parser
    except ImportError:  # pragma: no cover
        pass
    else:
        add_atlas_parser(sub)
    try:
        from swimoc.planning.cli import add_plan_parser
    except ImportError:  # pragma: no cover
        pass
    else:
        add_plan_parser(sub)
    return parser


def simulate_summary(swimmer: str, params, drive: str, gait, modes: int | None = None, method: str = "auto",
                     n_time: int | None = None, intervals: int | None = None, degree: int = 3,
                     phi_mean: float = 0.0, cycles: int = 0, *, nodes: int | None = None,
                     dimensional=None, model: str = "linear",
                     rtol: float | None = None) -> dict:
    """Periodic orbit + first-order prediction as the JSON-ready dict printed by ``swimoc simulate``.

    Keys: ``swimmer, drive, gait, params, modes (and its old name nodes), method,
    discretisation, dQ, dphi, dQ_first_order, dphi_first_order, torque_max,
    residual, wall_s, warnings`` (model validity, :mod:`swimoc.validity`),
    ``validity`` (its indicators), ``provenance`` and, with ``cycles > 0``,
    ``path`` (cycle-start points) and ``circle``.  ``nodes=`` is the deprecated
    name of ``modes=``.  With ``dimensional`` (a
    :class:`~swimoc.units.DimensionalSwimmer`): ``dimensional``
    (:func:`swimoc.dimensional.dimensional_block`), ``swimmer_table`` and
    ``dimensional_warnings``.  ``model`` names a registered model of the swimmer
    ('linear', 'nonlinear'); the JSON then has ``model`` and, for the nonlinear
    model, ``error_estimate`` (relative, from a second, coarser resolution).

    Every orbit reports ``status``, ``message``, ``error_estimate`` (relative, float),
    ``error_detail`` (absolute dQ/dphi estimates, tolerance, method, resolutions tried),
    ``stable``, ``floquet_multipliers`` ([re, im] pairs) and ``neutral_multipliers``.
    ``rtol`` is the relative tolerance of the estimate (default 1e-6).  When the
    orbit is not converged (``status`` 'not_converged') the numbers are null and
    the message names the resolution reached and the one needed.
    """
    if nodes is not None:
        import warnings

        warnings.warn("simulate_summary(nodes=...) is deprecated; use modes=", DeprecationWarning, stacklevel=2)
        modes = nodes if modes is None else modes
    from swimoc.registry import swimmer as family_of
    from swimoc.solvers.orbit import periodic_orbit

    try:
        fam = family_of(swimmer)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    kw = {}
    if n_time is not None:
        kw["n_time"] = n_time
    if intervals is not None:
        kw["intervals"] = intervals
    if rtol is not None:
        kw["rtol"] = rtol
    if fam.angle == "phi":  # the actuated angle is the orientation: its cycle mean anchors a torque drive
        kw["phi_mean"] = phi_mean
    model_name = model
    try:
        model = fam.make_model(params, drive, modes, model=model_name)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    if model_name == "nonlinear":  # collocation only; continuation + error estimate (issue #12)
        from swimoc.physics.nonlinear.orbit import nonlinear_orbit

        if method == "spectral" or n_time is not None:
            raise CLIError("method spectral / --n-time need the linear model (the nonlinear tail has no linear core)")
        orbit = nonlinear_orbit(model, gait, degree=degree, **kw)
    else:
        orbit = periodic_orbit(model, gait, method=method, degree=degree, **kw)
    if drive == "torque" and fam.angle != "phi":
        angle_mean = float(np.mean(orbit.sample(fam.angle)[:-1]))  # free at leading order: take the orbit's
    else:
        angle_mean = phi_mean if drive == "torque" else 0.0
    pred = fam.theory(params).predict(gait, drive=drive, angle_mean=angle_mean)  # also rejects bad torques
    if not orbit.success:
        return _not_converged(swimmer, drive, gait, params, model, orbit, model_name)
    dq_fo, dphi_fo, fo_note = pred.dQ, pred.dphi, pred.note
    out = {
        "swimmer": swimmer,
        "drive": drive,
        "gait": gait.spec(),
        "params": params.to_dict(),
        "nodes": model.modes,
        "modes": model.modes,
        "method": orbit.method,
        "discretisation": dict(orbit.discretisation),
        "dQ": [float(v) for v in orbit.dQ],
        "dphi": float(orbit.dphi),
        "dQ_first_order": [float(v) for v in np.asarray(dq_fo)],
        "dphi_first_order": dphi_fo,
        "first_order_note": fo_note,
        "torque_max": float(orbit.torque_max),
        "residual": float(orbit.residual),
        "wall_s": float(orbit.wall_s),
        "model": model_name,
    }
    out.update(_orbit_status(orbit))
    if "error_estimate" in orbit.convergence and "error_estimate" not in out:
        out["error_estimate"] = float(orbit.convergence["error_estimate"])
    from swimoc.provenance import provenance
    from swimoc.validity import attach_warnings, indicators

    out["warnings"] = attach_warnings(orbit)
    out["validity"] = indicators(orbit).to_dict()
    out["provenance"] = provenance()
    if dimensional is not None:
        from swimoc.dimensional import dimensional_block

        out["dimensional"] = dimensional_block(dimensional, orbit)
        out["swimmer_table"] = dimensional.to_table()
        out["dimensional_warnings"] = dimensional.validity_warnings()
    if cycles:
        out["path"] = orbit.path(cycles).tolist()
        circ = orbit.circle()
        out["circle"] = None if circ is None else {"centre": [float(v) for v in circ[0]], "radius": float(circ[1])}
    return out


def _orbit_status(orbit) -> dict:
    sm = orbit.summary()
    out = {k: sm[k] for k in ("status", "message", "error_detail", "stable", "floquet_multipliers",
                              "neutral_multipliers")}
    if sm["error_estimate"] is not None:
        out["error_estimate"] = sm["error_estimate"]
    return out


def _not_converged(swimmer, drive, gait, params, model, orbit, model_name) -> dict:
    """The summary of an orbit that missed its tolerance: no numbers, the status and the resolution needed."""
    from swimoc.provenance import provenance

    out = {"swimmer": swimmer, "drive": drive, "gait": gait.spec(), "params": params.to_dict(),
           "nodes": model.modes, "modes": model.modes, "method": orbit.method,
           "discretisation": dict(orbit.discretisation), "dQ": None, "dphi": None, "torque_max": None,
           "residual": float(orbit.residual), "wall_s": float(orbit.wall_s), "model": model_name}
    out.update(_orbit_status(orbit))
    out["provenance"] = provenance()
    return out


def _params_from(args):
    from swimoc.params import Params

    given = [n for n in ("rho", "eps", "rf_over_L", "lambda_par", "lambda_perp") if getattr(args, n) is not None]
    sw = swimmer_from_args(args)
    if sw is not None:
        if given:
            raise CLIError(f"--swimmer fixes the physical parameters; drop --{given[0].replace('_', '-')}")
        return sw.params
    for n in ("rho", "eps"):
        if getattr(args, n) is None:
            raise CLIError(f"--{n} is required (or give a physical description with --swimmer FILE.toml)")
    d = {"rf_over_L": 1e-3, "lambda_par": -0.5, "lambda_perp": 0.5}
    d.update({n: getattr(args, n) for n in d if getattr(args, n) is not None})
    return Params.from_slenderness(args.rho, args.eps, d["rf_over_L"], d["lambda_par"], d["lambda_perp"])


def _run_simulate(args) -> int:
    from swimoc.gaits import parse_gait_spec

    params = _params_from(args)
    gait = parse_gait_spec(args.gait)
    if args.cycles < 0:
        raise CLIError(f"cycles must be >= 0, got {args.cycles}")
    for name in RESOLUTION_BOUNDS:
        check_bounded(name, getattr(args, name, None), RESOLUTION_BOUNDS[name])
    out = simulate_summary(args.swimmer, params, args.drive, gait, modes=args.modes, method=args.method,
                           n_time=args.n_time, intervals=args.intervals, degree=args.degree,
                           phi_mean=args.phi_mean, cycles=args.cycles, dimensional=swimmer_from_args(args),
                           model=args.model, rtol=args.rtol)
    for w in out.get("dimensional_warnings", []):
        print(f"swimoc: warning: {w}", file=sys.stderr)
    if out["status"] != "success":
        if args.json:
            print(json.dumps(out))
        print(f"swimoc: error: {out['message']}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(out))
    else:
        from swimoc.validity import format_warning

        for w in out["warnings"]:
            print(format_warning(w), file=sys.stderr)
        print(f"{args.swimmer} swimmer, {args.drive} drive, gait {out['gait']}")
        print(f"  rho={params.rho:g} eps={params.eps:g} gamma={params.gamma:.4f} eta={params.eta:.4f} "
              f"eta_rot={params.eta_rot:.4g}; modes={out['modes']}, {out['method']} {out['discretisation']}")
        print(f"  dQ   = ({out['dQ'][0]: .6e}, {out['dQ'][1]: .6e})   first order "
              f"({out['dQ_first_order'][0]: .6e}, {out['dQ_first_order'][1]: .6e})")
        print(f"  dphi = {out['dphi']: .6e}   first order {out['dphi_first_order']: .6e}")
        print(f"  max |tau~| = {out['torque_max']:.6g}   residual {out['residual']:.2e}   {out['wall_s']*1e3:.1f} ms")
        print(f"  error estimate {out.get('error_estimate', float('nan')):.2e} relative (tolerance "
              f"{out['error_detail'].get('tol', float('nan')):g});  {'stable' if out['stable'] else 'UNSTABLE'} periodic orbit, "
              f"largest Floquet multiplier |mu| = {_largest_multiplier(out):.3g}")
        if "dimensional" in out:
            from swimoc.dimensional import format_block

            print(format_block(out["dimensional"]))
        if args.cycles and out.get("circle"):
            print(f"  path circle: centre ({out['circle']['centre'][0]:.4g}, {out['circle']['centre'][1]:.4g}), "
                  f"radius {out['circle']['radius']:.4g}")
    return 0


def _largest_multiplier(out: dict) -> float:
    neutral = len(out["neutral_multipliers"])
    rest = out["floquet_multipliers"][neutral:]
    return max((float(np.hypot(*m)) for m in rest), default=0.0)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``swimoc`` console script (and ``python -m swimoc``).

    Returns the exit status: 0 success, 1 solver failure, 2 bad input (one
    stderr line ``swimoc: error: <message>``), 130 interrupted.
    """
    try:
        words = list(sys.argv[1:] if argv is None else argv)
        only = words[0] if words[:1] in (["simulate"], ["atlas"]) else None
        args = build_parser(only).parse_args(words)
        return int(args.func(args) or 0)
    except SystemExit as exc:  # --help / --version (argparse exits 0); keep other codes
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
        return code
    except BaseException as exc:  # noqa: BLE001 - one line per error, by kind
        return report_error(exc)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
