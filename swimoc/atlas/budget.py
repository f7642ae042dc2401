"""Resource budget of a sweep: memory, time and disk estimated from its definition, before anything is allocated.

A sweep's cost follows from its definition alone: the number of points (the
product of the axis sizes), the variables stored per point, the evaluators
and their resolution.  :func:`estimate` turns that into a
:class:`BudgetEstimate`; :func:`check` refuses (:class:`BudgetExceeded`, a
``ValueError``, so the CLI reports it as one line with exit status 2) a sweep
above the limits unless ``force``.  The limits are well inside a 24 GiB
machine (memory: the smaller of 4 GiB and a quarter of the physical memory)
and can be raised per call or with ``swimoc atlas run --force``.

Cost model (measured on the stored atlases, ``swimoc atlas info``, and by
``tracemalloc`` on :func:`swimoc.atlas.store.assemble` + netCDF writing; the
constants are about twice the measured values, so the estimate errs high):

* memory: 100 MiB + per point ``1000 + 48 n_float + 120 n_string`` bytes
  (journal records as Python lists, the assembled arrays, the chunk index
  tuples, the netCDF write buffers; measured ~550 B/point for 9 floats);
* output (netCDF, before compression) ``24 + 8 n_float + 2 n_evaluators``
  bytes per point; chunk journal (JSON) ``60 + 25 n_float`` bytes per point;
* time per point: first order 1e-4 s (external) / 2e-3 s (internal);
  spectral orbit 1.5e-2 s x (n_time/256) (nodes/10)^2 (measured 1.2-6.6 ms), 5e-4 s x the same for the
  batched external sinusoids (measured 0.12 ms);
  collocation orbit 5e-2 s x (intervals/64) (degree/3) (nodes/10)^2
  (measured 24 ms); optimal control 10 s x (intervals/30) (degree/3)
  (nodes/8)^2 (measured 6.4 s), the phase transcription 20 s x (strokes/2)^2
  (per_phase/6) (degree/3) (nodes/8)^2 (measured 2.1 s); divided by the workers.

Axis lengths are bounded before their values are generated
(:func:`check_axis_length`, :data:`MAX_AXIS_VALUES`), so a typo in ``num``
cannot allocate the axis either.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from swimoc.registry import swimmer as swimmer_family, swimmer_names

__all__ = ["BudgetEstimate", "BudgetExceeded", "Limits", "estimate", "check", "check_axis_length",
           "default_limits", "MAX_AXIS_VALUES", "MAX_CHUNK_POINTS", "MAX_DEFINITION_BYTES"]

GiB = 1024**3
MiB = 1024**2
#: Most values one axis may have (checked before the axis is generated).
MAX_AXIS_VALUES = 1_000_000
#: Most points in one chunk (one journal file, one work unit).
MAX_CHUNK_POINTS = 100_000
#: Largest sweep definition file read (bytes).
MAX_DEFINITION_BYTES = 4 * 1024**2


class BudgetExceeded(ValueError):
    """A sweep whose estimated memory, time or disk use is above the limits (carries the estimate)."""

    def __init__(self, message: str, estimate: "BudgetEstimate") -> None:
        super().__init__(message)
        self.estimate = estimate


@dataclass(frozen=True)
class Limits:
    """Resource limits of one sweep (bytes, seconds of wall time)."""

    memory: float
    time: float = 24 * 3600.0
    disk: float = 20 * GiB


def _physical_memory() -> float | None:
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return None


def default_limits() -> Limits:
    """Memory: min(4 GiB, physical memory / 4); time 24 h; disk 20 GiB."""
    phys = _physical_memory()
    mem = 4 * GiB if phys is None else min(4 * GiB, phys / 4)
    return Limits(memory=mem)


@dataclass(frozen=True)
class BudgetEstimate:
    """Estimated resources of a sweep (see the module docstring for the model)."""

    points: int
    chunks: int
    memory: float
    time: float
    disk: float
    journal: float
    workers: int

    def describe(self) -> str:
        """One-line human summary."""
        return (f"{self.points:,} points in {self.chunks:,} chunks: ~{_bytes(self.memory)} memory, "
                f"~{_seconds(self.time)} on {self.workers} worker(s), ~{_bytes(self.disk)} output + "
                f"~{_bytes(self.journal)} journal")

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dict(self.__dict__)


def _bytes(b: float) -> str:
    for unit, size in (("TiB", 1024**4), ("GiB", GiB), ("MiB", MiB), ("KiB", 1024)):
        if b >= size:
            return f"{b / size:.3g} {unit}"
    return f"{b:.0f} B"


def _seconds(s: float) -> str:
    for unit, size in (("years", 365.25 * 86400), ("days", 86400), ("h", 3600), ("min", 60)):
        if s >= size:
            return f"{s / size:.3g} {unit}"
    return f"{s:.3g} s"


def check_axis_length(key: str, n: float) -> int:
    """Return ``n`` as an int if ``1 <= n <= MAX_AXIS_VALUES``, else raise ``ValueError`` naming ``key``.

    Called before an axis's values are generated (a ``num = 1e12`` typo must
    not allocate them).
    """
    if not n <= MAX_AXIS_VALUES:
        raise ValueError(f"atlas definition: '{key}' would have {n:,.0f} values, more than {MAX_AXIS_VALUES:,} "
                         "(a typo in 'num' or 'step'?)")
    return int(n)


def _res(value, default: float) -> float:
    """A resolution number; non-numbers ("auto") count as 4x the default (the adaptive cap, conservatively)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0:
        return float(value)
    return 4.0 * default


#: Seconds per point of the first-order theory (closed forms for the external swimmer; others 2e-3 s).
_FIRST_ORDER_SECONDS = {"external": 1e-4}


def _time_per_point(defn) -> float:
    r, ev, sw = defn.resolution, set(defn.evaluators), defn.swimmer
    nodes = _res(r.nodes, 10)
    t = 0.0
    method = swimmer_family(sw).orbit_method if sw in swimmer_names() else "collocation"
    if "first_order" in ev:
        t += _FIRST_ORDER_SECONDS.get(sw, 2e-3)
    if "orbit" in ev:
        from swimoc.atlas.fast import batches_sinusoids

        if method == "spectral" and batches_sinusoids(defn):
            # numpy batches of sinusoid orbits (measured 1.2e-4 s/point at n_time 256, 10 modes: errs high)
            t += 5e-4 * (_res(r.n_time, 256) / 256) * (nodes / 10) ** 2
        elif method == "spectral":
            t += 1.5e-2 * (_res(r.n_time, 256) / 256) * (nodes / 10) ** 2
        else:
            t += 5e-2 * (_res(r.intervals, 64) / 64) * (_res(r.degree, 3) / 3) * (nodes / 10) ** 2
    if "optimal" in ev:
        o = defn.ocp
        if getattr(o, "method", "collocation") == "phase":
            # PhaseCollocation's global search (measured 2.1 s/point at strokes 2, per_phase 6, 8 modes, on the
            # regenerated optimal-gain atlas, 2 workers on 2 cores; the machine shared or niced: several times
            # that, so the model errs high)
            t += 20.0 * (o.strokes / 2) ** 2 * (o.per_phase / 6) * (_res(o.degree, 3) / 3) * (nodes / 8) ** 2
        else:
            t += 10.0 * (_res(o.intervals, 30) / 30) * (_res(o.degree, 3) / 3) * (nodes / 8) ** 2
    return t


def _n_chunks(defn, points: int) -> int:
    """Number of chunks without enumerating them (lines along the warm-start axis for 'optimal')."""
    if not defn.axes:
        return 1
    if "optimal" in defn.evaluators:
        w = defn.ocp.warm_start_axis
        size = defn.axis(w).size if w in defn.axis_names else 1
        return max(1, points // max(1, size))
    gait_names = set(defn.gait.parameters)
    n_inner = math.prod(a.size for a in defn.axes if a.name in gait_names)
    n_outer = points // max(1, n_inner)
    if n_outer == 1 or n_inner == 1 or tuple(defn.evaluators) == ("first_order",):  # one group (as chunks())
        n_outer, n_inner = 1, points
    return max(1, n_outer * math.ceil(n_inner / max(1, defn.run.chunk_points)))


def estimate(defn, workers: int | None = None) -> BudgetEstimate:
    """Estimated memory, wall time, output and journal size of ``defn`` (no allocation, no enumeration).

    Parameters
    ----------
    defn : SweepDefinition
    workers : int, optional
        Parallel workers (None: all cores; 0 counts as 1).
    """
    from swimoc.atlas.point import point_variables

    points = 1
    for a in defn.axes:
        points *= int(a.size)
    n_f, n_s = (len(v) for v in point_variables(defn))
    n_ev = len(defn.evaluators)
    w = (os.cpu_count() or 1) if workers is None else max(1, int(workers))
    memory = 100 * MiB + points * (1000 + 48 * n_f + 120 * (n_s + 1))
    disk = points * (24 + 8 * n_f + 2 * n_ev + 16 * n_s)
    journal = points * (60 + 25 * n_f + 20 * n_s)
    time = points * _time_per_point(defn) / w
    return BudgetEstimate(points=points, chunks=_n_chunks(defn, points), memory=float(memory), time=float(time),
                          disk=float(disk), journal=float(journal), workers=w)


def check(defn, workers: int | None = None, *, force: bool = False, limits: Limits | None = None) -> BudgetEstimate:
    """Estimate ``defn``'s resources and refuse it if above ``limits`` (unless ``force``).

    Parameters
    ----------
    defn : SweepDefinition
    workers : int, optional
        As for :func:`estimate`.
    force : bool
        Run anyway (the estimate is still returned).
    limits : Limits, optional
        Default :func:`default_limits`.

    Returns
    -------
    BudgetEstimate

    Raises
    ------
    BudgetExceeded
        Naming each exceeded limit and the estimate; the message ends with the
        way out (``--force``, or a smaller grid).
    """
    est = estimate(defn, workers)
    if defn.run.chunk_points > MAX_CHUNK_POINTS:
        raise ValueError(f"atlas definition: '[run].chunk_points' = {defn.run.chunk_points:,} is above "
                         f"{MAX_CHUNK_POINTS:,} (one chunk is one journal file and one work unit)")
    if force:
        return est
    lim = limits or default_limits()
    over = []
    if est.memory > lim.memory:
        over.append(f"memory ~{_bytes(est.memory)} > {_bytes(lim.memory)}")
    if est.time > lim.time:
        over.append(f"time ~{_seconds(est.time)} > {_seconds(lim.time)}")
    if est.disk + est.journal > lim.disk:
        over.append(f"disk ~{_bytes(est.disk + est.journal)} > {_bytes(lim.disk)}")
    if over:
        shape = " x ".join(f"{a.name} {a.size:,}" for a in defn.axes)
        raise BudgetExceeded(f"sweep '{defn.name}' refused: {', '.join(over)} ({shape} = {est.describe()}); "
                             "check the axes' 'num'/'step', or pass --force to run it anyway", est)
    return est
