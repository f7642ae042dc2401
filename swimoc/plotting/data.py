"""Plain-array view of a periodic orbit: what the plots need, storable in an ``.npz``.

Every plotting function takes either a live :class:`swimoc.solvers.OrbitResult`
or an :class:`OrbitData`; :func:`as_orbit_data` converts.  ``OrbitData`` holds
one period of samples (endpoint included, ``t[0] = 0``, ``t[-1] = 1``) and the
tail shape on a fixed grid of arc lengths, so a figure can be redrawn from the
stored arrays alone (:meth:`OrbitData.to_arrays` / :meth:`OrbitData.from_arrays`),
without the model, the tail basis or CasADi.

Several periods are reconstructed from one (paper, eq. ``delta_n``): with
``R(a)`` the rotation by ``a``,

* external swimmer: ``phi`` periodic, ``Q(t + n) = Q(t) + n dQ``;
* internal swimmer: ``phi(t + n) = phi(t) + n dphi`` and
  ``Q(t + n) = Q_n + R(n dphi) Q(t)``, ``Q_n`` the cycle-start points.

The general formula (the second) covers both: for the external swimmer
``dphi = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Mapping

import numpy as np

from swimoc.registry import swimmer, swimmer_names
from swimoc.solvers.result import cycle_start_points, path_circle

__all__ = ["OrbitData", "as_orbit_data", "rotation"]

_ARRAY_FIELDS = ("t", "angle", "angle_dot", "phi", "Q", "dQ", "tail_x", "tail_y", "torque")
_SCALAR_FIELDS = ("rho", "dphi")
_STRING_FIELDS = ("kind", "actuation")


def rotation(angle: float) -> np.ndarray:
    """Rotation matrix ``R(angle)`` (counter-clockwise), shape (2, 2)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True, eq=False)
class OrbitData:
    """One period of a periodic orbit as plain arrays (see the module docstring).

    Attributes
    ----------
    kind : {'external', 'internal'}
        Which swimmer.
    actuation : {'phi', 'alpha'}
        Name of the actuated angle (the vertical coordinate of the motility map).
    rho : float
        Cargo radius over tail length.
    t : (nt,) array
        Sample times of one period, ``t[0] = 0``, ``t[-1] = 1``.
    angle, angle_dot : (nt,) arrays
        Actuated angle (``phi`` external, ``alpha`` internal) and its rate.
    phi : (nt,) array
        Cargo orientation (equal to ``angle`` for the external swimmer).
    Q : (2, nt) array
        Cargo centre, ``Q[:, 0] = 0``.
    dQ : (2,) array
        Displacement per period (internal: in the frame where ``phi = phi(0)``).
    dphi : float
        Rotation of the cargo per period (counter-clockwise positive).
    tail_x : (nx,) array
        Arc-length grid on the tail, 0..1.
    tail_y : (nx, nt) array
        Tail deflection ``y(x, t)`` in the tail frame.
    torque : (nt,) array
        ``tau~`` over the period.
    """

    kind: str
    actuation: str
    rho: float
    t: np.ndarray
    angle: np.ndarray
    angle_dot: np.ndarray
    phi: np.ndarray
    Q: np.ndarray
    dQ: np.ndarray
    dphi: float
    tail_x: np.ndarray
    tail_y: np.ndarray
    torque: np.ndarray

    def __post_init__(self) -> None:
        if self.kind not in swimmer_names():
            raise ValueError(f"kind must be one of {swimmer_names()}, got {self.kind!r}")
        if self.actuation not in ("phi", "alpha"):
            raise ValueError(f"actuation must be 'phi' or 'alpha', got {self.actuation!r}")
        for name in _ARRAY_FIELDS:
            arr = np.array(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"OrbitData.{name} contains NaN or inf")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "rho", float(self.rho))
        object.__setattr__(self, "dphi", float(self.dphi))
        nt = self.t.size
        if self.t.ndim != 1 or nt < 3:
            raise ValueError("OrbitData.t must be 1-D with at least 3 samples")
        for name in ("angle", "angle_dot", "phi", "torque"):
            if getattr(self, name).shape != (nt,):
                raise ValueError(f"OrbitData.{name} must have shape ({nt},), got {getattr(self, name).shape}")
        if self.Q.shape != (2, nt):
            raise ValueError(f"OrbitData.Q must have shape (2, {nt}), got {self.Q.shape}")
        if self.dQ.shape != (2,):
            raise ValueError(f"OrbitData.dQ must have shape (2,), got {self.dQ.shape}")
        if self.tail_y.shape != (self.tail_x.size, nt):
            raise ValueError(f"OrbitData.tail_y must have shape ({self.tail_x.size}, {nt}), got {self.tail_y.shape}")

    # ------------------------------------------------------------------ builders
    @classmethod
    def from_orbit(cls, orbit: Any, tail_points: int = 41) -> "OrbitData":
        """Sample an :class:`~swimoc.solvers.OrbitResult` (endpoint ``t = 1`` appended if missing).

        ``tail_points`` uniform arc lengths on ``[0, 1]`` carry the tail shape.
        """
        if int(tail_points) != tail_points or tail_points < 2:
            raise ValueError(f"tail_points must be an integer >= 2, got {tail_points!r}")
        kind = str(orbit.model.get("swimmer", "external"))
        actuation = swimmer(kind).angle
        t = np.asarray(orbit.t, dtype=float)
        angle = np.asarray(orbit.sample(actuation), dtype=float)
        angle_dot = np.asarray(orbit.sample(actuation + "dot"), dtype=float)
        phi = np.asarray(orbit.sample("phi"), dtype=float)
        Q = np.vstack([orbit.sample("Qx"), orbit.sample("Qy")]).astype(float)
        Q = Q - Q[:, :1]
        x = np.linspace(0.0, 1.0, int(tail_points))
        y = np.asarray(orbit.tail_shape(x), dtype=float)
        torque = np.asarray(orbit.torque, dtype=float)
        dQ = np.asarray(orbit.dQ, dtype=float)
        dphi = float(orbit.dphi)
        if t[-1] < 1.0 - 1e-9:  # spectral grid j/M: close the period
            t = np.append(t, 1.0)
            angle = np.append(angle, angle[0])
            angle_dot = np.append(angle_dot, angle_dot[0])
            phi = np.append(phi, phi[0] + dphi)
            Q = np.hstack([Q, Q[:, :1] + dQ[:, None]])
            y = np.hstack([y, y[:, :1]])
            torque = np.append(torque, torque[0])
        rho = float(orbit.model["params"]["rho"])
        return cls(kind=kind, actuation=actuation, rho=rho, t=t, angle=angle, angle_dot=angle_dot, phi=phi,
                   Q=Q, dQ=dQ, dphi=dphi, tail_x=x, tail_y=y, torque=torque)

    def to_arrays(self, prefix: str = "") -> dict[str, np.ndarray]:
        """The fields as named numpy arrays (``prefix + name``), for :func:`swimoc.io.save_arrays`.

        Strings are stored as numpy unicode scalars, so the ``.npz`` loads with
        ``allow_pickle=False``.
        """
        out: dict[str, np.ndarray] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[prefix + f.name] = np.asarray(v, dtype=str if f.name in _STRING_FIELDS else float)
        return out

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray], prefix: str = "") -> "OrbitData":
        """Inverse of :meth:`to_arrays`."""
        kw: dict[str, Any] = {}
        for f in fields(cls):
            key = prefix + f.name
            if key not in arrays:
                raise KeyError(f"stored orbit {prefix!r} lacks array {key!r}")
            v = np.asarray(arrays[key])
            if f.name in _STRING_FIELDS:
                kw[f.name] = str(v)
            elif f.name in _SCALAR_FIELDS:
                kw[f.name] = float(v)
            else:
                kw[f.name] = v
        return cls(**kw)

    # ------------------------------------------------------------------ derived
    @property
    def theta(self) -> np.ndarray:
        """Tail-axis angle: ``phi`` (clamped tail, external) or ``phi + alpha`` (hinged, internal), shape (nt,)."""
        return self.phi + self.angle if swimmer(self.kind).hinged else self.phi

    def cycle_starts(self, cycles: int) -> np.ndarray:
        """Cycle-start points ``Q_n``, n = 0..cycles, shape (cycles + 1, 2) (eq. ``delta_n``)."""
        return cycle_start_points(self.dQ, self.dphi, _check_cycles(cycles))

    def over_cycles(self, cycles: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Times, actuated angle, cargo angle and lab-frame ``Q`` over ``cycles`` periods.

        Returns ``(t, angle, phi, Q)`` with shapes (m,), (m,), (m,), (2, m); the
        duplicated period endpoints are dropped except the last.
        """
        cycles = _check_cycles(cycles)
        if cycles == 0:
            return self.t[:1].copy(), self.angle[:1].copy(), self.phi[:1].copy(), self.Q[:, :1].copy()
        starts = self.cycle_starts(cycles)
        ts, angs, phis, Qs = [], [], [], []
        for k in range(cycles):
            sl = slice(None) if k == cycles - 1 else slice(0, -1)
            ts.append(self.t[sl] + k)
            angs.append(self.angle[sl])
            phis.append(self.phi[sl] + k * self.dphi)
            Qs.append(starts[k][:, None] + rotation(k * self.dphi) @ self.Q[:, sl])
        return np.concatenate(ts), np.concatenate(angs), np.concatenate(phis), np.hstack(Qs)

    def circle(self) -> tuple[np.ndarray, float] | None:
        """Centre and radius of the circle through the cycle-start points, or None if ``dphi`` ~ 0.

        See :func:`swimoc.solvers.result.path_circle`.
        """
        return path_circle(self.dQ, self.dphi)

    def curve(self) -> tuple[np.ndarray, np.ndarray]:
        """The boundary of Omega, ``(angle_dot, angle)`` over one period, endpoint not repeated."""
        return self.angle_dot[:-1].copy(), self.angle[:-1].copy()


def _check_cycles(cycles: int) -> int:
    if isinstance(cycles, bool) or int(cycles) != cycles or cycles < 0:
        raise ValueError(f"cycles must be a non-negative integer, got {cycles!r}")
    return int(cycles)


def as_orbit_data(orbit: Any) -> OrbitData:
    """Return ``orbit`` if it is an :class:`OrbitData`, else sample it with :meth:`OrbitData.from_orbit`."""
    if isinstance(orbit, OrbitData):
        return orbit
    return OrbitData.from_orbit(orbit)
