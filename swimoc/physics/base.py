"""What the two swimmer models share: parameters, tail basis, drives, inputs."""

from __future__ import annotations

import math

import warnings

import casadi as ca
import numpy as np

from swimoc.params import Params
from swimoc.physics.dae import SwimmerDAE
from swimoc.physics.tail import TailBasis, tail_basis
from swimoc.registry import DRIVES, swimmer

__all__ = ["SwimmerModel", "DRIVES", "DEFAULT_MODES", "PARAM_NAMES", "unit_vectors", "check_drive", "resolve_modes"]

#: The numbers that enter the models' equations, in the order of :meth:`SwimmerModel.param_values`.
PARAM_NAMES = ("eps", "rho", "gamma", "eta", "eta_rot")

#: Parametric DAEs (parameters as CasADi symbols), one per (model class, drive, modes).
_PARAMETRIC: dict = {}


class _SymbolicParams:
    """Stand-in for :class:`Params` whose numbers are CasADi symbols (one vector ``p``)."""

    def __init__(self) -> None:
        self.p = ca.SX.sym("p", len(PARAM_NAMES))
        for i, name in enumerate(PARAM_NAMES):
            setattr(self, name, self.p[i])

#: Default number of tail modes of the external swimmer (the registry's ``default_modes``; see
#: tests/test_external.py::test_default_resolution_within_1e3_of_converged and results/convergence).
DEFAULT_MODES = swimmer("external").default_modes


def _sinusoid_class():
    """:class:`swimoc.gaits.Sinusoid` (imported on first use)."""
    if not _SINUSOID:
        from swimoc.gaits.sinusoid import Sinusoid

        _SINUSOID.append(Sinusoid)
    return _SINUSOID[0]


_SINUSOID: list = []


def _gait_call():
    """:meth:`swimoc.gaits.Gait.__call__` (gaits that keep it evaluate ``_eval`` on times wrapped to [0, 1))."""
    if len(_SINUSOID) < 2:
        from swimoc.gaits.base import Gait

        _sinusoid_class()
        _SINUSOID.append(Gait.__call__)
    return _SINUSOID[1]


#: Buffered mapped CasADi functions ``t -> (f, f')`` of expression gaits, keyed by (text, rows, samples).
_EXPR: dict = {}


def _expression_rows(gait, t: np.ndarray, rows: int) -> list | None:
    """An expression gait (:class:`~swimoc.gaits.Expression`) and its rate at ``t`` in [0, 1) in one buffered call
    of its CasADi functions (the same graphs as its ``_eval``, without two mapped calls and DM conversions)."""
    if t.size < 16 or not (t[0] >= 0.0 and t[-1] < 1.0) or not isinstance(getattr(gait, "text", None), str):
        return None
    key = (gait.text, rows, t.size)
    fn = _EXPR.get(key)
    if fn is None:
        if not (np.all(t >= 0.0) and np.all(t < 1.0)):
            return None
        from swimoc.physics.dae import _Buffered

        ts = ca.SX.sym("t")
        outs = [gait.casadi_function(k)(ts) for k in range(rows)]
        fn = _Buffered(ca.Function("gait_rows", [ts], outs).map(t.size))
        if len(_EXPR) >= 32:
            _EXPR.pop(next(iter(_EXPR)))
        _EXPR[key] = fn
    return [r.ravel() for r in fn(t.reshape(1, -1))]


#: ``(2 pi t, sin 2 pi t, cos 2 pi t)`` of recent sample grids, keyed by the grid's bytes.
_TRIG: dict = {}


def _sinusoid_rows(gait, t: np.ndarray, rows: int) -> tuple | None:
    """A :class:`~swimoc.gaits.Sinusoid` and its rate at ``t`` in [0, 1), the same arithmetic as its ``_eval``,
    with ``sin``/``cos`` of ``2 pi t`` cached per grid (reused when the phase is 0); None for other times."""
    if t.size < 16 or not (t[0] >= 0.0 and t[-1] < 1.0):
        return None
    key = t.tobytes()
    hit = _TRIG.get(key)
    if hit is None:
        if not (np.all(t >= 0.0) and np.all(t < 1.0)):  # (wrapping would change the times)
            return None
        x0 = (2.0 * math.pi) * t
        hit = (x0, np.sin(x0), np.cos(x0))
        if len(_TRIG) >= 16:
            _TRIG.pop(next(iter(_TRIG)))
        _TRIG[key] = hit
    x0, s0, c0 = hit
    a, phase = gait.amplitude, gait.phase
    if phase == 0.0:  # x = 2 pi t + 0.0 is 2 pi t: the cached values
        sn, cs = s0, (c0 if rows > 1 else None)
    else:
        x = x0 + phase
        sn, cs = np.sin(x), (np.cos(x) if rows > 1 else None)
    return (a * 1.0) * sn + gait.offset, (None if cs is None else (a * (2.0 * math.pi)) * cs)


def unit_vectors(angle: ca.SX) -> tuple[ca.SX, ca.SX]:
    """``e_a = (cos a, sin a)`` and ``e_a_perp = (-sin a, cos a)``."""
    return ca.vertcat(ca.cos(angle), ca.sin(angle)), ca.vertcat(-ca.sin(angle), ca.cos(angle))


def resolve_modes(modes: int | None, nodes: int | None) -> int | None:
    """``modes``, or its deprecated alias ``nodes`` (with a DeprecationWarning); ValueError if they disagree."""
    if nodes is None:
        return modes
    warnings.warn("nodes= is deprecated, use modes= (number of tail modes)", DeprecationWarning, stacklevel=3)
    if modes is not None and modes != nodes:
        raise ValueError(f"modes={modes!r} and its deprecated alias nodes={nodes!r} disagree")
    return nodes


def check_drive(drive: str) -> str:
    """Return ``drive`` if it is 'angle' or 'torque', else raise ValueError naming it."""
    if drive not in DRIVES:
        raise ValueError(f"drive must be one of {DRIVES}, got {drive!r}")
    return drive


class SwimmerModel:
    """Base of :class:`ExternalSwimmer` and :class:`InternalSwimmer`.

    Parameters
    ----------
    params : Params
        Non-dimensional numbers (eps, rho, gamma, eta, eta_rot).
    drive : {'angle', 'torque'}
        Prescribed angle (phi or alpha) or prescribed torque tau~.
    modes : int, optional
        Number of tail modes N of the Legendre-Galerkin discretisation
        (default: the swimmer family's ``default_modes`` in :mod:`swimoc.registry`).
    nodes : int, optional
        Deprecated name of ``modes``.
    """

    kind = "swimmer"
    #: default collocation intervals per period (periodic collocation solver)
    default_intervals = 64
    #: name of the actuated angle ('phi' or 'alpha')
    angle = "phi"

    def __init__(self, params: Params, drive: str = "angle", modes: int | None = None, *,
                 nodes: int | None = None) -> None:
        if not isinstance(params, Params):
            raise TypeError(f"params must be a swimoc.Params, got {type(params).__name__}")
        modes = resolve_modes(modes, nodes)
        if modes is None:
            modes = swimmer(self.kind).default_modes
        self.params = params
        self.drive = check_drive(drive)
        self.basis: TailBasis = tail_basis(modes)
        self.modes = self.basis.n_modes
        self.dae: SwimmerDAE = self._build()

    @property
    def nodes(self) -> int:
        """Number of tail modes (old name of :attr:`modes`)."""
        return self.modes

    def _build(self) -> SwimmerDAE:  # pragma: no cover - abstract
        raise NotImplementedError

    def param_values(self) -> np.ndarray:
        """The parameter vector of :meth:`parametric_dae`: values of :data:`PARAM_NAMES`."""
        return np.array([getattr(self.params, k) for k in PARAM_NAMES], dtype=float)

    def parametric_dae(self):
        """``(dae, p)``: this model's DAE with the parameters as the CasADi symbol vector ``p``, or None.

        One symbolic build per (model class, drive, modes) serves every
        parameter value (solvers cache their compiled functions on it); the
        numbers are passed as :meth:`param_values`.  None when the model's
        equations cannot take symbolic parameters.
        """
        key = (type(self), self.drive, self.modes)
        if key not in _PARAMETRIC:
            shell = object.__new__(type(self))
            shell.__dict__.update({k: v for k, v in self.__dict__.items() if k in ("drive", "basis", "modes")})
            shell.params = _SymbolicParams()
            shell._symbolic_params = True
            try:
                dae = shell._build()
            except (TypeError, NotImplementedError, RuntimeError):
                _PARAMETRIC[key] = None
            else:
                _PARAMETRIC[key] = (dae, shell.params.p)
        return _PARAMETRIC[key]

    def quasi_static(self) -> ca.Function:
        """``(x, u) -> (c, z)``: the tail in quasi-static equilibrium (c' = 0) for given angles and input.

        The leading-order (eps -> 0) state: the tail's modal amplitudes solve
        ``c' = 0`` together with the cargo balances.  Used to start Newton
        iterations of torque drives (cached).
        """
        cache = self.__dict__.setdefault("_qs_cache", {})
        if "f" not in cache:
            dae, N = self.dae, self.nodes
            c, z = dae.x[:N], dae.z
            w = ca.vertcat(c, z)
            g = ca.vertcat(dae.ode[:N], dae.alg)
            rest = ca.vertcat(dae.x[N:], dae.u)
            G = ca.Function("G", [w, rest], [g])
            rf = ca.rootfinder("qs", "newton", G, {"abstol": 1e-12, "error_on_fail": False})
            xr, ur = ca.MX.sym("x", dae.nx), ca.MX.sym("u", dae.nu)
            sol = rf(ca.DM.zeros(w.numel()), ca.vertcat(xr[N:], ur))
            cache["f"] = ca.Function("quasi_static", [xr, ur], [sol[:N], sol[N:]], ["x", "u"], ["c", "z"])
        return cache["f"]

    def check_gait(self, gait) -> None:
        """Reject gaits the model cannot take (overridden by the internal swimmer)."""

    def check_orbit(self, orbit) -> None:
        """Reject solutions outside the model's validity (overridden by the internal swimmer)."""

    def inputs(self, gait, t: np.ndarray) -> np.ndarray:
        """Drive inputs at times ``t``: ``(angle, angle rate)`` or ``(tau~,)``, shape (nu, nt)."""
        t = np.asarray(t, dtype=float).ravel()
        u = np.empty((2 if self.drive == "angle" else 1, t.size))
        if type(gait) is (_SINUSOID[0] if _SINUSOID else _sinusoid_class()):
            rows = _sinusoid_rows(gait, t, u.shape[0])
        elif hasattr(gait, "casadi_function") and getattr(type(gait), "__call__", None) is _gait_call() \
                and u.shape[0] <= 2:
            rows = _expression_rows(gait, t, u.shape[0])
        else:
            rows = None
        if rows is not None:
            u[0] = rows[0]
            if self.drive == "angle":
                u[1] = rows[1]
        else:
            u[0] = gait(t)
            if self.drive == "angle":
                u[1] = gait(t, 1)
        if not math.isfinite(float(u.sum())) and not np.all(np.isfinite(u)):  # (the sum: one cheap reduction)
            raise ValueError("gait evaluates to NaN or inf")
        return u

    def describe(self) -> dict:
        """JSON-ready description of the model and its discretisation."""
        cache = self.__dict__.setdefault("_describe", {})
        if "d" not in cache:
            cache["d"] = {"swimmer": self.kind, "drive": self.drive, "modes": self.modes, "nodes": self.modes,
                          "discretisation": "Legendre-Galerkin (clamped-free modes)", "params": self.params.to_dict()}
        d = dict(cache["d"])
        d["params"] = dict(d["params"])
        return d

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.params!r}, drive={self.drive!r}, modes={self.modes})"
