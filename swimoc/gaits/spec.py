"""CLI gait specs (:func:`parse_gait_spec`) and dict round trips (:func:`gait_from_dict`).

Spec syntax (``kind:body``; numbers may be constant expressions such as ``pi/2``)::

    sine:amplitude=A[,offset=O][,phase=P]        # amp= is an alias of amplitude
    fourier:[a0=A0][,cos=c1;c2;..][,sin=s1;s2;..]  # harmonics k = 1, 2, ...
    expr:<expression in t>                       # e.g. expr:0.8*sin(2*pi*t + 0.5*cos(2*pi*t))
    file:<path>[,degree=3|1][,t_key=K][,value_key=K]   # .csv/.txt/.dat or .npz samples
    spline:values=v0;v1;..[,t=t0;t1;..][,degree=3|1]    # inline samples, t defaults to j/n
    transform:[scale=S][,shift=D][,offset=O]|<spec>     # S * g(t - D) + O
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping

import numpy as np

from swimoc.gaits.base import Gait
from swimoc.gaits.expression import Expression, constant_value
from swimoc.gaits.sinusoid import Fourier, Sinusoid
from swimoc.gaits.spline import PeriodicSpline
from swimoc.gaits.transformed import Transformed

__all__ = ["parse_gait_spec", "gait_from_dict", "GAIT_KINDS"]

#: Kinds understood by :func:`parse_gait_spec`.
GAIT_KINDS = ("sine", "fourier", "expr", "file", "spline", "transform", "steps")
_CSV_SUFFIXES = (".csv", ".txt", ".dat", ".tsv")
_FILE_OPTION = re.compile(r",\s*(degree|t_key|value_key)\s*=\s*([^,]*)$")
#: Size bounds of a spec: characters, numbers in one list (harmonics, spline samples), nested transforms,
#: bytes of a gait file.
MAX_SPEC_LENGTH = 100_000
MAX_LIST_NUMBERS = 10_000
MAX_TRANSFORM_DEPTH = 16
MAX_FILE_BYTES = 64 * 1024**2


def _short(text: str, n: int = 80) -> str:
    """``repr`` of ``text`` cut to about ``n`` characters (one-line errors stay short)."""
    return repr(text) if len(text) <= n else repr(text[:n]) + f"... ({len(text)} characters)"


def _number(kind: str, key: str, text: str) -> float:
    text = text.strip()
    if not text:
        raise ValueError(f"gait spec '{kind}': empty value for '{key}'")
    try:
        value = float(text)
    except ValueError:
        try:
            value = constant_value(text)
        except ValueError:
            raise ValueError(f"gait spec '{kind}': bad number for '{key}': {_short(text)}") from None
    if not math.isfinite(value):
        raise ValueError(f"gait spec '{kind}': '{key}' must be finite, got {_short(text)}")
    return value


def _numbers(kind: str, key: str, text: str) -> tuple[float, ...]:
    items = text.split(";")
    if len(items) > MAX_LIST_NUMBERS:
        raise ValueError(f"gait spec '{kind}': '{key}' has {len(items)} numbers, more than {MAX_LIST_NUMBERS}")
    return tuple(_number(kind, key, item) for item in items)


def _degree(kind: str, text: str) -> int:
    value = text.strip()
    if value not in ("1", "3"):
        raise ValueError(f"gait spec '{kind}': degree must be 1 or 3, got {value!r}")
    return int(value)


def _key_values(kind: str, body: str, allowed: tuple[str, ...], aliases: Mapping[str, str] | None = None) -> dict:
    """Split ``k1=v1,k2=v2`` into a dict, checking keys against ``allowed``."""
    aliases = aliases or {}
    out: dict[str, str] = {}
    if not body.strip():
        return out
    for item in body.split(","):
        if "=" not in item:
            raise ValueError(f"gait spec '{kind}': expected key=value, got {item.strip()!r}")
        key, value = (s.strip() for s in item.split("=", 1))
        key = aliases.get(key, key)
        if key not in allowed:
            raise ValueError(f"gait spec '{kind}': unknown key {key!r} (allowed: {', '.join(allowed)})")
        if key in out:
            raise ValueError(f"gait spec '{kind}': key {key!r} given twice")
        out[key] = value
    return out


def _parse_sine(body: str) -> Gait:
    kv = _key_values("sine", body, ("amplitude", "offset", "phase"), {"amp": "amplitude"})
    if "amplitude" not in kv:
        raise ValueError("gait spec 'sine': missing amplitude (sine:amplitude=A[,offset=O,phase=P])")
    return Sinusoid(**{k: _number("sine", k, v) for k, v in kv.items()})


def _parse_fourier(body: str) -> Gait:
    kv = _key_values("fourier", body, ("a0", "cos", "sin"))
    a0 = _number("fourier", "a0", kv["a0"]) if "a0" in kv else 0.0
    cos = _numbers("fourier", "cos", kv["cos"]) if "cos" in kv else ()
    sin = _numbers("fourier", "sin", kv["sin"]) if "sin" in kv else ()
    return Fourier(a0=a0, cos=cos, sin=sin)


def _check_file_size(path: str) -> None:
    """Refuse a gait file above ``MAX_FILE_BYTES`` (a missing file is left to the reader's error)."""
    try:
        size = os.stat(path).st_size
    except OSError:
        return
    if size > MAX_FILE_BYTES:
        raise ValueError(f"gait spec 'file': {path!r} has {size:,} bytes, more than {MAX_FILE_BYTES:,}")


def _parse_file(body: str) -> Gait:
    path, options = body, {}
    while (match := _FILE_OPTION.search(path)) is not None:
        key = match.group(1)
        if key in options:
            raise ValueError(f"gait spec 'file': key {key!r} given twice")
        options[key] = match.group(2).strip()
        path = path[: match.start()]
    path = path.strip()
    if not path:
        raise ValueError("gait spec 'file': missing path (file:<path>)")
    degree = _degree("file", options["degree"]) if "degree" in options else 3
    suffix = path[path.rfind(".") :].lower() if "." in path else ""
    try:
        if suffix == ".npz":
            _check_file_size(path)
            return PeriodicSpline.from_npz(
                path, t_key=options.get("t_key", "t"), value_key=options.get("value_key"), degree=degree
            )
        if suffix in _CSV_SUFFIXES:
            if "t_key" in options or "value_key" in options:
                raise ValueError("gait spec 'file': t_key/value_key only apply to .npz files")
            _check_file_size(path)
            return PeriodicSpline.from_csv(path, degree=degree)
    except OSError as exc:
        raise ValueError(f"gait spec 'file': cannot read {path!r}: {exc.strerror or exc}") from None
    raise ValueError(f"gait spec 'file': unknown file type {suffix or '(none)'!r} (use .csv, .txt, .dat or .npz)")


def _parse_spline(body: str) -> Gait:
    kv = _key_values("spline", body, ("t", "values", "degree"))
    if "values" not in kv:
        raise ValueError("gait spec 'spline': missing values (spline:values=v0;v1;..[,t=..][,degree=..])")
    values = _numbers("spline", "values", kv["values"])
    t = _numbers("spline", "t", kv["t"]) if "t" in kv else tuple(np.arange(len(values)) / len(values))
    degree = _degree("spline", kv["degree"]) if "degree" in kv else 3
    return PeriodicSpline(t, values, degree=degree)


def _parse_steps(body: str) -> Gait:
    from swimoc.gaits.steps import PiecewiseConstant

    kv = _key_values("steps", body, ("edges", "values"))
    if "values" not in kv or "edges" not in kv:
        raise ValueError("gait spec 'steps': needs edges=0;..;1 and values=v0;..")
    return PiecewiseConstant(_numbers("steps", "edges", kv["edges"]), _numbers("steps", "values", kv["values"]))


def _parse_transform(body: str) -> Gait:
    if "|" not in body:
        raise ValueError("gait spec 'transform': expected transform:[scale=S,shift=D,offset=O]|<gait spec>")
    head, inner = body.split("|", 1)
    kv = _key_values("transform", head, ("scale", "shift", "offset"))
    params = {k: _number("transform", k, v) for k, v in kv.items()}
    if inner.count("transform:") >= MAX_TRANSFORM_DEPTH:
        raise ValueError(f"gait spec 'transform': more than {MAX_TRANSFORM_DEPTH} nested transforms")
    return Transformed(parse_gait_spec(inner), **params)


_PARSERS = {
    "sine": _parse_sine,
    "fourier": _parse_fourier,
    "expr": Expression,
    "file": _parse_file,
    "spline": _parse_spline,
    "transform": _parse_transform,
    "steps": _parse_steps,
}


def parse_gait_spec(spec: str) -> Gait:
    """Build a gait from a CLI spec string ``kind:body`` (syntax in the module docstring).

    Raises
    ------
    ValueError
        One-line message: unknown kind, unknown/duplicate key, bad number,
        unreadable file, disallowed expression syntax, ...
    """
    if not isinstance(spec, str):
        raise ValueError(f"gait spec must be a string, got {type(spec).__name__}")
    if len(spec) > MAX_SPEC_LENGTH:
        raise ValueError(f"gait spec is too long ({len(spec):,} > {MAX_SPEC_LENGTH:,} characters)")
    kind, sep, body = spec.strip().partition(":")
    kind = kind.strip().lower()
    if not sep:
        raise ValueError(f"gait spec must look like 'kind:...' with kind in {', '.join(GAIT_KINDS)}; got {_short(spec)}")
    parser = _PARSERS.get(kind)
    if parser is None:
        raise ValueError(f"unknown gait kind {_short(kind)} (known: {', '.join(GAIT_KINDS)})")
    return _check_finite(parser(body), spec)


def _check_finite(gait: Gait, spec: str) -> Gait:
    """Refuse a gait whose values or first two derivatives overflow on the cycle (e.g. amplitude 1e308)."""
    t = np.linspace(0.0, 1.0, 65)
    with np.errstate(all="ignore"):
        for k in range(3):
            v = np.asarray(gait(t, derivative=k), dtype=float)
            if not np.all(np.isfinite(v)):
                what = "values are" if k == 0 else f"derivative of order {k} is"
                raise ValueError(f"gait spec {_short(spec)}: its {what} not finite on the cycle (too large?)")
    return gait


def _fields(d: Mapping, kind: str, required: tuple[str, ...], optional: tuple[str, ...]) -> dict:
    keys = set(d) - {"kind"}
    unknown = keys - set(required) - set(optional)
    if unknown:
        raise ValueError(f"gait dict of kind {kind!r}: unknown keys {sorted(unknown)}")
    missing = [k for k in required if k not in d]
    if missing:
        raise ValueError(f"gait dict of kind {kind!r}: missing keys {missing}")
    return {k: d[k] for k in keys}


def gait_from_dict(d: Mapping) -> Gait:
    """Inverse of :meth:`Gait.to_dict` (kinds ``sine``, ``fourier``, ``expr``, ``spline``, ``transform``)."""
    if not isinstance(d, Mapping) or "kind" not in d:
        raise ValueError("gait dict must be a mapping with a 'kind' entry")
    kind = d["kind"]
    if kind == "sine":
        return Sinusoid(**_fields(d, kind, ("amplitude",), ("offset", "phase")))
    if kind == "fourier":
        return Fourier(**_fields(d, kind, (), ("a0", "cos", "sin")))
    if kind == "expr":
        return Expression(**_fields(d, kind, ("text",), ()))
    if kind == "spline":
        f = _fields(d, kind, ("t", "values"), ("degree", "source", "source_options"))
        if "source_options" in f:
            f["source_options"] = tuple(tuple(kv) for kv in f["source_options"])
        return PeriodicSpline(**f)
    if kind == "steps":
        from swimoc.gaits.steps import PiecewiseConstant

        return PiecewiseConstant(**_fields(d, kind, ("edges", "values"), ()))
    if kind == "transform":
        f = _fields(d, kind, ("base",), ("scale", "shift", "offset"))
        f["base"] = gait_from_dict(f["base"])
        return Transformed(**f)
    raise ValueError(f"unknown gait kind {kind!r} in gait dict")
