"""Re-simulation of a piecewise-constant torque on a model without the linear tail core (the nonlinear tail).

The phase transcription's checks on the linear external swimmer use the
spectral orbit (exact per harmonic).  The nonlinear tail has no linear core;
periodic shooting with CVODES serves it in principle but its sensitivities
cost minutes per orbit at 8 modes.  Instead the orbit is computed by
switch-aligned, graded Radau collocation
(:func:`swimoc.physics.nonlinear.switching.piecewise_torque_orbit`): full
order on every piece, Newton on the periodic orbit directly, an a-posteriori
error estimate (two modes fewer on every second edge) and Floquet
multipliers of the collocation map.  The result has the
:class:`~swimoc.ocp.shooting.ShootingOrbit` layout, so the search uses it as
it uses the spectral check.
"""

from __future__ import annotations

import time

import numpy as np

from swimoc.ocp.objectives import CycleValues, get_objective
from swimoc.ocp.shooting import ShootingOrbit, merge_pieces

__all__ = ["switched_check", "uses_switched_check"]


def uses_switched_check(problem, kind: str) -> bool:
    """True where the checks of a torque-formulation candidate use :func:`switched_check`: the
    geometrically nonlinear tail (no linear core).  The internal swimmer's linear model (bilinear, no
    linear core either) is checked by periodic shooting (:mod:`swimoc.ocp.shooting`)."""
    from swimoc.ocp.model_orbit import is_nonlinear

    return kind == "torque" and not problem.linear_core and is_nonlinear(problem.make_model("torque", 2))


def switched_check(problem, edges, controls, modes: int, per_piece: int = 16, samples_for=None,
                   estimate_error: bool = True) -> ShootingOrbit:
    """The periodic orbit of the piecewise-constant torque ``controls`` on ``edges`` at ``modes`` modes.

    Parameters
    ----------
    problem : GaitOCP
        Its model (``problem.model``) with the torque drive, its anchors and objective.
    edges, controls : arrays
        Interval boundaries and the torque on each interval (merged into pieces).
    modes : int
        Tail modes of the re-simulation.
    per_piece : int
        Graded collocation intervals per piece.
    samples_for : Formulation, optional
        Also return every variable of this formulation (with its quadratures) for warm starts.
    estimate_error : bool
        Solve the coarse companion for the error estimate.

    Returns
    -------
    ShootingOrbit
        ``result`` is the :class:`~swimoc.solvers.result.OrbitResult`
        (``error_estimate``); ``newton_iterations`` and
        ``periodicity_residual`` are those of the collocation Newton solve.

    Raises
    ------
    SolverError
        If the orbit's Newton solve fails.
    """
    from swimoc.physics.nonlinear.switching import piecewise_torque_orbit

    t0 = time.perf_counter()
    e, v = merge_pieces(edges, controls)
    model = problem.make_model("torque", modes)
    internal = problem.family.hinged  # the hinged (internal) swimmer: phi drifts, frame phi(0) = 0
    kw = {"phi_start": 0.0} if internal else {"phi_mean": problem.phi_mean}
    orbit = piecewise_torque_orbit(model, e, v, per_piece, estimate_error=estimate_error, **kw)
    tr = orbit.trajectory
    t = np.asarray(tr.t, dtype=float)
    energy = float(orbit.convergence["work"])
    dQ = np.asarray(orbit.dQ, dtype=float)
    dphi = float(orbit.dphi)
    if internal and problem.objective != "turn":
        phi = np.asarray(orbit.sample("phi"), dtype=float)
        ref = float(np.trapezoid(phi, t))  # frame: the cycle mean of phi is 0
        c, s = np.cos(-ref), np.sin(-ref)
        dQ = np.array([c * dQ[0] - s * dQ[1], s * dQ[0] + c * dQ[1]])
    q = CycleValues(float(dQ[0]), float(dQ[1]), dphi if internal else 0.0, energy,
                    tuple(float(a) for a in problem.axis()), problem.sense)
    smp = {n: np.asarray(orbit.sample(n), dtype=float) for n in ("phi",)}
    smp["tau"] = np.asarray(orbit.torque, dtype=float)
    if samples_for is not None:
        from swimoc.ocp.phase_starts import with_quadratures
        from swimoc.ocp.starts import orbit_samples

        names = list(model.dae.x_names) + list(model.dae.z_names) + ["tau"]
        t, smp = orbit_samples(orbit, names)
        smp = with_quadratures(samples_for, t, smp)
        smp["control"] = smp.pop("tau")
    mult = np.asarray(orbit.floquet_multipliers if orbit.floquet_multipliers is not None else [], dtype=complex)
    return ShootingOrbit(t=t, samples=smp, dQ=dQ, dphi=dphi if internal else 0.0, energy=energy,
                         objective=float(get_objective(problem.objective).value(q)), monodromy=np.zeros((0, 0)),
                         floquet_multipliers=mult, neutral={k: float(np.real(m)) for k, m in orbit.neutral.items()},
                         stable=bool(orbit.stable), newton_iterations=int(orbit.convergence.get("newton_iterations", 0)),
                         periodicity_residual=float(orbit.residual), torque_peak=float(np.max(np.abs(v))),
                         modes=modes, wall_s=time.perf_counter() - t0, result=orbit)
