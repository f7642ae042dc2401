"""Regenerate the figures and tables of the paper, the optimal gaits and the atlases under results/ (one command).

Runs, in order: the demo, the paper's figures 2-6, the convergence study, the internal swimmer's
W/V tables, the five optimal-control problems, and the four shipped atlases (recomputed from scratch
into results/atlases/, then drawn).  Not included (their own scripts, listed in the README): the
motion-planning, dimensional and nonlinear-tail products.  Each step is a separate process; a failing step stops the run
with its exit status.

Run:    python problems/regenerate_all.py            (about 8.5 minutes on 2 cores, 7 of them the internal optima)
        python problems/regenerate_all.py --skip atlases ocp   (groups: demo paper convergence theory ocp atlases)
        python problems/regenerate_all.py --plot-only          (redraw from stored files where supported)
Expect: results/ rewritten, one "[regenerate] step ... ok (N s)" line per step on stderr.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"
ATLASES = ("external_sinusoid_eps", "external_modulated_lateral", "internal_offset_rotation", "external_optimal_gain")
OCP = ("external_thrust", "external_lateral", "external_efficiency", "internal_turn", "internal_thrust")
#: Options of the optimisation scripts as their stored products were made (default: none).
OCP_ARGS = {"external_lateral": ("--modes", "8"), "external_efficiency": ("--modes", "8")}


def steps(plot_only: bool) -> list[tuple[str, list[str], tuple[Path, ...]]]:
    """(group, argv, files to delete first) of every step."""
    py = sys.executable
    po = ["--plot-only"] if plot_only else []
    out = [("demo", [py, str(PROBLEMS / "demo.py"), *po], ()),
           ("paper", [py, str(PROBLEMS / "paper_figures_external.py"), *po], ()),
           ("paper", [py, str(PROBLEMS / "paper_figures_internal.py"), *po], ()),
           ("convergence", [py, str(PROBLEMS / "convergence_study.py"), *po], ()),
           ("theory", [py, str(PROBLEMS / "internal_theory_tables.py"), *po], ())]
    out += [("ocp", [py, str(PROBLEMS / f"{name}.py"), *OCP_ARGS.get(name, ()), *po], ()) for name in OCP]
    for name in ATLASES:
        nc = ROOT / "results" / "atlases" / f"{name}.nc"
        if not plot_only:  # a finished atlas is never recomputed: delete it to start afresh
            out.append(("atlases", [py, "-m", "swimoc.atlas", "run", str(PROBLEMS / "atlases" / f"{name}.toml"),
                                    "--workers", "2", "--out", str(nc), "--no-progress"], (nc,)))
        out.append(("atlases", [py, "-m", "swimoc.atlas", "plot", str(nc)], ()))
    return out


def main(argv=None) -> int:
    """Run the steps; stop at the first failure."""
    ap = argparse.ArgumentParser(description="regenerate results/")
    ap.add_argument("--skip", nargs="*", default=(), help="groups to skip")
    ap.add_argument("--plot-only", action="store_true", help="redraw from stored results where supported")
    args = ap.parse_args(argv)
    for group, cmd, stale in steps(args.plot_only):
        if group in args.skip:
            continue
        for path in stale:
            path.unlink(missing_ok=True)
        label = " ".join(Path(c).name if c.endswith(".py") or c.endswith(".toml") else c for c in cmd[1:])
        t0 = time.perf_counter()
        r = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL)
        status = "ok" if r.returncode == 0 else f"FAILED (exit {r.returncode})"
        print(f"[regenerate] {group}: {label} {status} ({time.perf_counter() - t0:.0f} s)", file=sys.stderr,
              flush=True)
        if r.returncode:
            return r.returncode
    return 0


if __name__ == "__main__":
    sys.exit(main())
