"""Cycle maps: gait parameters p -> one cycle's rigid motion, as a smooth CasADi function.

Over one cycle of a periodic gait the swimmer moves rigidly (in its periodic
regime) by ``dQ_body(p)`` in the frame of its heading at the cycle start and
turns by ``dphi(p)``, so the pose map is

    X <- X + R(phi) dQ_body(p),    phi <- phi + dphi(p)        (paper, eq. delta_n)

A :class:`CycleMap` holds a cubic B-spline interpolant (CasADi ``interpolant``,
twice differentiable, for IPOPT) of the per-cycle outputs

    dQx, dQy, dphi          the rigid motion (body frame at the cycle start)
    torque                  max |tau~| over the cycle (the torque bound is on it)
    excursion               max_t |Q(t) - Q(0)| over the cycle (obstacle margin)
    work                    int tau~ * (drive angle rate) dt over the cycle (actuation energy / eps)

built from direct periodic-orbit solves on a small grid (:func:`orbit_cycle_map`),
from a stored atlas (:func:`atlas_cycle_map`), or from the first-order theory
(:func:`first_order_cycle_map`).  Every map carries its error against the full
periodic orbit measured at off-grid points (:func:`measure_error`).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import casadi as ca
import numpy as np

from swimoc.params import Params
from swimoc.planning.family import GaitFamily, family_for
from swimoc.registry import swimmer as swimmer_family

__all__ = ["CycleMap", "OUTPUTS", "orbit_outputs", "orbit_cycle_map", "first_order_cycle_map",
           "atlas_cycle_map", "measure_error", "make_model"]

#: Outputs of a cycle map, in order.
OUTPUTS = ("dQx", "dQy", "dphi", "torque", "excursion", "work")


def make_model(swimmer: str, params: Params, nodes: int | None = None):
    """The angle-driven model of ``swimmer`` (the planner's gaits prescribe the angle)."""
    from swimoc.physics.external import ExternalSwimmer
    from swimoc.physics.internal import InternalSwimmer

    cls = {"internal": InternalSwimmer, "external": ExternalSwimmer}[swimmer]
    return cls(params, "angle") if nodes is None else cls(params, "angle", nodes)


def orbit_outputs(model, gait, intervals: int | None = None, rtol: float | None = None) -> np.ndarray:
    """The :data:`OUTPUTS` of one gait from its periodic orbit (raises if the solver fails).

    Parameters
    ----------
    model : SwimmerModel
        Angle-driven swimmer model.
    gait : Gait
    intervals : int, optional
        Collocation intervals (internal swimmer; default: adaptive).
    rtol : float, optional
        Tolerance of the orbit's error estimate (default the solver's, 1e-6).
    """
    from swimoc.solvers import periodic_orbit

    kw = {} if intervals is None else {"intervals": intervals}
    if rtol is not None:
        kw["rtol"] = rtol
    orb = periodic_orbit(model, gait, **kw)
    if not getattr(orb, "success", True):
        raise RuntimeError(f"periodic orbit failed for {gait.spec()}: {orb.message}")
    t = np.linspace(0.0, 1.0, 257)
    Q = np.vstack([orb.sample("Qx", t), orb.sample("Qy", t)])
    turns = swimmer_family(model.kind).turns
    if turns:  # curved path: integrate the periodic velocity exactly on the solver grid
        tr = orb.trajectory
        Q = np.vstack([tr["Qx"], tr["Qy"]])
    exc = float(np.max(np.hypot(Q[0] - Q[0, 0], Q[1] - Q[1, 0])))
    tt = orb.t
    rate = orb.sample(model.angle + "dot") if turns else gait(tt, 1)
    tau = np.asarray(orb.torque, dtype=float)
    if tau.size != tt.size:
        tau = orb.sample("torque")
    pw = tau * rate
    work = float(np.trapezoid(pw, tt)) if tt[-1] >= 1.0 - 1e-12 else float(np.mean(pw))
    return np.array([orb.dQ[0], orb.dQ[1], orb.dphi, orb.torque_max, exc, work])


@dataclass(frozen=True)
class CycleMap:
    """A smooth per-cycle map of a gait family (see the module docstring).

    Attributes
    ----------
    family : GaitFamily
    grid : tuple of arrays
        Interpolation grid per parameter.
    values : array (n_outputs, n1[, n2])
        Outputs on the grid.
    source : str
        'orbit-grid', 'atlas:<path>' or 'first-order'.
    swimmer, params : str, dict
    error : dict
        Measured error against the full orbit at off-grid points (see :func:`measure_error`).
    """

    family: GaitFamily
    grid: tuple
    values: np.ndarray
    source: str
    swimmer: str
    params: Mapping[str, Any]
    error: Mapping[str, Any] = field(default_factory=dict)
    build: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        vals = np.asarray(self.values, dtype=float)
        if not np.all(np.isfinite(vals)):
            raise ValueError("cycle map values contain NaN or inf (the grid leaves the model's validity)")
        grid = [list(map(float, g)) for g in self.grid]
        # CasADi wants the first grid dimension fastest, outputs fastest of all
        data = np.moveaxis(vals, 0, -1).transpose(*reversed(range(len(grid))), len(grid)).ravel()
        raw = ca.interpolant("cycle_map_bspline", "bspline", grid, data.tolist())
        # the B-spline is zero outside its grid: clamp the input (IPOPT may step 1e-8 past a bound)
        x = ca.MX.sym("p", len(grid))
        lo = ca.DM([g[0] for g in grid])
        hi = ca.DM([g[-1] for g in grid])
        f = ca.Function("cycle_map", [x], [raw(ca.fmin(ca.fmax(x, lo), hi))], ["p"], ["out"])
        object.__setattr__(self, "_f", f)

    @property
    def function(self) -> ca.Function:
        """CasADi ``p -> outputs`` (column of :data:`OUTPUTS`), cubic B-spline."""
        return self._f

    def __call__(self, p):
        """Outputs at ``p`` (CasADi symbol or numbers): a column of :data:`OUTPUTS`."""
        return self._f(p)

    def evaluate(self, p) -> dict:
        """Outputs at numeric ``p`` as a dict (name -> float)."""
        p = self.family.check(p)
        v = np.array(self._f(p)).ravel()
        return dict(zip(OUTPUTS, map(float, v)))

    def to_dict(self) -> dict:
        """JSON-ready description (no values)."""
        return {"source": self.source, "swimmer": self.swimmer, "params": dict(self.params),
                "family": type(self.family).__name__, "names": list(self.family.names),
                "grid": [list(map(float, g)) for g in self.grid], "error": dict(self.error),
                "build": dict(self.build), "outputs": list(OUTPUTS)}

    def save(self, path) -> Path:
        """Store as ``<path>.npz`` (grid, values) + ``<path>.json`` (metadata, provenance)."""
        path = _stem(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {f"grid{i}": np.asarray(g) for i, g in enumerate(self.grid)}
        np.savez(_with(path, ".npz"), values=self.values, **arrays)
        meta = self.to_dict()
        try:
            from swimoc.provenance import provenance

            meta["provenance"] = provenance()
        except Exception:  # noqa: BLE001 - provenance is best effort before robust's module lands
            meta["provenance"] = {"commit": "unknown"}
        _with(path, ".json").write_text(json.dumps(meta, indent=1))
        return _with(path, ".npz")

    @classmethod
    def load(cls, path) -> "CycleMap":
        """Read a map stored by :meth:`save`."""
        path = _stem(path)
        meta = json.loads(_with(path, ".json").read_text())
        with np.load(_with(path, ".npz")) as z:
            grid = tuple(np.array(z[f"grid{i}"]) for i in range(len(meta["grid"])))
            values = np.array(z["values"])
        return cls(family=family_for(meta["swimmer"]), grid=grid, values=values, source=meta["source"],
                   swimmer=meta["swimmer"], params=meta["params"], error=meta.get("error", {}),
                   build=meta.get("build", {}))


def _stem(path) -> Path:
    """``path`` without a trailing ``.npz`` / ``.json`` (names may contain other dots, e.g. ``rho0.2``)."""
    path = Path(path)
    for suffix in (".npz", ".json"):
        if path.name.endswith(suffix):
            return path.with_name(path.name[: -len(suffix)])
    return path


def _with(stem: Path, suffix: str) -> Path:
    return stem.with_name(stem.name + suffix)


def _default_grid(family: GaitFamily, sizes) -> tuple:
    return tuple(np.linspace(lo, hi, n) for lo, hi, n in zip(family.lower, family.upper, sizes))


def _evaluate_grid(func, family: GaitFamily, grid: tuple) -> np.ndarray:
    mesh = np.meshgrid(*grid, indexing="ij")
    pts = np.column_stack([m.ravel() for m in mesh])
    vals = np.array([func(p) for p in pts]).T
    return vals.reshape((len(OUTPUTS),) + mesh[0].shape)


def orbit_cycle_map(params: Params, swimmer: str = "internal", sizes=(8, 11), family: GaitFamily | None = None,
                    intervals: int | None = None, check_points: int = 6, seed: int = 0) -> CycleMap:
    """Cycle map from direct periodic-orbit solves on a tensor grid of the family's box.

    Parameters
    ----------
    params : Params
    swimmer : {'internal', 'external'}
    sizes : tuple of int
        Grid points per parameter (>= 4 for the cubic B-spline).
    family : GaitFamily, optional
        Default :func:`family_for(swimmer) <swimoc.planning.family.family_for>`.
    intervals : int, optional
        Collocation intervals of the orbit solves.
    check_points : int
        Off-grid points (uniform random, seeded) at which the interpolant is
        compared with direct orbit solves (:func:`measure_error`); 0 skips it.
    """
    family = family or family_for(swimmer)
    sizes = tuple(int(n) for n in np.atleast_1d(sizes))[: family.dim]
    if len(sizes) != family.dim or min(sizes) < 4:
        raise ValueError(f"sizes must give >= 4 grid points for each of {family.names}")
    model = make_model(swimmer, params)
    t0 = time.perf_counter()
    grid = _default_grid(family, sizes)
    values = _evaluate_grid(lambda p: orbit_outputs(model, family.gait(p), intervals), family, grid)
    cmap = CycleMap(family=family, grid=grid, values=values, source="orbit-grid", swimmer=swimmer,
                    params=params.to_dict(), build={"wall_s": time.perf_counter() - t0, "sizes": list(sizes),
                                                    "intervals": intervals or getattr(model, "default_intervals", None),
                                                    "nodes": model.nodes})
    if check_points:
        cmap = measure_error(cmap, params, check_points, seed=seed, intervals=intervals)
    return cmap


def first_order_cycle_map(params: Params, swimmer: str = "internal", sizes=(8, 11), family: GaitFamily | None = None,
                          check_points: int = 6, seed: int = 0) -> CycleMap:
    """Cycle map from the first-order (small-eps) theory; torque, excursion and work from orbits.

    dQ and dphi are the paper's first-order Stokes-area formulas (eps times the
    leading-order integrals); the torque bound, the excursion and the work are
    not first-order quantities here and are taken from periodic orbits on the same grid.
    """
    family = family or family_for(swimmer)
    model = make_model(swimmer, params)
    t0 = time.perf_counter()
    th = swimmer_family(swimmer).theory(params)  # the first-order adapter: one interface for every swimmer

    def fo(p):
        g = family.gait(p)
        out = orbit_outputs(model, g)
        out[:2] = th.dQ(g)
        out[2] = th.dphi(g)
        return out
    grid = _default_grid(family, sizes)
    values = _evaluate_grid(fo, family, grid)
    cmap = CycleMap(family=family, grid=grid, values=values, source="first-order", swimmer=swimmer,
                    params=params.to_dict(), build={"wall_s": time.perf_counter() - t0, "sizes": list(sizes)})
    if check_points:
        cmap = measure_error(cmap, params, check_points, seed=seed)
    return cmap


def atlas_cycle_map(path, params: Params | None = None, check_points: int = 6, seed: int = 0,
                    amplitude=(0.2, 0.82), offset=(-0.5, 0.5)) -> CycleMap:
    """Cycle map of the internal swimmer's phase-0 sinusoids ``alpha = O + A sin 2 pi t`` from a stored atlas.

    Reads ``dQ_x, dQ_y, dphi, torque_max`` of an atlas over (amplitude, offset)
    (e.g. ``results/atlases/internal_offset_rotation.nc``) on the sub-box
    ``amplitude x offset``; the excursion is bounded by ``|dQ|`` plus the
    leading-order within-cycle sway (not stored in atlases): it is set to
    ``|dQ| + rho A`` (the cargo's swing about the joint), and the work is not
    available (NaN is replaced by 0; use an orbit-grid map for energy objectives).
    The family is :class:`AtlasSineFamily`: parameters (A, O), phase 0, so
    ``alpha(0) = O`` changes at a gait switch -- use such maps for prediction and
    initial guesses; :func:`swimoc.planning.plan` executes the alpha(0)=0 family.
    """
    import xarray as xr

    from swimoc.planning.family import GaitFamily

    with xr.open_dataset(path) as ds:
        want = AtlasSineFamily.swimmer  # the atlases' family belongs to one swimmer
        if ds.attrs.get("swimmer") != want:
            raise ValueError(f"atlas {path}: swimmer must be {want!r}, got {ds.attrs.get('swimmer')!r}")
        sub = ds.sel(amplitude=slice(*amplitude), offset=slice(*offset))
        A, O = np.asarray(sub.amplitude), np.asarray(sub.offset)
        get = [np.asarray(sub[v].transpose("amplitude", "offset")) for v in ("dQ_x", "dQ_y", "dphi", "torque_max")]
        rho = float(ds["rho"]) if "rho" in ds else float(ds.attrs.get("rho", 0.2))
        eps = float(ds["eps"]) if "eps" in ds else float(ds.attrs.get("eps", 0.7))
    if params is None:
        params = Params.paper(rho, eps)
    exc = np.hypot(get[0], get[1]) + params.rho * A[:, None] * np.ones_like(get[0])
    values = np.stack(get + [exc, np.zeros_like(exc)])
    fam = AtlasSineFamily(lower=(float(A[0]), float(O[0])), upper=(float(A[-1]), float(O[-1])))
    cmap = CycleMap(family=fam, grid=(A, O), values=values, source=f"atlas:{Path(path).name}", swimmer=fam.swimmer,
                    params=params.to_dict(), build={"atlas": str(path)})
    if check_points:
        cmap = measure_error(cmap, params, check_points, seed=seed)
    return cmap


@dataclass(frozen=True)
class AtlasSineFamily(GaitFamily):
    """Internal swimmer, phase-0 sinusoids ``alpha = O + A sin(2 pi t)`` (the atlases' family), p = (A, O)."""

    swimmer: str = "internal"
    names: tuple = ("amplitude", "offset")
    lower: tuple = (0.2, -0.5)
    upper: tuple = (0.82, 0.5)

    def gait(self, p, heading: float = 0.0):
        """The :class:`~swimoc.gaits.Sinusoid` ``O + A sin(2 pi t)``."""
        from swimoc.gaits import Sinusoid

        A, O = (float(v) for v in np.asarray(p, dtype=float).ravel())
        return Sinusoid(A, offset=O)


def measure_error(cmap: CycleMap, params: Params, n: int = 6, seed: int = 0, intervals: int | None = None) -> CycleMap:
    """Compare ``cmap`` with direct periodic-orbit solves at ``n`` seeded random off-grid points.

    Returns a copy of the map whose ``error`` holds, over those points, the max
    relative error of ``|dQ|`` (``dQ_rel``: ``|dQ_map - dQ_orbit| / |dQ_orbit|``),
    the max absolute and relative error of ``dphi`` (relative to the largest
    ``|dphi|`` of the points), of the torque, and the points themselves; plus the
    orbit's own discretisation error at the box centre (``orbit_discretisation_rel``:
    default intervals against twice as many).
    """
    rng = np.random.default_rng(seed)
    fam = cmap.family
    lo, hi = np.array(fam.lower), np.array(fam.upper)
    pts = lo + (hi - lo) * rng.uniform(0.05, 0.95, size=(n, fam.dim))
    model = make_model(cmap.swimmer, params)
    ref = np.array([orbit_outputs(model, fam.gait(p), intervals) for p in pts])
    got = np.array([np.array(cmap(p)).ravel() for p in pts])
    dq_err = np.hypot(*(got[:, :2] - ref[:, :2]).T) / np.hypot(*ref[:, :2].T)
    dphi_abs = np.abs(got[:, 2] - ref[:, 2])
    scale = max(float(np.max(np.abs(ref[:, 2]))), 1e-300)
    err = {"points": pts.tolist(), "dQ_rel": float(np.max(dq_err)), "dphi_abs": float(np.max(dphi_abs)),
           "dphi_rel": float(np.max(dphi_abs) / scale) if scale > 1e-12 else 0.0,
           "torque_abs": float(np.max(np.abs(got[:, 3] - ref[:, 3]))), "n_points": int(n), "seed": int(seed)}
    centre = 0.5 * (lo + hi)
    if swimmer_family(cmap.swimmer).orbit_method == "collocation":  # a discretisation error to measure
        base = intervals or model.default_intervals
        # fixed resolutions, compared here: the solver's own 1e-6 check is loosened for them
        a = orbit_outputs(model, fam.gait(centre), base, rtol=1e-2)
        b = orbit_outputs(model, fam.gait(centre), 2 * base, rtol=1e-2)
        err["orbit_discretisation_rel"] = float(np.hypot(*(a[:2] - b[:2])) / np.hypot(*b[:2]))
    return CycleMap(family=fam, grid=cmap.grid, values=cmap.values, source=cmap.source, swimmer=cmap.swimmer,
                    params=cmap.params, error=err, build=cmap.build)
