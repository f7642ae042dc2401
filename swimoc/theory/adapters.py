"""One first-order interface for every swimmer family.

The first-order (small Machin number) theory of the external swimmer is a
module of closed forms (:mod:`swimoc.theory.external`), that of the internal
swimmer a class of fields (:class:`swimoc.theory.internal.InternalTheory`).
The adapters below give both the same shape, referenced by the swimmer
registry (``swimoc.registry.swimmer(name).first_order``)::

    fo = swimmer("internal").theory(params)        # an InternalFirstOrder
    fo.dQ(gait), fo.dphi(gait)                       # eps Delta Q1 (lab frame, phi(0) = 0), eps Delta phi1
    pred = fo.predict(gait, drive="torque", alpha_mean=0.3)   # a FirstOrderPrediction

Angle drive: the gait is the prescribed angle.  Torque drive: the formulas
are evaluated on the leading-order angle of the torque (NOTES: not on the
realised angle); the free constant is the cycle mean of the angle
(``angle_mean``: ``phi_mean`` of the external swimmer, ``alpha_mean`` of the
internal one; pass the realised orbit's mean to compare with an orbit).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from swimoc.params import Params

__all__ = ["FirstOrderPrediction", "ExternalFirstOrder", "InternalFirstOrder"]


@dataclass(frozen=True)
class FirstOrderPrediction:
    """First-order prediction of one gait.

    Attributes
    ----------
    dQ : tuple of float
        ``eps Delta Q1`` per cycle (the true displacement is this + O(eps^2)).
    dphi : float
        ``eps Delta phi1`` per cycle (0 for the external swimmer).
    drive : str
    note : str
        What the formula was evaluated on.
    angle_mean : float
        Cycle mean of the leading-order angle used (torque drive), else the gait's.
    """

    dQ: tuple[float, float]
    dphi: float
    drive: str
    note: str
    angle_mean: float = 0.0
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (``dQ``, ``dphi``, ``drive``, ``note``, ``angle_mean``)."""
        return {"dQ": [float(v) for v in self.dQ], "dphi": float(self.dphi), "drive": self.drive,
                "note": self.note, "angle_mean": float(self.angle_mean), **self.extra}


def _check_drive(drive: str) -> str:
    if drive not in ("angle", "torque"):
        raise ValueError(f"drive must be one of ('angle', 'torque'), got {drive!r}")
    return drive


class ExternalFirstOrder:
    """First-order theory of the external swimmer (:mod:`swimoc.theory.external`) behind the common interface.

    Parameters
    ----------
    params : Params
    """

    swimmer = "external"
    drives = ("angle", "torque")

    def __init__(self, params: Params) -> None:
        if not isinstance(params, Params):
            raise TypeError(f"params must be a swimoc.Params, got {type(params).__name__}")
        self.params = params

    def dQ(self, gait, drive: str = "angle", angle_mean: float = 0.0, **kw) -> np.ndarray:
        """``eps Delta Q1`` (2,), lab frame; ``kw`` go to :func:`swimoc.theory.external.dQ_first_order`."""
        from swimoc.theory.external import dQ_first_order

        _check_drive(drive)
        if drive == "torque":
            kw["phi_mean"] = angle_mean
        elif angle_mean != 0.0:
            raise ValueError("angle_mean applies to drive='torque' only; for drive='angle' put the offset "
                             "into the gait")
        return np.asarray(dQ_first_order(self.params, gait, drive=drive, **kw), dtype=float)

    #: Half-width of the angle window on which the motility field is sampled for figures.
    field_window = 4.0

    def thrust_bound(self, tau_bound: float) -> float:
        """Leading-order bound on the displacement per cycle under ``|tau~| <= tau_bound``.

        ``eps |C| (tau_bound / T0)^2`` (:func:`swimoc.theory.external.torque_bound_thrust`).
        """
        from swimoc.theory.external import torque_bound_thrust

        return float(torque_bound_thrust(self.params, tau_bound))

    def fields(self, angle) -> dict[str, np.ndarray]:
        """The motility field on ``angle`` values: ``{'V': (n, 2)}`` (:func:`swimoc.theory.external.velocity_field`)."""
        from swimoc.theory.external import velocity_field

        return {"V": np.asarray(velocity_field(self.params, np.asarray(angle, dtype=float)))}

    def dphi(self, gait, drive: str = "angle", angle_mean: float = 0.0, **kw) -> float:
        """``eps Delta phi1``: zero (a clamped tail driven periodically does not rotate the swimmer at O(eps))."""
        _check_drive(drive)
        return 0.0

    def predict(self, gait, drive: str = "angle", angle_mean: float = 0.0) -> FirstOrderPrediction:
        """Both predictions with a note saying what they were evaluated on."""
        dq = self.dQ(gait, drive, angle_mean)
        note = "torque drive: evaluated on phi0 = phi_in + T0^-1 int tau~" if drive == "torque" else "angle drive"
        return FirstOrderPrediction((float(dq[0]), float(dq[1])), 0.0, drive, note, angle_mean)


class InternalFirstOrder:
    """First-order theory of the internal swimmer (:class:`~swimoc.theory.internal.InternalTheory`).

    Parameters
    ----------
    params : Params
    theory : InternalTheory, optional
        A prebuilt theory for ``params`` (it caches its fields).
    """

    swimmer = "internal"
    drives = ("angle", "torque")

    def __init__(self, params: Params, theory=None) -> None:
        from swimoc.theory.internal import InternalTheory

        if not isinstance(params, Params):
            raise TypeError(f"params must be a swimoc.Params, got {type(params).__name__}")
        self.params = params
        self.theory = InternalTheory(params) if theory is None else theory

    #: Half-width of the angle window on which the fields are sampled for figures (inside |alpha| < pi/2).
    field_window = 1.55

    def thrust_bound(self, tau_bound: float) -> None:
        """No closed-form bound on the displacement per cycle is known for the hinged swimmer: None."""
        return None

    def fields(self, angle) -> dict[str, np.ndarray]:
        """The fields on ``angle`` values: ``{'V': (n, 2), 'W': (n,)}`` (motility and rotation maps)."""
        a = np.asarray(angle, dtype=float)
        return {"V": np.asarray(self.theory.V(a)), "W": np.asarray(self.theory.W(a))}

    def _angle_gait(self, gait, drive: str, angle_mean: float):
        _check_drive(drive)
        if drive == "torque":
            return self.theory.alpha0_from_torque(gait, alpha_mean=angle_mean)
        return gait

    def dQ(self, gait, drive: str = "angle", angle_mean: float = 0.0, **kw) -> np.ndarray:
        """``eps Delta_0 Q1`` (2,) in the frame ``phi(0) = 0``; ``kw`` go to ``InternalTheory.dQ_first_order``."""
        return np.asarray(self.theory.dQ_first_order(self._angle_gait(gait, drive, angle_mean), **kw), dtype=float)

    def dphi(self, gait, drive: str = "angle", angle_mean: float = 0.0, **kw) -> float:
        """``eps Delta phi1``; ``kw`` go to ``InternalTheory.dphi_first_order``."""
        return float(self.theory.dphi_first_order(self._angle_gait(gait, drive, angle_mean), **kw))

    def predict(self, gait, drive: str = "angle", angle_mean: float = 0.0) -> FirstOrderPrediction:
        """Both predictions with a note saying what they were evaluated on."""
        g = self._angle_gait(gait, drive, angle_mean)
        dq = np.asarray(self.theory.dQ_first_order(g), dtype=float)
        dphi = float(self.theory.dphi_first_order(g))
        if drive == "angle":
            note = "angle drive"
        else:
            note = ("torque drive: evaluated on the leading-order alpha0 of the torque "
                    f"(its free mean set to the orbit's, {angle_mean:.4g})")
        return FirstOrderPrediction((float(dq[0]), float(dq[1])), dphi, drive, note, angle_mean)
