"""Benchmark figures of the nonlinear tail (``benchmarks/run.py --only nonlinear``).

``nonlinear.orbit_s``: wall time of one periodic orbit of the angle-driven
external swimmer (phi = sin 2 pi t, rho = 0.15, eps = 10) to 1e-4 relative,
*cold*: building the model and the mapped collocation solver, the Newton
solve, and the coarser second solve of the error estimate (which must itself
be <= 1e-4).  The error against a fine reference (12 modes, 64 intervals) is
reported beside it, and the warm time (solver already built, e.g. the next
gait of a sweep).

``nonlinear.ocp_thrust_s``: wall time of the physical thrust OCP of the
external swimmer on the nonlinear tail at eps = 10 (rho = 0.15, tau_max the
linear model's reference torque; :data:`OCP_MODES` modes, the phase
transcription of :func:`ocp_method`: 2 stroke families screened at 3
intervals per phase, the best refined at 6, independent re-simulation with
4 more modes), cold (every NLP built), one run.  (At 4 intervals per phase
the refinement at eps = 10 wandered to a spurious solution of the coarse
collocation equations, objective ~300: IPOPT's iteration limit, reported
as a failure.)
Its objective, the re-simulation's error and status are reported beside it;
a failed solve is reported as such (``nonlinear.ocp_thrust_success 0``).
"""

from __future__ import annotations

import statistics
import time

__all__ = ["orbit_figures", "ocp_figures", "OCP_MODES"]

#: Tail modes of the benchmarked nonlinear OCP.
OCP_MODES = 4


def orbit_figures(quick: bool = False, modes: int = 7, intervals: int = 18,
                  ocp: bool = True) -> list[tuple[str, float, str]]:
    """``[(name, value, unit), ...]`` for the nonlinear orbit at eps = 10 and (``ocp``) the nonlinear thrust
    OCP (:func:`ocp_figures`; see module docs)."""
    from swimoc.gaits.sinusoid import Sinusoid
    from swimoc.params import Params
    from swimoc.physics.nonlinear.external import NonlinearExternalSwimmer
    from swimoc.physics.nonlinear.orbit import mapped_collocation_orbit, nonlinear_orbit

    p = Params.paper(0.15, 10.0)
    gait = Sinusoid(1.0)
    cold, warm = [], []
    for _ in range(2 if quick else 5):
        t0 = time.perf_counter()
        model = NonlinearExternalSwimmer(p, modes=modes)
        orbit = nonlinear_orbit(model, gait, intervals=intervals)
        cold.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        nonlinear_orbit(model, gait, intervals=intervals)
        warm.append(time.perf_counter() - t0)
    ref = mapped_collocation_orbit(NonlinearExternalSwimmer(p, modes=12), gait, intervals=64)
    err = abs(orbit.dQ[0] - ref.dQ[0]) / abs(ref.dQ[0])
    return [
        ("nonlinear.orbit_s", statistics.median(cold), f"s (eps=10, cold: build + solve + error estimate; "
                                                       f"{modes} modes, {intervals} intervals)"),
        ("nonlinear.orbit_warm_s", statistics.median(warm), "s (solver built)"),
        ("nonlinear.orbit_error_estimate", float(orbit.convergence["error_estimate"]), "relative"),
        ("nonlinear.orbit_error", float(err), "relative (vs 12 modes, 64 intervals)"),
    ] + (ocp_figures(quick) if ocp else [])


def ocp_method():
    """The phase transcription of the benchmarked OCP (2 stroke families, one kept for refinement)."""
    from swimoc.ocp.options import PhaseCollocation

    return PhaseCollocation(strokes=2, per_phase=6, keep=1, transitions=False)


def ocp_figures(quick: bool = False) -> list[tuple[str, float, str]]:
    """``nonlinear.ocp_thrust_s`` and the optimum's figures (see module docs); one cold run."""
    from swimoc.ocp import GaitOCP
    from swimoc.params import Params
    from swimoc.registry import reference_torque

    p = Params.paper(0.15, 10.0)
    pr = GaitOCP("external", p, "thrust", tau_max=reference_torque("external", p), nodes=OCP_MODES,
                 model="nonlinear")
    t0 = time.perf_counter()
    res = pr.solve(ocp_method())
    wall = time.perf_counter() - t0
    rs = res.to_dict().get("resimulated") or {}
    return [
        ("nonlinear.ocp_thrust_s", wall, f"s (eps=10 thrust OCP on the nonlinear tail, {OCP_MODES} modes, phase "
                                         f"transcription, cold; status {res.return_status})"),
        ("nonlinear.ocp_thrust_success", float(res.success), "1 = converged and re-simulated within tolerance"),
        ("nonlinear.ocp_thrust_objective", float(res.objective_value), "L per period (head-first)"),
        ("nonlinear.ocp_thrust_ratio", float(res.ratio_vs_baseline), "x best sinusoid (nonlinear tail)"),
        ("nonlinear.ocp_thrust_resim_error", float(rs.get("objective_error") or float("nan")),
         f"relative (re-simulated with {OCP_MODES + 4} modes)"),
    ]
