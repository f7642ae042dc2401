"""Result objects of the simulation and periodic-orbit solvers."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

__all__ = ["Trajectory", "OrbitResult", "SolverError", "cycle_start_points", "path_circle", "STATUSES"]

#: Values of :attr:`OrbitResult.status`: ``'success'`` (converged to the stated tolerance) or
#: ``'not_converged'`` (the error estimate exceeds the tolerance at the highest resolution allowed).
STATUSES = ("success", "not_converged")


class SolverError(RuntimeError):
    """A solver did not converge; carries the solver's ``status`` and ``message``."""

    def __init__(self, message: str, status: str = "failed", stats: Mapping[str, Any] | None = None) -> None:
        super().__init__(f"{message} (status: {status})")
        self.status = status
        self.message = message
        self.stats = dict(stats or {})


def _rot(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def cycle_start_points(dQ: np.ndarray, dphi: float, cycles: int) -> np.ndarray:
    """Cycle-start points ``Q_n = sum_{k<n} R(k dphi) dQ``, n = 0..cycles, shape (cycles+1, 2).

    The composition rule ``Delta_n Q = R(dphi)^n Delta_0 Q`` (eq. delta_n).
    """
    if isinstance(cycles, bool) or int(cycles) != cycles or cycles < 0:
        raise ValueError(f"cycles must be a non-negative integer, got {cycles!r}")
    n = np.arange(int(cycles))
    c, s = np.cos(n * dphi), np.sin(n * dphi)
    steps = np.column_stack([c * dQ[0] - s * dQ[1], s * dQ[0] + c * dQ[1]])
    return np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])


def path_circle(dQ: np.ndarray, dphi: float) -> tuple[np.ndarray, float] | None:
    """Centre and radius of the circle through the cycle-start points (None if dphi == 0).

    The points ``Q_n = (I - R)^-1 (I - R^n) dQ`` lie on the circle of centre
    ``(I - R(dphi))^-1 dQ = R(pi/2 - dphi/2) dQ / (2 sin(dphi/2))`` and radius
    ``|dQ| / (2 |sin(dphi/2)|)``.
    """
    s = np.sin(dphi / 2.0)
    if abs(s) < 1e-14:
        return None
    radius = float(np.linalg.norm(dQ) / (2.0 * abs(s)))
    return _rot(np.pi / 2.0 - dphi / 2.0) @ np.asarray(dQ) / (2.0 * s), radius


@dataclass(frozen=True)
class Trajectory:
    """Samples of a solution in time.

    ``t`` (nt,), states ``x`` (nx, nt), algebraics ``z`` (nz, nt), inputs
    ``u`` (nu, nt) and named ``outputs`` (each (nt,) or (dim, nt)).
    """

    t: np.ndarray
    x: np.ndarray
    z: np.ndarray
    u: np.ndarray
    outputs: Mapping[str, np.ndarray]
    x_names: tuple[str, ...]
    z_names: tuple[str, ...]
    u_names: tuple[str, ...]

    def __getitem__(self, name: str) -> np.ndarray:
        """A state, algebraic, input or output by name."""
        if name in self.outputs:
            return self.outputs[name]
        for names, arr in ((self.x_names, self.x), (self.z_names, self.z), (self.u_names, self.u)):
            if name in names:
                return arr[names.index(name)]
        if name == "Q":
            return self.x[[self.x_names.index("Qx"), self.x_names.index("Qy")]]
        raise KeyError(f"no variable {name!r}; have outputs {sorted(self.outputs)}, states {self.x_names[-3:]}, ...")

    def modal(self, n_modes: int) -> np.ndarray:
        """Tail modal amplitudes ``c`` (n_modes, nt)."""
        return self.x[:n_modes]


@dataclass(frozen=True)
class OrbitResult:
    """The periodic regime of a swimmer under a periodic gait.

    Attributes
    ----------
    dQ : (2,) array
        Cargo displacement over one period.  External swimmer: lab frame.
        Internal swimmer: frame in which phi = 0 at the start of the cycle.
    dphi : float
        Net rotation of the cargo per period (counter-clockwise positive).
    trajectory : Trajectory
        One period of the periodic regime, Q(0) = 0.
    torque : (nt,) array
        ``tau~`` over the cycle (the external torque / eps, or the joint torque / eps).
    torque_max : float
        max |tau~| over the cycle.
    method, discretisation : str, dict
        Solver and resolution (nodes, time samples or intervals/degree).
    residual : float
        Solver residual (max-norm of the discrete equations) and
        ``convergence`` a dict of convergence indicators.
    model : dict
        Swimmer, drive and parameters.
    status : {'success', 'not_converged'}
        scipy's convention: ``success`` is ``status == 'success'``; ``message``
        says why not (the resolution reached and the one needed).
    error_estimate : float or None
        Embedded estimate of the relative discretisation error of dQ and dphi
        (against ``max(|dQ|, |dphi|)``); ``error_detail`` holds ``dQ`` and
        ``dphi`` (absolute estimates), ``tol`` (the relative tolerance it was
        held to), ``method`` (how it was estimated) and ``history`` (the
        resolutions tried, with their dQ and dphi).
    floquet_multipliers : (n,) complex array
        Floquet multipliers of the periodic states under the drive used
        (eigenvalues of the one-period monodromy of the linearised dynamics);
        ``neutral`` names the multipliers equal to 1 by symmetry (e.g. the
        free mean angle of the external torque drive) and ``stable`` says
        whether every other multiplier lies inside the unit circle.
    warnings : list of str
        Model-validity warnings (filled by :mod:`swimoc.validity` where used).
    """

    dQ: np.ndarray
    dphi: float
    trajectory: Trajectory
    torque: np.ndarray
    torque_max: float
    method: str
    discretisation: Mapping[str, Any]
    residual: float
    convergence: Mapping[str, Any]
    model: Mapping[str, Any]
    basis: Any = field(repr=False, default=None)
    wall_s: float = 0.0
    status: str = "success"
    message: str = "converged"
    error_estimate: float | None = None
    error_detail: Mapping[str, Any] = field(default_factory=dict)
    floquet_multipliers: np.ndarray | None = field(repr=False, default=None)
    neutral: Mapping[str, complex] = field(default_factory=dict)
    stable: bool | None = None
    warnings: list = field(default_factory=list)

    @property
    def success(self) -> bool:
        """True when :attr:`status` is ``'success'`` (the error estimate holds the tolerance)."""
        return self.status == "success"

    def raise_for_status(self) -> "OrbitResult":
        """Return self if successful, else raise :class:`SolverError` with the status and message."""
        if not self.success:
            raise SolverError(self.message, status=self.status)
        return self

    @property
    def t(self) -> np.ndarray:
        """Sample times on one period."""
        return self.trajectory.t

    def sample(self, name: str, t: np.ndarray | None = None) -> np.ndarray:
        """Any state/algebraic/input/output over the cycle by name (see :class:`Trajectory`).

        Without ``t``: the values on the solver's own grid (:attr:`t`).  With
        ``t``: interpolated at those times (modulo the period for periodic
        variables; Q and a drifting phi continue by their per-cycle drift, which
        for Q is exact only when dphi = 0 -- use :meth:`path` for curved paths):
        trigonometric interpolation for the spectral solver, piecewise linear
        otherwise.
        """
        v = np.asarray(self.trajectory[name], dtype=float)
        if t is None:
            return v
        t = np.asarray(t, dtype=float)
        n_cyc = np.floor(t)
        tau = t - n_cyc
        grid = self.trajectory.t
        if grid[-1] >= 1.0 - 1e-14:  # closed grid (collocation): drop the duplicate end point
            grid, v = grid[:-1], v[..., :-1]
        drift = {"phi": self.dphi, "Qx": self.dQ[0], "Qy": self.dQ[1]}.get(name, 0.0)
        if name == "Q":
            drift = self.dQ[:, None]
        ramp = drift * grid if np.ndim(drift) == 0 else drift * grid[None, :]
        per = v - ramp
        if self.method == "spectral":
            F = np.fft.rfft(per, axis=-1)
            k = np.arange(F.shape[-1])
            w = np.where((k == 0) | ((per.shape[-1] % 2 == 0) & (k == F.shape[-1] - 1)), 1.0, 2.0)
            E = np.exp(2j * np.pi * np.multiply.outer(tau.ravel(), k))
            vals = (np.tensordot(F * w, E.T, axes=(-1, 0))).real / per.shape[-1]
            vals = vals.reshape(per.shape[:-1] + t.shape)
        else:
            vals = np.interp(tau.ravel(), grid, per, period=1.0) if per.ndim == 1 else np.vstack(
                [np.interp(tau.ravel(), grid, row, period=1.0) for row in per])
            vals = vals.reshape(per.shape[:-1] + t.shape)
        if np.ndim(drift) == 0:
            return vals + drift * t
        return vals + drift.reshape(-1, *([1] * t.ndim)) * t

    def tail_shape(self, x: np.ndarray, index: int | slice | None = None) -> np.ndarray:
        """Tail deflection ``y(x, t_j)`` in the tail frame, shape (len(x), nt)."""
        c = self.trajectory.modal(self.basis.n_modes)
        if index is not None:
            c = c[:, index]
        return self.basis.shape(c, x)

    def path(self, cycles: int) -> np.ndarray:
        """Cycle-start points Q_n, n = 0..cycles (shape (cycles+1, 2)), see :func:`cycle_start_points`.

        ``Delta_n Q = R(dphi)^n Delta_0 Q`` (eq. delta_n) so the points lie on a
        circle when dphi != 0 and on a line otherwise.
        """
        return cycle_start_points(self.dQ, self.dphi, cycles)

    def circle(self) -> tuple[np.ndarray, float] | None:
        """Centre and radius of the circle through the cycle-start points (:func:`path_circle`)."""
        return path_circle(self.dQ, self.dphi)

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Arrays for storage (:func:`swimoc.io.save_arrays`): samples of every variable."""
        tr = self.trajectory
        out = {"t": tr.t, "x": tr.x, "z": tr.z, "u": tr.u, "dQ": self.dQ, "dphi": np.array(self.dphi),
               "torque": self.torque}
        out.update({f"out_{k}": np.asarray(v) for k, v in tr.outputs.items()})
        return out

    def save(self, path) -> Any:
        """Store as ``path.npz`` + ``path.json`` (summary, model, variable names, provenance)."""
        from swimoc.io import save_arrays

        meta = {"summary": self.summary(), "model": dict(self.model), "x_names": list(self.trajectory.x_names),
                "z_names": list(self.trajectory.z_names), "u_names": list(self.trajectory.u_names)}
        return save_arrays(path, self.to_arrays(), meta)

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (floats and lists)."""
        return {
            "dQ": [float(v) for v in self.dQ],
            "dphi": float(self.dphi),
            "torque_max": float(self.torque_max),
            "method": self.method,
            "discretisation": dict(self.discretisation),
            "residual": float(self.residual),
            "convergence": {k: (float(v) if np.isscalar(v) else v) for k, v in self.convergence.items()},
            "wall_s": float(self.wall_s),
            "success": bool(self.success),
            "status": self.status,
            "message": self.message,
            "error_estimate": None if self.error_estimate is None else float(self.error_estimate),
            "error_detail": _jsonable(self.error_detail),
            "stable": None if self.stable is None else bool(self.stable),
            "floquet_multipliers": None if self.floquet_multipliers is None else
            [[float(np.real(m)), float(np.imag(m))] for m in self.floquet_multipliers],
            "neutral_multipliers": {k: [float(np.real(m)), float(np.imag(m))] for k, m in self.neutral.items()},
            "warnings": list(self.warnings),
        }

    # -- PyData (swimoc.xarray_io, swimoc.dimensional) --
    def to_xarray(self, swimmer=None, n_s: int = 41):
        """As an ``xarray.Dataset`` (coords t, s; CF units; physical with ``swimmer``): :mod:`swimoc.xarray_io`."""
        from swimoc.xarray_io import orbit_to_xarray

        return orbit_to_xarray(self, swimmer, n_s)

    def dimensional(self, swimmer) -> dict:
        """The ``dimensional`` block for a physical ``swimmer``: :func:`swimoc.dimensional.dimensional_block`."""
        from swimoc.dimensional import dimensional_block

        return dimensional_block(swimmer, self)

    def _repr_html_(self) -> str:
        """Short HTML summary (what a notebook shows)."""
        from swimoc.xarray_io import result_html

        return result_html(self)


def _jsonable(v):
    """Floats, lists and dicts of a nested mapping (numpy scalars and arrays converted)."""
    if isinstance(v, Mapping):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return v
