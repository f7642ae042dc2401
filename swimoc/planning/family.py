"""Gait families for motion planning: a few real parameters -> one periodic gait and its SPEC.

A planner sequences cycles of gaits from one family.  Each family fixes what
stays continuous when the gait changes at a cycle boundary:

* :class:`InternalSineFamily` -- internal swimmer, ``alpha = O + A sin(2 pi t + psi)``
  with offset ``O = s A`` (``|s| < 1``) and phase ``psi = -asin(s)``, so every
  member starts its cycle at ``alpha(0) = 0`` with ``alphadot(0) > 0``: switching
  gaits at a cycle boundary keeps alpha continuous (alphadot jumps, finitely).
  Parameters ``p = (A, s)``; beating about ``O < 0`` turns counter-clockwise
  (paper, Section 4.2).
* :class:`ExternalSineFamily` -- external swimmer, ``phi = theta + A sin(2 pi t)``:
  the mean beat axis ``theta`` is a control of the planner (the cycle map is
  taken at ``theta = 0`` and rotated, exact by the swimmer's rotation
  invariance); the cycle-map parameters are ``p = (A,)``.  Changing theta
  between cycles turns the swimmer by the external field at once (phi jumps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swimoc.gaits import Sinusoid
from swimoc.registry import Registry

__all__ = ["GaitFamily", "InternalSineFamily", "ExternalSineFamily", "family_for"]


@dataclass(frozen=True)
class GaitFamily:
    """Base: names and box bounds of the parameters p of a gait family.

    Attributes
    ----------
    swimmer : str
        'internal' or 'external'.
    names : tuple of str
        Parameter names (the cycle map's inputs).
    lower, upper : tuple of float
        Box of the parameters over which cycle maps are built and plans optimised.
    heading_control : bool
        True when the heading is set directly by the gait (external swimmer's mean
        beat axis) instead of accumulating the per-cycle rotation.
    """

    swimmer: str
    names: tuple
    lower: tuple
    upper: tuple
    heading_control: bool = False

    @property
    def dim(self) -> int:
        """Number of parameters."""
        return len(self.names)

    def check(self, p) -> np.ndarray:
        """``p`` as a float array inside the box (ValueError naming the parameter otherwise)."""
        p = np.asarray(p, dtype=float).ravel()
        if p.size != self.dim:
            raise ValueError(f"gait parameters must have {self.dim} entries {self.names}, got {p.size}")
        for name, v, lo, hi in zip(self.names, p, self.lower, self.upper):
            if not (lo - 1e-9 <= v <= hi + 1e-9):
                raise ValueError(f"gait parameter {name} = {v:.6g} outside [{lo}, {hi}]")
        return np.clip(p, self.lower, self.upper)

    def gait(self, p, heading: float = 0.0):  # pragma: no cover - abstract
        """The gait of parameters ``p``."""
        raise NotImplementedError

    def spec(self, p, heading: float = 0.0) -> str:
        """CLI SPEC string of the gait of parameters ``p`` (``parse_gait_spec`` round trip)."""
        return self.gait(p, heading).spec()

    def describe(self, p, heading: float = 0.0) -> dict:
        """JSON-ready parameters of one gait (family parameters and the gait's own)."""
        return dict(zip(self.names, map(float, np.asarray(p, dtype=float).ravel())))


@dataclass(frozen=True)
class InternalSineFamily(GaitFamily):
    """Internal swimmer: ``alpha = s A + A sin(2 pi t - asin s)`` (alpha(0) = 0), p = (A, s).

    The default box ``A in [0.2, 0.82]``, ``s in [-0.9, 0.9]`` keeps
    ``max |alpha| = A (1 + |s|) <= 1.558 < pi/2``.
    """

    swimmer: str = "internal"
    names: tuple = ("amplitude", "skew")
    lower: tuple = (0.2, -0.9)
    upper: tuple = (0.82, 0.9)

    def gait(self, p, heading: float = 0.0) -> Sinusoid:
        """The :class:`~swimoc.gaits.Sinusoid` ``A sin(2 pi t - asin s) + s A``."""
        A, s = (float(v) for v in np.asarray(p, dtype=float).ravel())
        return Sinusoid(A, offset=s * A, phase=-math.asin(s))

    def describe(self, p, heading: float = 0.0) -> dict:
        """Amplitude, skew, offset and phase of the gait."""
        A, s = (float(v) for v in np.asarray(p, dtype=float).ravel())
        return {"amplitude": A, "skew": s, "offset": s * A, "phase": -math.asin(s)}


@dataclass(frozen=True)
class ExternalSineFamily(GaitFamily):
    """External swimmer: ``phi = theta + A sin(2 pi t)``, p = (A,), heading theta set by the planner."""

    swimmer: str = "external"
    names: tuple = ("amplitude",)
    lower: tuple = (0.3, )
    upper: tuple = (1.8, )
    heading_control: bool = True

    def gait(self, p, heading: float = 0.0) -> Sinusoid:
        """The :class:`~swimoc.gaits.Sinusoid` ``theta + A sin(2 pi t)``."""
        (A,) = (float(v) for v in np.asarray(p, dtype=float).ravel())
        return Sinusoid(A, offset=float(heading))

    def describe(self, p, heading: float = 0.0) -> dict:
        """Amplitude and mean beat axis."""
        (A,) = (float(v) for v in np.asarray(p, dtype=float).ravel())
        return {"amplitude": A, "axis": float(heading)}


def family_for(swimmer: str) -> GaitFamily:
    """The default planning family of ``swimmer`` ('internal' or 'external')."""
    return PLANNING_FAMILIES[PLANNING_FAMILIES.check(swimmer, "swimmer")]()


#: The default planning gait family (a class) of each swimmer.
PLANNING_FAMILIES = Registry("planning gait family", {"internal": InternalSineFamily, "external": ExternalSineFamily})
