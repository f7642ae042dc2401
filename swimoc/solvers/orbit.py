"""Front end of the periodic-orbit solvers."""

from __future__ import annotations

from swimoc.solvers.orbit_collocation import DEFAULT_INTERVALS, collocation_orbit
from swimoc.solvers.result import OrbitResult
from swimoc.solvers.spectral import DEFAULT_TIME_SAMPLES, spectral_orbit

__all__ = ["periodic_orbit", "METHODS"]

METHODS = ("auto", "spectral", "collocation")


def periodic_orbit(model, gait, method: str = "auto", *, n_time: int = DEFAULT_TIME_SAMPLES,
                   intervals: int | None = None, degree: int = 3, phi_mean: float = 0.0,
                   phi_start: float = 0.0, guess: OrbitResult | None = None) -> OrbitResult:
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
    n_time : int
        Time samples per period (spectral).
    intervals, degree : int
        Collocation intervals (default ``model.default_intervals``) and Radau degree.
    phi_mean : float
        External torque drive: cycle mean of phi (orientation anchor).
    phi_start : float
        Internal swimmer: phi at the start of the cycle (the frame of dQ).
    guess : OrbitResult, optional
        Warm start for the collocation solver.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if method == "auto":
        method = "spectral" if model.dae.core is not None else "collocation"
    model.check_gait(gait)
    if method == "spectral":
        result = spectral_orbit(model, gait, n_time=n_time, phi_mean=phi_mean)
    else:
        if intervals is None:
            intervals = getattr(model, "default_intervals", DEFAULT_INTERVALS)
        result = collocation_orbit(model, gait, intervals=intervals, degree=degree, phi_start=phi_start,
                                   phi_mean=phi_mean, guess=guess)
    model.check_orbit(result)
    if isinstance(getattr(result, "warnings", None), list):
        from swimoc.validity import attach_warnings

        attach_warnings(result)  # model-validity warnings (eps, rho, tail deflection), never errors
    return result
