"""One entry point for the periodic orbits the optimiser needs, on either model.

The paper's models go to :func:`swimoc.solvers.periodic_orbit` (spectral for
the external swimmer's linear core, collocation otherwise).  The
geometrically nonlinear tail goes to
:func:`swimoc.physics.nonlinear.orbit.nonlinear_orbit`: the same periodic
Radau collocation, but with the equations mapped over intervals (building
the inlined solver for the ~20x larger tangent-angle model dominated: ~1 s
per orbit), amplitude continuation and an error estimate.
"""

from __future__ import annotations

import numpy as np

__all__ = ["orbit_on", "is_nonlinear", "NONLINEAR_INTERVALS"]

#: Collocation intervals of a nonlinear orbit when the caller names none (the spectral ``n_time`` has no
#: meaning there).
NONLINEAR_INTERVALS = 32


def is_nonlinear(model) -> bool:
    """True for the geometrically nonlinear tail (:mod:`swimoc.physics.nonlinear`)."""
    return getattr(model, "model_name", "linear") == "nonlinear"


def orbit_on(model, gait, **kw):
    """The periodic orbit of ``gait`` on ``model``: :func:`swimoc.solvers.periodic_orbit` for the paper's
    models; for the nonlinear tail :func:`swimoc.physics.nonlinear.orbit.nonlinear_orbit` (the same
    collocation equations, mapped over intervals so that building the solver does not dominate; amplitude
    continuation; error estimate against two modes fewer on every second edge).

    Parameters
    ----------
    model, gait
        As for :func:`~swimoc.solvers.periodic_orbit`.
    **kw
        Passed to :func:`~swimoc.solvers.periodic_orbit` unchanged for the paper's models.  For the
        nonlinear tail ``intervals`` (an int; default :data:`NONLINEAR_INTERVALS`), ``degree``, ``phi_mean``, ``phi_start``,
        ``guess``, ``mesh`` (interval edges), ``estimate_error`` (default True) and ``floquet`` (default
        False: also the Floquet multipliers) are used; the spectral-only ``n_time`` and ``method`` are
        ignored (the paper's models always report their multipliers; ``floquet`` is dropped there).

    Returns
    -------
    OrbitResult
    """
    if not is_nonlinear(model):
        from swimoc.solvers import periodic_orbit

        kw.pop("estimate_error", None)
        kw.pop("mesh", None)
        kw.pop("floquet", None)
        return periodic_orbit(model, gait, **kw)
    from swimoc.physics.nonlinear.orbit import nonlinear_orbit

    k = kw.get("intervals")
    intervals = int(k) if isinstance(k, (int, np.integer)) and not isinstance(k, bool) else NONLINEAR_INTERVALS
    return nonlinear_orbit(model, gait, intervals=intervals, degree=int(kw.get("degree", 3)),
                           phi_start=float(kw.get("phi_start", 0.0)), phi_mean=float(kw.get("phi_mean", 0.0)),
                           guess=kw.get("guess"), mesh=kw.get("mesh"),
                           estimate_error=bool(kw.get("estimate_error", True)), floquet=bool(kw.get("floquet", False)))


