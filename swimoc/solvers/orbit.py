"""Front end of the periodic-orbit solvers."""

from __future__ import annotations

import functools

from swimoc.solvers.accuracy import DEFAULT_RTOL
from swimoc.solvers.result import OrbitResult
from swimoc.solvers.spectral import MAX_TIME_SAMPLES, spectral_orbit
from swimoc.solvers.spectral_batch import OrbitBatch, spectral_orbits

#: Default cap of the adaptive collocation intervals (:data:`swimoc.solvers.orbit_collocation.MAX_INTERVALS`;
#: the collocation solver itself is imported when first used).
MAX_INTERVALS = 512

__all__ = ["periodic_orbit", "periodic_orbits", "METHODS"]

METHODS = ("auto", "spectral", "collocation")


def periodic_orbit(model, gait, method: str = "auto", *, n_time: int | str = "auto",
                   intervals: int | str | None = None, degree: int = 3, phi_mean: float = 0.0,
                   phi_start: float = 0.0, guess: OrbitResult | None = None, rtol: float = DEFAULT_RTOL,
                   max_n_time: int = MAX_TIME_SAMPLES, max_intervals: int = MAX_INTERVALS) -> OrbitResult:
    """The periodic regime of ``model`` under ``gait``, found directly (no transient).

    Parameters
    ----------
    model : ExternalSwimmer or InternalSwimmer
    gait : Gait
        Angle gait (phi or alpha) for the angle drive, tau~(t) for the torque drive.
    method : {'auto', 'spectral', 'collocation'}
        'spectral': exact per-harmonic solve of the linear core (external
        swimmer); 'collocation': periodic Radau collocation + Newton (any
        swimmer); 'auto' picks spectral when the model has a linear core.
    n_time : int or 'auto'
        Time samples per period (spectral); 'auto' refines from 256 until the
        error estimate meets ``rtol`` (at most ``max_n_time``).
    intervals : int, 'auto' or None
        Collocation intervals; None or 'auto' refines from
        ``model.default_intervals`` (at most ``max_intervals``).
    degree : int
        Radau degree.
    phi_mean : float
        External torque drive: cycle mean of phi (orientation anchor).
    phi_start : float
        Internal swimmer: phi at the start of the cycle (the frame of dQ).
    guess : OrbitResult, optional
        Warm start for the collocation solver.
    rtol : float
        Relative tolerance on dQ and dphi (default 1e-6).

    Returns
    -------
    OrbitResult
        With ``error_estimate``, ``status`` ('not_converged' when the estimate
        misses ``rtol`` at the resolution reached; ``message`` names the one
        needed: call :meth:`OrbitResult.raise_for_status` to turn that into an
        exception), Floquet multipliers and ``stable``.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if method == "auto":
        method = "spectral" if model.dae.core is not None else "collocation"
    model.check_gait(gait)
    if method == "spectral":
        result = spectral_orbit(model, gait, n_time=n_time, phi_mean=phi_mean, rtol=rtol, max_n_time=max_n_time)
    else:
        from swimoc.solvers.orbit_collocation import collocation_orbit

        result = collocation_orbit(model, gait, intervals="auto" if intervals is None else intervals, degree=degree,
                                   phi_start=phi_start, phi_mean=phi_mean, guess=guess, rtol=rtol,
                                   max_intervals=max_intervals)
    model.check_orbit(result)
    if isinstance(getattr(result, "warnings", None), list):
        _attach_warnings()(result)  # model-validity warnings (eps, rho, tail deflection), never errors
    return result


@functools.cache
def _attach_warnings():
    """:func:`swimoc.validity.attach_warnings` (imported on first use)."""
    from swimoc.validity import attach_warnings

    return attach_warnings


def periodic_orbits(model, gaits, *, n_time: int | str = "auto", phi_mean: float = 0.0, rtol: float = DEFAULT_RTOL,
                    max_n_time: int = MAX_TIME_SAMPLES, inputs=None) -> OrbitBatch:
    """Per-cycle results (dQ, dphi, peak torque, error estimate, status) of many gaits of one model, batched.

    The batched spectral solver (:func:`swimoc.solvers.spectral_batch.spectral_orbits`): for a
    model with a linear core (the external swimmer).  It returns arrays, not
    trajectories; use :func:`periodic_orbit` for one gait's full orbit.  ``inputs``
    (optional) evaluates the gaits' drive inputs vectorised (see
    :func:`~swimoc.solvers.spectral_batch.spectral_orbits`).
    """
    gaits = list(gaits)
    for g in gaits:
        model.check_gait(g)
    return spectral_orbits(model, gaits, n_time=n_time, phi_mean=phi_mean, rtol=rtol, max_n_time=max_n_time,
                           inputs=inputs)
