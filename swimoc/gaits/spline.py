"""Sampled gaits: periodic cubic (C2) or piecewise-linear interpolants."""

from __future__ import annotations

import os
import re
import zipfile
from dataclasses import dataclass, field

import numpy as np

from swimoc.gaits.base import Gait, readonly_array

__all__ = ["PeriodicSpline"]

#: Minimum number of given samples per degree.
_MIN_SAMPLES = {1: 2, 3: 4}
#: Relative tolerance of the ``f(0) == f(1)`` check (relative to the value range).
_PERIODIC_RTOL = 1e-8
#: Value arrays looked for (in this order) when an NPZ file holds several arrays.
_NPZ_VALUE_KEYS = ("phi", "alpha", "tau", "value")
_CSV_SPLIT = re.compile(r"[,\s]+")


def _check_degree(degree) -> int:
    if isinstance(degree, bool) or degree not in _MIN_SAMPLES:
        raise ValueError(f"PeriodicSpline: degree must be 1 or 3, got {degree!r}")
    return int(degree)


@dataclass(frozen=True, eq=False, repr=False)
class PeriodicSpline(Gait):
    """Periodic interpolant through samples ``(t_j, values_j)`` on ``[0, 1]``.

    ``degree=3`` gives the periodic cubic spline (C2; derivative 3 is
    piecewise constant); ``degree=1`` the periodic piecewise-linear
    interpolant (derivative 1 is the slope of the piece containing ``t``,
    taken right-continuous at knots; higher derivatives are 0), suited to
    sampled torque signals.

    Parameters
    ----------
    t : array_like
        Strictly increasing times in ``[0, 1]``.  Either both endpoints are
        given (``t[0] = 0``, ``t[-1] = 1``; then ``values[0]`` must equal
        ``values[-1]`` within ``1e-8`` of the value range), or not, in which
        case the period closes the set (``t[0] + 1`` repeats ``values[0]``).
    values : array_like
        Samples, same length as ``t``; at least 4 (cubic) or 2 (linear).
    degree : {3, 1}
        Interpolation degree.
    source : str, optional
        File the samples came from (set by :meth:`from_csv` / :meth:`from_npz`);
        :meth:`spec` then returns ``file:<source>``.
    source_options : tuple of (str, str)
        Extra loader options echoed in the file spec (NPZ ``t_key`` / ``value_key``).

    Raises
    ------
    ValueError
        Non-periodic, non-increasing, out-of-range, too few or non-finite samples.
    """

    t: np.ndarray
    values: np.ndarray
    degree: int = 3
    source: str | None = None
    source_options: tuple[tuple[str, str], ...] = ()
    _knots: np.ndarray = field(init=False, repr=False)
    _knot_values: np.ndarray = field(init=False, repr=False)
    _cubic: "CubicSpline | None" = field(init=False, repr=False)  # noqa: F821 (scipy imported on use)

    def __post_init__(self) -> None:
        degree = _check_degree(self.degree)
        t = readonly_array("t", self.t)
        v = readonly_array("values", self.values)
        if t.size != v.size:
            raise ValueError(f"PeriodicSpline: t and values must have the same length, got {t.size} and {v.size}")
        if t.size < _MIN_SAMPLES[degree]:
            raise ValueError(
                f"PeriodicSpline: degree {degree} needs at least {_MIN_SAMPLES[degree]} samples, got {t.size}"
            )
        if np.any(np.diff(t) <= 0.0):
            raise ValueError("PeriodicSpline: t must be strictly increasing")
        if t[0] < 0.0 or t[-1] > 1.0:
            raise ValueError(f"PeriodicSpline: t must lie in [0, 1], got [{float(t[0])!r}, {float(t[-1])!r}]")

        if t[0] == 0.0 and t[-1] == 1.0:
            scale = max(float(np.ptp(v)), float(np.max(np.abs(v))))
            if abs(v[-1] - v[0]) > _PERIODIC_RTOL * scale:
                raise ValueError(f"gait samples are not periodic: f(0)={float(v[0])!r} != f(1)={float(v[-1])!r}")
            knots = t.copy()
            knot_values = v.copy()
            knot_values[-1] = v[0]
        else:
            knots = np.append(t, t[0] + 1.0)
            knot_values = np.append(v, v[0])
        knots.setflags(write=False)
        knot_values.setflags(write=False)

        source = None if self.source is None else os.fspath(self.source)
        options = tuple((str(k), str(val)) for k, val in self.source_options)
        if degree == 3:
            from scipy.interpolate import CubicSpline  # on use: keeps `import swimoc` light

            cubic = CubicSpline(knots, knot_values, bc_type="periodic")
        else:
            cubic = None
        for name, value in (
            ("degree", degree), ("t", t), ("values", v), ("source", source), ("source_options", options),
            ("_knots", knots), ("_knot_values", knot_values), ("_cubic", cubic),
        ):
            object.__setattr__(self, name, value)

    # ------------------------------------------------------------ evaluation
    def _eval(self, t: np.ndarray, derivative: int) -> np.ndarray:
        t0 = self._knots[0]
        s = t0 + np.mod(t - t0, 1.0)
        if self._cubic is not None:
            return self._cubic(s, nu=derivative)
        if derivative >= 2:
            return np.zeros_like(s)
        x, y = self._knots, self._knot_values
        i = np.clip(np.searchsorted(x, s, side="right") - 1, 0, x.size - 2)
        slope = (y[i + 1] - y[i]) / (x[i + 1] - x[i])
        return slope if derivative == 1 else y[i] + slope * (s - x[i])

    def _critical_points(self) -> np.ndarray:
        return np.mod(self._knots[:-1], 1.0)

    def mean(self) -> float:
        """Exact cycle mean of the interpolant."""
        x, y = self._knots, self._knot_values
        if self._cubic is not None:
            return float(self._cubic.integrate(x[0], x[-1]))
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))

    # ------------------------------------------------------ identity & I/O
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PeriodicSpline):
            return NotImplemented
        return (
            self.degree == other.degree
            and np.array_equal(self.t, other.t)
            and np.array_equal(self.values, other.values)
        )

    def __hash__(self) -> int:
        return hash((self.degree, self.t.tobytes(), self.values.tobytes()))

    def __repr__(self) -> str:
        src = f", source={self.source!r}" if self.source is not None else ""
        return f"PeriodicSpline(n={self.t.size}, degree={self.degree}{src})"

    def to_dict(self) -> dict:
        """JSON-serialisable dict (kind ``"spline"``) holding the samples themselves."""
        return {
            "kind": "spline",
            "t": self.t.tolist(),
            "values": self.values.tolist(),
            "degree": self.degree,
            "source": self.source,
            "source_options": [list(kv) for kv in self.source_options],
        }

    def spec(self) -> str:
        """``file:<path>[,key=value..]`` for file-backed splines, else inline ``spline:t=..,values=..,degree=..``."""
        if self.source is not None:
            opts = list(self.source_options)
            if self.degree != 3:
                opts.append(("degree", str(self.degree)))
            return "file:" + self.source + "".join(f",{k}={v}" for k, v in opts)
        t = ";".join(repr(float(x)) for x in self.t)
        v = ";".join(repr(float(x)) for x in self.values)
        return f"spline:t={t},values={v},degree={self.degree}"

    @classmethod
    def from_csv(cls, path, degree: int = 3) -> PeriodicSpline:
        """Load two columns ``t, value`` from a text file.

        Columns are separated by commas and/or whitespace; blank lines and
        ``#`` comments are skipped and one header line is allowed.
        """
        path = os.fspath(path)
        ts: list[float] = []
        vs: list[float] = []
        header_seen = False
        with open(path, encoding="utf-8") as fh:
            for lineno, raw in enumerate(fh, start=1):
                line = raw.split("#", 1)[0].strip()
                if not line:
                    continue
                tokens = [tok for tok in _CSV_SPLIT.split(line) if tok]
                try:
                    numbers = [float(tok) for tok in tokens]
                except ValueError:
                    if not ts and not header_seen:
                        header_seen = True
                        continue
                    raise ValueError(f"{path}, line {lineno}: expected two numbers 't, value', got {line!r}") from None
                if len(numbers) != 2:
                    raise ValueError(f"{path}, line {lineno}: expected 2 columns 't, value', got {len(numbers)}")
                ts.append(numbers[0])
                vs.append(numbers[1])
        if not ts:
            raise ValueError(f"{path}: no data rows found")
        return cls(np.array(ts), np.array(vs), degree=degree, source=path)

    @classmethod
    def from_npz(cls, path, t_key: str = "t", value_key: str | None = None, degree: int = 3) -> PeriodicSpline:
        """Load 1-D arrays ``t_key`` and ``value_key`` from an ``.npz`` file.

        If ``value_key`` is None the single array other than ``t_key`` is used,
        or else the first of ``phi``, ``alpha``, ``tau``, ``value`` present.
        """
        path = os.fspath(path)
        try:
            archive = np.load(path, allow_pickle=False)
        except (ValueError, zipfile.BadZipFile):
            raise ValueError(f"{path}: not a valid .npz file") from None
        if not hasattr(archive, "files"):
            raise ValueError(f"{path}: not an .npz archive (np.load returned a plain array)")
        with archive as data:
            keys = list(data.files)
            if t_key not in keys:
                raise ValueError(f"{path}: no array {t_key!r} (t_key) in file; arrays: {keys}")
            if value_key is None:
                others = [k for k in keys if k != t_key]
                preferred = [k for k in _NPZ_VALUE_KEYS if k in others]
                if len(others) == 1:
                    key = others[0]
                elif preferred:
                    key = preferred[0]
                else:
                    raise ValueError(
                        f"{path}: cannot choose the value array among {others}; pass value_key"
                    )
            else:
                if value_key not in keys:
                    raise ValueError(f"{path}: no array {value_key!r} (value_key) in file; arrays: {keys}")
                key = value_key
            t = np.squeeze(data[t_key])
            v = np.squeeze(data[key])
        options = []
        if t_key != "t":
            options.append(("t_key", t_key))
        if value_key is not None:
            options.append(("value_key", value_key))
        return cls(t, v, degree=degree, source=path, source_options=tuple(options))
