"""Property-based tests (Hypothesis) of every input surface (issue #10, item 8).

Over gait SPECs, expression strings, atlas TOML tables and CLI argument
vectors: every call ends with exit status 0, 1 or 2 (or, for the library
functions, a result or a ``ValueError``), errors are exactly one line
``swimoc: error: ...`` / ``swimoc: solver failed: ...``, never a traceback nor
an internal error; every successful orbit that reports an error estimate has a
finite one within its tolerance.

The examples are derandomised (the same inputs in every CI run, no example
database written into the work tree); ``HYPOTHESIS_PROFILE=explore`` draws new
random ones.  CLI calls go through ``swimoc.cli.main(argv)`` in process.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import tomllib

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from swimoc.cli import main  # noqa: E402

settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile("explore", derandomize=False, database=None, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


# ----------------------------------------------------------------------------- strategies
_GOOD_GAITS = ["sine:amplitude=1", "sine:amplitude=0.8,offset=-0.3", "expr:sin(2*pi*t)", "fourier:cos=0.5,sin=0.2",
               "expr:0.8*sin(2*pi*t + 0.5*cos(2*pi*t))", "spline:values=0;0.5;0;-0.5", "sine:amplitude=pi/2",
               "transform:scale=0.5|sine:amplitude=1", "sine:amplitude=4", "fourier:a0=0.2,sin=1;0.3"]
def _num_text():
    """Number-like texts: ordinary, extreme, non-finite, constant expressions and junk."""
    return st.one_of(
        st.floats(allow_nan=True, allow_infinity=True, width=64).map(repr),
        st.floats(min_value=-3.0, max_value=3.0).map(lambda v: f"{v:.3g}"),
        st.sampled_from(["0", "1", "-1", "pi/2", "2*pi", "1e308", "-1e-320", "nan", "inf", "", " ", "x", "1,2",
                         "1;2", "sqrt(2)", "exp(800)", "t", "1/0", "0**-1", "()"]),
    )


_FUNCS = ["sin", "cos", "tan", "exp", "log", "sqrt", "tanh", "sinh", "cosh", "atan", "abs", "arctan",
          "eval", "__import__", "open", "max"]


def _expr(depth: int = 3):
    """Random expression texts from a grammar close to the whitelist (and a little outside it)."""
    leaf = st.one_of(st.sampled_from(["t", "pi", "e", "2*pi*t", "x", "t.real", "'a'", "True", "[t]"]),
                     st.floats(min_value=-50, max_value=50).map(lambda v: f"{v:.4g}"),
                     st.integers(min_value=0, max_value=400).map(str))
    if depth == 0:
        return leaf
    sub = _expr(depth - 1)
    return st.one_of(
        leaf,
        st.tuples(sub, st.sampled_from(["+", "-", "*", "/", "**", "%", "//", "@", " and ", "<"]), sub)
        .map(lambda a: f"({a[0]}{a[1]}{a[2]})"),
        st.tuples(st.sampled_from(_FUNCS), sub).map(lambda a: f"{a[0]}({a[1]})"),
        st.tuples(st.sampled_from(["-", "+", "not ", "~"]), sub).map(lambda a: f"{a[0]}{a[1]}"),
    )


def _spec():
    """Gait SPEC strings of every kind, mostly well-formed, often with bad values, sometimes junk."""
    kv = lambda keys: st.lists(st.tuples(st.sampled_from(keys), _num_text()), max_size=4).map(  # noqa: E731
        lambda items: ",".join(f"{k}={v}" for k, v in items))
    nums = st.lists(_num_text(), min_size=0, max_size=5).map(";".join)
    base = st.one_of(
        kv(["amplitude", "amp", "offset", "phase", "bogus"]).map(lambda b: "sine:" + b),
        st.tuples(kv(["a0", "x"]), nums, nums).map(lambda a: f"fourier:{a[0]},cos={a[1]},sin={a[2]}"),
        _expr().map(lambda e: "expr:" + e),
        st.tuples(nums, nums).map(lambda a: f"spline:values={a[0]},t={a[1]}"),
        st.sampled_from(["file:/no/such.csv", "file:", "file:x.json", "file:/etc/hostname.npz", "spline:values=",
                         "sine:", "sine", "", ":", "expr:", "expr:   ", "SINE:amplitude=1", "fourier:"]),
        st.text(max_size=30),
    )
    return st.one_of(base, st.tuples(kv(["scale", "shift", "offset"]), base).map(lambda a: f"transform:{a[0]}|{a[1]}"))


def _one_line_value_error(exc: BaseException) -> None:
    assert isinstance(exc, ValueError), f"{type(exc).__name__}: {exc}"
    msg = str(exc)
    assert msg and "\n" not in msg and len(msg) < 600, msg


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(argv)
    return rc, out.getvalue(), err.getvalue()


def _check_cli(argv: list[str], rc: int, out: str, err: str) -> None:
    """The CLI contract for one call (see the module docstring)."""
    assert rc in (0, 1, 2), (argv, rc, err)
    assert "Traceback" not in err and "internal error" not in err, (argv, err)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    failures = [ln for ln in lines if ln.startswith(("swimoc: error: ", "swimoc: solver failed: "))]
    if rc == 0:
        assert not failures, (argv, err)
    else:
        assert len(failures) == 1 and failures[0] == lines[-1], (argv, err)
        if rc == 2:
            assert failures[0].startswith("swimoc: error: ") and out == "", (argv, err, out)
    if rc == 0 and "--json" in argv:
        d = json.loads(out)  # exactly one JSON object
        assert out.count("\n") == 1
        _check_error_estimate(d)


def _check_error_estimate(d: dict) -> None:
    """A successful orbit's error estimate (when reported) is finite and within its tolerance.

    The tolerance is the relative ``error_detail.tol`` (or ``rtol``) the solver worked to.
    """
    assert d.get("status", "success") in ("success", "converged"), d.get("status")
    est = d.get("error_estimate")
    if est is None:
        return
    assert isinstance(est, (int, float)) and math.isfinite(est) and est >= 0, est
    detail = d.get("error_detail") or {}
    tol = detail.get("tol", d.get("rtol"))
    if isinstance(tol, (int, float)):
        assert est <= tol, (est, tol)


# ----------------------------------------------------------------------------- gait specs and expressions
@settings(max_examples=300)
@given(spec=st.one_of(_spec(), _spec(), st.sampled_from(_GOOD_GAITS)))
def test_gait_specs_parse_or_fail_in_one_line(spec):
    from swimoc.gaits import parse_gait_spec

    try:
        gait = parse_gait_spec(spec)
    except Exception as exc:  # noqa: BLE001 - the property is on the exception type
        _one_line_value_error(exc)
        return
    import numpy as np

    t = np.linspace(0.0, 1.0, 33)
    for k in range(3):
        v = np.asarray(gait(t, derivative=k), dtype=float)
        assert np.all(np.isfinite(v)), (spec, k)
    assert isinstance(gait.spec(), str)


@settings(max_examples=200)
@given(text=_expr(4))
def test_expressions_are_whitelisted_finite_and_periodic(text):
    import numpy as np

    from swimoc.gaits import Expression

    try:
        g = Expression(text)
    except Exception as exc:  # noqa: BLE001
        _one_line_value_error(exc)
        return
    t = np.linspace(0.0, 1.0, 17)
    for k in range(3):
        v = np.asarray(g(t, derivative=k), dtype=float)
        assert np.all(np.isfinite(v))
        scale = 1.0 + float(np.max(np.abs(v)))
        assert abs(v[-1] - v[0]) <= 1e-6 * scale, (text, k)


# ----------------------------------------------------------------------------- atlas TOML tables
def _axis():
    return st.one_of(
        st.lists(st.floats(min_value=-2, max_value=12, allow_nan=False), min_size=0, max_size=4),
        st.fixed_dictionaries({"start": st.floats(-1, 5, allow_nan=False), "stop": st.floats(-1, 12, allow_nan=False)},
                              optional={"num": st.integers(-2, 6), "step": st.floats(-2, 2, allow_nan=False),
                                        "spacing": st.sampled_from(["linear", "log", "cubic"])}),
        st.sampled_from([[], "1", {"start": 0}, [1, 1], ["a", "b"], {"start": 0.1, "stop": 1, "num": 10**13}]),
    )


_JUNK = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 10**7), st.text(max_size=8),
                  st.booleans(), st.lists(st.integers(0, 3), max_size=3), st.just({"start": 0}))


@st.composite
def _definition(draw):
    """A valid small sweep definition, then 0-2 mutations (junk values, unknown or missing keys, huge axes)."""
    swimmer = draw(st.sampled_from(["external", "internal"]))
    family = draw(st.sampled_from(["sinusoid", "velocity_modulated"]))
    d = {"atlas": {"name": "prop", "swimmer": swimmer,
                   "evaluators": draw(st.sampled_from([["first_order"], ["first_order", "orbit"], ["orbit"]]))},
         "physics": {"rho": draw(st.sampled_from([0.15, 0.2, 0.5]))},
         "gait": {"family": family},
         "resolution": {"nodes": 3, "n_time": 32, "intervals": 8},
         "axes": {}}
    axes = {"amplitude": st.one_of(st.lists(st.floats(0.05, 1.4), min_size=1, max_size=3, unique=True),
                                   st.builds(lambda a, n: {"start": 0.1, "stop": a, "num": n},
                                             st.floats(0.2, 1.5), st.integers(1, 4))),
            "eps": st.sampled_from([[0.2], [0.4, 0.8], {"start": 0.1, "stop": 2.0, "num": 3, "spacing": "log"}]),
            "offset": st.sampled_from([[0.0], [-0.1, 0.1]]),
            "modulation": st.sampled_from([[0.3], [0.2, 0.5]])}
    for name in draw(st.lists(st.sampled_from(sorted(axes)), min_size=1, max_size=2, unique=True)):
        d["axes"][name] = draw(axes[name])
    if "amplitude" not in d["axes"]:
        d["gait"]["amplitude"] = 0.5
    if family == "velocity_modulated" and "modulation" not in d["axes"]:
        d["gait"]["modulation"] = 0.4
    if "eps" not in d["axes"]:
        d["physics"]["eps"] = 0.4
    sections = ["atlas", "physics", "gait", "resolution", "axes"]
    for _ in range(draw(st.integers(0, 2))):
        kind = draw(st.sampled_from(["junk", "unknown", "drop", "huge", "section", "chunk"]))
        sec = draw(st.sampled_from(sections))
        keys = sorted(d[sec]) if isinstance(d.get(sec), dict) else []
        if kind == "junk" and keys:
            d[sec][draw(st.sampled_from(keys))] = draw(_JUNK)
        elif kind == "unknown" and isinstance(d.get(sec), dict):
            d[sec][draw(st.sampled_from(["colour", "tau_max", "phase", "mass", "speed"]))] = draw(_JUNK)
        elif kind == "drop" and keys:
            del d[sec][draw(st.sampled_from(keys))]
        elif kind == "huge":
            num = draw(st.sampled_from([2 * 10**4, 2 * 10**6, 10**12]))
            d["axes"]["phase"] = {"start": 0.0, "stop": 1.0, "num": num}
        elif kind == "section":
            d[draw(st.sampled_from(["extra", "run", "ocp"]))] = {"x": draw(_JUNK)}
        elif kind == "chunk":
            d["run"] = {"chunk_points": draw(st.sampled_from([0, -1, 1, 10**8, 2.5]))}
    return d


@settings(max_examples=150)
@given(data=_definition())
def test_atlas_tables_validate_or_fail_in_one_line(data):
    """parse_definition: a definition (with a budget estimate, chunks covering every point once) or a
    one-line ValueError."""
    from swimoc.atlas.budget import estimate
    from swimoc.atlas.definition import parse_definition

    try:
        defn = parse_definition(data)
    except Exception as exc:  # noqa: BLE001
        _one_line_value_error(exc)
        return
    est = estimate(defn, 1)
    assert est.points == defn.n_points and est.memory > 0 and math.isfinite(est.time)
    if defn.n_points <= 5000:
        chunks = defn.chunks()
        flat = sorted(i for c in chunks for i in c)
        assert flat == list(range(defn.n_points)) and est.chunks == len(chunks)
    assert tomllib.loads(f"x = {json.dumps(defn.hash)}")["x"] == defn.hash


@settings(max_examples=15)
@given(data=_definition())
def test_atlas_cli_on_random_tables(data, tmp_path_factory):
    """``swimoc atlas info`` / ``run`` (first-order evaluator only, in process) on random tables."""
    from swimoc.atlas.definition import parse_definition

    d = tmp_path_factory.mktemp("atlas")
    try:
        ok = parse_definition(data)
    except ValueError:
        ok = None
    data = dict(data)
    if ok is not None and (ok.n_points > 200 or set(ok.evaluators) != {"first_order"}):
        data["atlas"] = {**data["atlas"], "evaluators": ["first_order"]}  # keep runs cheap
    toml = d / "a.toml"
    toml.write_text(_to_toml(data))
    for argv in (["atlas", "info", str(toml), "--out", str(d / "a.nc")],
                 ["atlas", "run", str(toml), "--out", str(d / "a.nc"), "--workers", "0", "--no-progress"]):
        rc, out, err = _run(argv)
        _check_cli(argv, rc, out, err)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v)))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(type(v))


def _to_toml(data: dict) -> str:
    lines = []
    for section, table in data.items():
        lines.append(f"[{section}]")
        lines += [f"{json.dumps(k)} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def test_toml_writer_round_trips():
    data = {"atlas": {"name": "x", "evaluators": ["first_order"]}, "axes": {"eps": {"start": 0.1, "stop": 1.0,
                                                                                    "num": 3}}}
    assert tomllib.loads(_to_toml(data)) == data


# ----------------------------------------------------------------------------- CLI argument vectors
def _mostly(valid: list[str], junk=None):
    """Three times in four a valid value, else junk (default :func:`_num_text`)."""
    junk = junk if junk is not None else _num_text()
    return st.sampled_from([True, True, True, False]).flatmap(lambda ok: st.sampled_from(valid) if ok else junk)


_SIM_OPTIONS = {
    "--drive": _mostly(["angle", "torque"], st.just("both")),
    "--modes": _mostly(["2", "4", "6"], st.sampled_from(["0", "-1", "x", "1000"])),
    "--method": _mostly(["auto", "spectral", "collocation"], st.just("newton")),
    "--n-time": _mostly(["16", "32", "64"], st.sampled_from(["3", "0", "-5", "abc", "99999999"])),
    "--intervals": _mostly(["8", "12"], st.sampled_from(["0", "-2", "x"])),
    "--degree": _mostly(["1", "2", "3"], st.sampled_from(["0", "12"])),
    "--phi-mean": _mostly(["0", "0.3", "-1"]),
    "--cycles": _mostly(["0", "3", "20"], st.sampled_from(["-1", "1000000000", "y"])),
    "--lambda-par": _mostly(["-0.5", "0"]),
    "--rf-over-L": _mostly(["1e-3", "1e-2"], st.sampled_from(["0.5", "2", "0", "-1", "nan"])),
    "--model": _mostly(["linear"], st.sampled_from(["nonlinear", "quadratic"])),
}


@st.composite
def _simulate_argv(draw):
    swimmer = draw(st.sampled_from(["external", "internal", "external", "external", "internal", "martian"]))
    argv = ["simulate", swimmer]
    argv += ["--rho", draw(_mostly(["0.15", "0.2", "0.5", "2", "150"]))]
    argv += ["--eps", draw(_mostly(["0.1", "0.4", "0.7", "3", "25"]))]
    argv += ["--gait", draw(_mostly(_GOOD_GAITS, _spec()))]
    for opt in draw(st.lists(st.sampled_from(sorted(_SIM_OPTIONS)), max_size=4, unique=True)):
        argv += [opt, draw(_SIM_OPTIONS[opt])]
    if swimmer == "internal" or "nonlinear" in argv:  # keep the collocation solves small
        argv += ["--modes", "3"] if "--modes" not in argv else []
        argv += ["--intervals", "12"] if "--intervals" not in argv else []
    if draw(st.booleans()):
        argv.append("--json")
    if draw(st.integers(0, 9)) == 0:
        argv.insert(draw(st.integers(0, len(argv))), draw(st.sampled_from(["--bogus", "-x", "--", "extra"])))
    return argv


@settings(max_examples=60)
@given(argv=_simulate_argv())
def test_simulate_argv(argv):
    rc, out, err = _run(argv)
    _check_cli(argv, rc, out, err)


@st.composite
def _any_argv(draw):
    """Token soup over every subcommand (never a costly valid run: optimize always gets a bad value)."""
    head = draw(st.sampled_from([[], ["simulate"], ["optimize"], ["atlas"], ["atlas", "run"], ["atlas", "info"],
                                 ["atlas", "plot"], ["atlas", "assemble"], ["--version"], ["nosuch"]]))
    tokens = st.one_of(st.sampled_from(["external", "internal", "--rho", "--eps", "--gait", "--json", "--objective",
                                        "thrust", "turn", "--torque-max", "--alpha-max", "--out", "--kind",
                                        "heatmap", "--var", "--workers", "-1", "0", "nan", "1e9", "--force",
                                        "/no/such.toml", "/no/such.nc", "sine:amplitude=1", "--help-me"]),
                       st.text(max_size=6))
    argv = head + draw(st.lists(tokens, max_size=6))
    if head == ["optimize"]:
        argv += ["--intervals", draw(st.sampled_from(["0", "-3", "x", "100000"]))]
    return argv


@settings(max_examples=120)
@given(argv=_any_argv())
def test_any_argv_over_every_subcommand(argv, tmp_path_factory):
    cwd = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("argv"))  # nothing lands in the work tree
    try:
        rc, out, err = _run(argv)
    finally:
        os.chdir(cwd)
    if argv[:1] == ["--version"] and rc == 0:
        return
    _check_cli(argv, rc, out, err)


@settings(max_examples=6)
@given(torque=st.sampled_from(["1", "2.5", "0", "-1", "nan", "1e9", "x"]),
       objective=st.sampled_from(["thrust", "lateral", "efficiency", "turn", "speed"]),
       swimmer=st.sampled_from(["external", "internal"]),
       extra=st.lists(st.sampled_from([["--alpha-max", "1.6"], ["--phi-max", "0.5"], ["--ramp", "-1"],
                                       ["--start", "sine"], ["--start", "moon"], ["--sense", "2"]]), max_size=2))
def test_optimize_argv_cheap(torque, objective, swimmer, extra):
    """Optimize calls at a tiny resolution, one start, 3 IPOPT iterations: 0, 1 (failed solve) or 2, one line."""
    argv = ["optimize", swimmer, "--objective", objective, "--torque-max", torque, "--intervals", "4", "--nodes", "2",
            "--max-iter", "3", "--start", "sine", "--json"] + [a for pair in extra for a in pair]
    rc, out, err = _run(argv)
    _check_cli(argv, rc, out, err)
