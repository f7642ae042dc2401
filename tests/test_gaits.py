"""Tests for swimoc.gaits: exact derivatives, periodicity, I/O, safety, round trips."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import j1

from swimoc.gaits import (
    Expression,
    Fourier,
    Gait,
    PeriodicSpline,
    Sinusoid,
    Transformed,
    gait_from_dict,
    parse_gait_spec,
    velocity_modulated,
)

TWO_PI = 2.0 * math.pi
# interior test times, away from the knots of an 8- or 16-knot uniform spline
T_TEST = np.array([0.013, 0.1, 0.27, 0.333, 0.49, 0.61, 0.77, 0.905, 0.97])


def _fd(g: Gait, t: np.ndarray, k: int, h: float = 1e-5) -> np.ndarray:
    """Fourth-order central difference of derivative k-1 (approximates derivative k)."""
    f = lambda s: g(s, k - 1)  # noqa: E731
    return (-f(t + 2 * h) + 8 * f(t + h) - 8 * f(t - h) + f(t - 2 * h)) / (12 * h)


def _assert_same_gait(a: Gait, b: Gait, rtol: float = 1e-12, atol: float = 1e-12) -> None:
    t = np.linspace(-0.5, 1.5, 257)
    for k in range(4):
        np.testing.assert_allclose(a(t, k), b(t, k), rtol=rtol, atol=atol * (1 + a.max_abs(k)))


def _sample_spline(n: int = 16, degree: int = 3) -> PeriodicSpline:
    t = np.arange(n) / n
    return PeriodicSpline(t, np.sin(TWO_PI * t) + 0.3 * np.cos(2 * TWO_PI * t), degree=degree)


def _all_gaits() -> list[Gait]:
    base = [
        Sinusoid(0.7, offset=0.1, phase=0.4),
        Fourier(a0=0.2, cos=(0.5, -0.1), sin=(0.3, 0.0, 0.05)),
        Expression("sin(2*pi*t + 0.5*cos(2*pi*t))"),
        _sample_spline(),
        _sample_spline(degree=1),
        velocity_modulated(0.8, 0.5, offset=-0.2),
    ]
    derived = [-base[0], base[1].scaled(2.5), base[2].shifted(0.3), base[3].plus(-1.0),
               (-base[4]).shifted(0.125).plus(0.5).scaled(3.0)]
    return base + derived


# ----------------------------------------------------------------- derivatives
def test_sinusoid_derivatives_closed_form():
    A, O, P = 0.7, 0.1, 0.4
    g = Sinusoid(A, offset=O, phase=P)
    x = TWO_PI * T_TEST + P
    expected = [O + A * np.sin(x), A * TWO_PI * np.cos(x), -A * TWO_PI**2 * np.sin(x), -A * TWO_PI**3 * np.cos(x)]
    for k in range(4):
        np.testing.assert_allclose(g(T_TEST, k), expected[k], rtol=1e-13, atol=1e-12)


def test_fourier_derivatives_closed_form_and_fd():
    g = Fourier(a0=0.2, cos=(0.5, -0.1), sin=(0.3, 0.0, 0.05))
    t = T_TEST
    w = TWO_PI
    f = 0.2 + 0.5 * np.cos(w * t) - 0.1 * np.cos(2 * w * t) + 0.3 * np.sin(w * t) + 0.05 * np.sin(3 * w * t)
    f3 = (0.5 * w**3 * np.sin(w * t) - 0.1 * (2 * w) ** 3 * np.sin(2 * w * t)
          - 0.3 * w**3 * np.cos(w * t) - 0.05 * (3 * w) ** 3 * np.cos(3 * w * t))
    np.testing.assert_allclose(g(t), f, rtol=1e-13)
    np.testing.assert_allclose(g(t, 3), f3, rtol=1e-12)
    for k in (1, 2, 3):
        np.testing.assert_allclose(g(t, k), _fd(g, t, k), rtol=1e-7, atol=1e-7 * g.max_abs(k))


def test_expression_derivatives_closed_form():
    m = 0.5
    g = Expression(f"sin(2*pi*t + {m}*cos(2*pi*t))")
    th = TWO_PI * T_TEST
    psi = th + m * np.cos(th)
    p1 = TWO_PI * (1 - m * np.sin(th))  # psi'
    p2 = -TWO_PI**2 * m * np.cos(th)  # psi''
    p3 = TWO_PI**3 * m * np.sin(th)  # psi'''
    f1 = np.cos(psi) * p1
    f2 = -np.sin(psi) * p1**2 + np.cos(psi) * p2
    f3 = -np.cos(psi) * p1**3 - 3 * np.sin(psi) * p1 * p2 + np.cos(psi) * p3
    for k, exp in enumerate([np.sin(psi), f1, f2, f3]):
        np.testing.assert_allclose(g(T_TEST, k), exp, rtol=1e-12, atol=1e-12 * TWO_PI**k)


@pytest.mark.parametrize("gait", _all_gaits(), ids=lambda g: type(g).__name__)
def test_derivatives_match_finite_differences(gait):
    # T_TEST stays > 2h away from the spline knots j/16, so FD is exact up to rounding there
    for k in (1, 2, 3):
        np.testing.assert_allclose(gait(T_TEST, k), _fd(gait, T_TEST, k), rtol=1e-6,
                                   atol=1e-7 * (1 + gait.max_abs(k)))


def test_cubic_spline_is_c2_and_third_derivative_piecewise_constant():
    g = _sample_spline(8)
    knots = np.arange(8) / 8
    eps = 1e-9
    for k in (0, 1, 2):
        np.testing.assert_allclose(g(knots - eps, k), g(knots + eps, k), atol=1e-6 * (1 + g.max_abs(k)))
    # third derivative constant inside each interval, jumps at knots
    a, b = g(knots + 0.01, 3), g(knots + 0.11, 3)
    np.testing.assert_allclose(a, b, rtol=1e-12)
    assert np.max(np.abs(np.diff(a))) > 1.0


def test_linear_spline_derivatives():
    t = np.array([0.0, 0.25, 0.5, 0.75])
    v = np.array([0.0, 1.0, 0.0, -2.0])
    g = PeriodicSpline(t, v, degree=1)
    slopes = np.array([4.0, -4.0, -8.0, 8.0])  # last piece closes to t = 1 (value 0)
    mid = t + 0.125
    np.testing.assert_allclose(g(mid), [0.5, 0.5, -1.0, -1.0])
    np.testing.assert_allclose(g(mid, 1), slopes)
    np.testing.assert_allclose(g(t, 1), slopes)  # right-continuous at knots
    assert np.all(g(mid, 2) == 0.0) and np.all(g(mid, 3) == 0.0)
    assert g.max_abs() == 2.0
    assert g.max_abs(1) == 8.0


def test_transformed_derivatives():
    base = Fourier(a0=0.3, sin=(1.0, 0.2))
    g = (-base).shifted(0.2).plus(0.5).scaled(2.0)
    assert isinstance(g, Transformed) and g.base is base  # chains are folded
    assert (g.scale, g.shift, g.offset) == (-2.0, 0.2, 1.0)
    for k in range(4):
        expected = -2.0 * base(T_TEST - 0.2, k) + (1.0 if k == 0 else 0.0)
        np.testing.assert_allclose(g(T_TEST, k), expected, rtol=1e-14, atol=1e-14)


def test_derivative_argument_checked():
    g = Sinusoid(1.0)
    for bad in (-1, 4, 1.5, True):
        with pytest.raises(ValueError, match="derivative"):
            g(0.1, bad)


# ----------------------------------------------------------------- periodicity
@pytest.mark.parametrize("gait", _all_gaits(), ids=lambda g: type(g).__name__)
def test_periodic_wrapping_and_shapes(gait):
    t = np.array([[0.05, 0.3], [0.62, 0.88]])
    for k in range(4):
        ref = gait(t, k)
        assert ref.shape == (2, 2)
        for m in (-3, -1, 1, 7):
            np.testing.assert_allclose(gait(t + m, k), ref, rtol=1e-10, atol=1e-10 * (1 + gait.max_abs(k)))
    assert gait(0.3).shape == ()
    np.testing.assert_allclose(gait(0.0), gait(1.0), atol=1e-12)


def test_samples_uniform_grid():
    g = Sinusoid(2.0)
    t, v = g.samples(8, derivative=1)
    np.testing.assert_array_equal(t, np.arange(8) / 8)
    np.testing.assert_allclose(v, 2 * TWO_PI * np.cos(TWO_PI * t))
    with pytest.raises(ValueError, match="n"):
        g.samples(0)


# ----------------------------------------------------------------------- mean
def test_mean_values():
    assert Sinusoid(0.5, offset=0.2).mean() == 0.2
    assert Fourier(a0=-0.3, cos=(1.0,)).mean() == -0.3
    e = Expression("1 + sin(2*pi*t)**2")
    assert e.mean() == pytest.approx(1.5, abs=1e-13)
    s = _sample_spline(16)
    assert s.mean() == pytest.approx(quad(lambda x: float(s(x)), 0, 1, points=np.arange(17) / 16)[0], abs=1e-12)
    lin = PeriodicSpline([0.0, 0.25, 0.5, 0.75], [0.0, 1.0, 0.0, -2.0], degree=1)
    assert lin.mean() == pytest.approx((0.5 + 0.5 - 1.0 - 1.0) / 4, abs=1e-15)
    g = (-Sinusoid(1.0, offset=0.4)).plus(0.1).shifted(0.3)
    assert g.mean() == pytest.approx(-0.3, abs=1e-15)


def test_max_abs():
    g = Sinusoid(0.7, phase=0.1)
    for k in range(4):
        assert g.max_abs(k) == pytest.approx(0.7 * TWO_PI**k, rel=1e-6)


# -------------------------------------------------------------------- splines
def test_spline_reproduces_samples_closed_and_open():
    t_open = np.arange(10) / 10
    v = np.cos(TWO_PI * t_open) + 0.2
    for degree in (1, 3):
        g_open = PeriodicSpline(t_open, v, degree=degree)
        np.testing.assert_allclose(g_open(t_open), v, atol=1e-14)
        g_closed = PeriodicSpline(np.append(t_open, 1.0), np.append(v, v[0]), degree=degree)
        _assert_same_gait(g_open, g_closed)


def test_spline_open_set_not_starting_at_zero():
    t = np.linspace(0.05, 0.95, 10)
    v = np.sin(TWO_PI * t)
    g = PeriodicSpline(t, v)
    np.testing.assert_allclose(g(t), v, atol=1e-14)
    np.testing.assert_allclose(g(t + 1.0), v, atol=1e-14)


@pytest.mark.parametrize(("degree", "order"), [(3, 4.0), (1, 2.0)])
def test_spline_convergence_rate(degree, order):
    f = lambda x: np.exp(np.sin(TWO_PI * x))  # noqa: E731
    dense = np.linspace(0, 1, 2001)
    errors = []
    for n in (16, 32, 64):
        t = np.arange(n) / n
        errors.append(np.max(np.abs(PeriodicSpline(t, f(t), degree=degree)(dense) - f(dense))))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(rates - order) < 0.35), rates


def test_spline_rejects_non_periodic():
    t = np.linspace(0, 1, 9)
    with pytest.raises(ValueError, match=r"gait samples are not periodic: f\(0\)=0.0 != f\(1\)=1.0"):
        PeriodicSpline(t, t)
    # tiny mismatch relative to the value range is accepted
    v = np.sin(TWO_PI * t)
    v[-1] = v[0] + 1e-12
    assert PeriodicSpline(t, v)(1.0) == pytest.approx(v[0], abs=1e-15)


@pytest.mark.parametrize(
    ("t", "v", "degree", "match"),
    [
        ([0.0, 0.5, 0.4, 0.8], [0, 1, 2, 3], 3, "strictly increasing"),
        ([0.0, 0.3, 0.3, 0.8], [0, 1, 2, 3], 3, "strictly increasing"),
        ([-0.1, 0.3, 0.5, 0.8], [0, 1, 2, 3], 3, r"\[0, 1\]"),
        ([0.0, 0.3, 0.5, 1.2], [0, 1, 2, 3], 3, r"\[0, 1\]"),
        ([0.0, 0.3, 0.6], [0, 1, 2], 3, "at least 4"),
        ([0.0], [1.0], 1, "at least 2"),
        ([0.0, np.nan, 0.5, 0.8], [0, 1, 2, 3], 3, "^t contains NaN"),
        ([0.0, 0.2, 0.5, 0.8], [0, np.inf, 2, 3], 3, "^values contains NaN"),
        ([0.0, 0.2, 0.5, 0.8], [0, 1, 2], 3, "same length"),
        ([0.0, 0.2, 0.5, 0.8], [0, 1, 2, 3], 2, "degree"),
    ],
)
def test_spline_rejects_bad_samples(t, v, degree, match):
    with pytest.raises(ValueError, match=match):
        PeriodicSpline(t, v, degree=degree)


def test_spline_is_frozen_and_arrays_readonly():
    g = _sample_spline()
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.degree = 1
    with pytest.raises(ValueError):
        g.values[0] = 5.0
    src = np.arange(5) / 5
    vals = np.cos(TWO_PI * src)
    g2 = PeriodicSpline(src, vals)
    vals[0] = 100.0  # caller's array is copied
    assert g2(0.0) == pytest.approx(1.0)


def test_from_csv_variants(tmp_path):
    t = np.arange(12) / 12
    v = np.sin(TWO_PI * t)
    ref = PeriodicSpline(t, v)
    p1 = tmp_path / "comma.csv"
    p1.write_text("t,phi\n" + "".join(f"{a!r}, {b!r}\n" for a, b in zip(t.tolist(), v.tolist())))
    p2 = tmp_path / "ws.txt"
    p2.write_text("# comment\n\n" + "".join(f"{a!r}\t {b!r}\n" for a, b in zip(t.tolist(), v.tolist())))
    for p in (p1, p2):
        g = PeriodicSpline.from_csv(p)
        assert g == ref and g.source == str(p)
        assert g.spec() == f"file:{p}"
    lin = PeriodicSpline.from_csv(p1, degree=1)
    assert lin.degree == 1 and lin.spec() == f"file:{p1},degree=1"
    bad = tmp_path / "bad.csv"
    bad.write_text("t,phi\n0,1\n0.5,oops\n")
    with pytest.raises(ValueError, match="line 3"):
        PeriodicSpline.from_csv(bad)
    three = tmp_path / "three.csv"
    three.write_text("0 1 2\n0.5 1 2\n")
    with pytest.raises(ValueError, match="2 columns"):
        PeriodicSpline.from_csv(three)


def test_from_npz_key_selection(tmp_path):
    t = np.arange(10) / 10
    v = np.cos(TWO_PI * t)
    single = tmp_path / "single.npz"
    np.savez(single, t=t, whatever=v)
    assert PeriodicSpline.from_npz(single) == PeriodicSpline(t, v)
    many = tmp_path / "many.npz"
    np.savez(many, t=t, tau=2 * v, extra=3 * v)
    assert PeriodicSpline.from_npz(many) == PeriodicSpline(t, 2 * v)
    g = PeriodicSpline.from_npz(many, value_key="extra", degree=1)
    assert g == PeriodicSpline(t, 3 * v, degree=1)
    assert g.spec() == f"file:{many},value_key=extra,degree=1"
    _assert_same_gait(parse_gait_spec(g.spec()), g)
    ambiguous = tmp_path / "ambiguous.npz"
    np.savez(ambiguous, t=t, a=v, b=v)
    with pytest.raises(ValueError, match="value_key"):
        PeriodicSpline.from_npz(ambiguous)
    with pytest.raises(ValueError, match="'time'"):
        PeriodicSpline.from_npz(single, t_key="time")
    tk = tmp_path / "tk.npz"
    np.savez(tk, time=t, phi=v)
    g2 = PeriodicSpline.from_npz(tk, t_key="time")
    assert parse_gait_spec(g2.spec()) == g2 == PeriodicSpline(t, v)
    garbage = tmp_path / "garbage.npz"
    garbage.write_text("not a zip archive")
    with pytest.raises(ValueError, match="not a valid .npz"):
        parse_gait_spec(f"file:{garbage}")


# ------------------------------------------------------------------ expression
@pytest.mark.parametrize(
    ("text", "token"),
    [
        ("__import__('os')", "__import__"),
        ("t.real", ".real"),
        ("(lambda: 1)()", "lambda"),
        ("open('x')", "open"),
        ("[1][0]", r"\[1\]\[0\]"),
        ("x", "'x'"),
        ("sin(t)**t.__class__", "__class__"),
        ("'abc'", "abc"),
        ("[t for t in (1,)]", "ListComp"),
        ("sin(x=t)", "keyword"),
        ("sin(t, t)", "one argument"),
        ("t % 1", "Mod"),
        ("t if 1 else 0", "IfExp"),
        ("True", "True"),
        ("sin(2*pi*t", "syntax"),
        ("", "empty"),
    ],
)
def test_expression_rejects_unsafe_or_invalid(text, token):
    with pytest.raises(ValueError, match=token):
        Expression(text)


def test_expression_never_runs_code(monkeypatch):
    """eval/exec are never called and compile() is only used to build an AST."""
    import ast
    import builtins

    real_compile = builtins.compile
    calls = []

    def forbidden(*args, **kwargs):
        calls.append(args)
        raise AssertionError("code execution attempted")

    def ast_only_compile(source, filename, mode, flags=0, *args, **kwargs):
        if not flags & ast.PyCF_ONLY_AST:
            forbidden(source)
        return real_compile(source, filename, mode, flags, *args, **kwargs)

    monkeypatch.setattr(builtins, "eval", forbidden)
    monkeypatch.setattr(builtins, "exec", forbidden)
    monkeypatch.setattr(builtins, "compile", ast_only_compile)
    g = Expression("0.3*sin(2*pi*t)**3 + exp(cos(2*pi*t))")
    assert float(g(0.25, 1)) == pytest.approx(-TWO_PI, rel=1e-12)  # sin=1, cos=0 at t=1/4
    with pytest.raises(ValueError, match="__import__"):
        Expression("__import__('os').system('echo pwned')")
    assert calls == []


@pytest.mark.parametrize("text", ["t", "sin(t)", "t*sin(2*pi*t)", "sin(2*pi*t) + 0.01*t"])
def test_expression_rejects_non_periodic(text):
    with pytest.raises(ValueError, match="expression is not 1-periodic"):
        Expression(text)


def test_expression_rejects_derivative_mismatch():
    # value is periodic (0 at both ends) but f'(0) != f'(1)
    with pytest.raises(ValueError, match=r"not 1-periodic: f'\(0\)"):
        Expression("sin(pi*t)")


@pytest.mark.parametrize("text", ["log(sin(2*pi*t))", "1/sin(2*pi*t)", "sqrt(sin(2*pi*t))", "9**9**9"])
def test_expression_rejects_nan_inf(text):
    with pytest.raises(ValueError, match="not finite"):
        Expression(text)


def test_expression_functions_and_constants():
    g = Expression("abs(cos(pi*t)) * 0 + e**cos(2*pi*t) + atan(sin(2*pi*t)) - arctan(0) + tanh(cosh(sinh(cos(2*pi*t))))")
    x = 0.37
    c = math.cos(TWO_PI * x)
    expected = math.e**c + math.atan(math.sin(TWO_PI * x)) + math.tanh(math.cosh(math.sinh(c)))
    assert float(g(x)) == pytest.approx(expected, rel=1e-14)
    assert float(Expression("2.5")(0.3, 1)) == 0.0
    assert Expression("  sin(2*pi*t) ") == Expression("sin(2*pi*t)")


# --------------------------------------------------------------- round trips
@pytest.mark.parametrize("gait", _all_gaits(), ids=lambda g: type(g).__name__)
def test_spec_round_trip(gait):
    again = parse_gait_spec(gait.spec())
    assert type(again) is type(gait)
    _assert_same_gait(again, gait, rtol=1e-15, atol=1e-15)
    assert again == gait


@pytest.mark.parametrize("gait", _all_gaits(), ids=lambda g: type(g).__name__)
def test_dict_round_trip(gait):
    d = json.loads(json.dumps(gait.to_dict()))
    again = gait_from_dict(d)
    assert type(again) is type(gait)
    assert again == gait
    _assert_same_gait(again, gait, rtol=1e-15, atol=1e-15)


def test_file_spline_dict_round_trip_without_file(tmp_path):
    p = tmp_path / "g.csv"
    t = np.arange(8) / 8
    p.write_text("".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(), np.sin(TWO_PI * t).tolist())))
    g = -PeriodicSpline.from_csv(p, degree=1)
    d = json.loads(json.dumps(g.to_dict()))
    p.unlink()
    again = gait_from_dict(d)
    _assert_same_gait(again, g)
    assert again.spec() == g.spec() == f"transform:scale=-1.0,shift=0.0,offset=0.0|file:{p},degree=1"


def test_parse_gait_spec_examples():
    assert parse_gait_spec("sine:amp=0.5,phase=pi/2") == Sinusoid(0.5, phase=math.pi / 2)
    assert parse_gait_spec(" sine: amplitude = 1e-1 , offset=-2 ") == Sinusoid(0.1, offset=-2.0)
    assert parse_gait_spec("fourier:a0=1,cos=0.5;0.25,sin=2") == Fourier(1.0, cos=(0.5, 0.25), sin=(2.0,))
    assert parse_gait_spec("fourier:sin=1") == Fourier(sin=(1.0,))
    e = parse_gait_spec("expr:0.8*sin(2*pi*t + 0.5*cos(2*pi*t))")
    _assert_same_gait(e, velocity_modulated(0.8, 0.5))
    s = parse_gait_spec("spline:values=0;1;0;-1,degree=1")
    np.testing.assert_allclose(s([0.0, 0.25, 0.5, 0.75, 0.125]), [0, 1, 0, -1, 0.5])
    tr = parse_gait_spec("transform:scale=-1|sine:amplitude=1")
    _assert_same_gait(tr, Sinusoid(-1.0))


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ("sine", "kind:"),
        ("wave:amplitude=1", "unknown gait kind 'wave'"),
        ("sine:amplitude=1,freq=2", "unknown key 'freq'"),
        ("sine:amplitude=abc", "bad number for 'amplitude'"),
        ("sine:offset=1", "missing amplitude"),
        ("sine:amp=1,amplitude=2", "given twice"),
        ("sine:amplitude=nan", "finite"),
        ("sine:amplitude", "key=value"),
        ("fourier:cos=1;;2", "empty value for 'cos'"),
        ("fourier:sin=1;x", "bad number for 'sin'"),
        ("expr:t", "not 1-periodic"),
        ("expr:os.system('ls')", "os.system"),
        ("expr:sin(2*pi*t).real", "attribute"),
        ("file:/nonexistent/gait.csv", "cannot read"),
        ("file:gait.json", "unknown file type"),
        ("file:g.csv,value_key=x", "npz"),
        ("spline:t=0;0.5", "missing values"),
        ("spline:values=0;1;2;3,degree=2", "degree must be 1 or 3"),
        ("transform:scale=2", r"\|<gait spec>"),
        ("transform:scale=2,zoom=1|sine:amp=1", "unknown key 'zoom'"),
        ("sine:amplitude=t", "bad number"),
    ],
)
def test_parse_gait_spec_errors(spec, match):
    with pytest.raises(ValueError, match=match) as info:
        parse_gait_spec(spec)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("gait", _all_gaits(), ids=lambda g: type(g).__name__)
def test_pickle_round_trip(gait):
    import pickle

    again = pickle.loads(pickle.dumps(gait))
    assert again == gait
    _assert_same_gait(again, gait, rtol=0.0, atol=0.0)


def test_gait_from_dict_errors():
    with pytest.raises(ValueError, match="kind"):
        gait_from_dict({"amplitude": 1.0})
    with pytest.raises(ValueError, match="unknown keys"):
        gait_from_dict({"kind": "sine", "amplitude": 1.0, "freq": 2.0})
    with pytest.raises(ValueError, match="missing keys"):
        gait_from_dict({"kind": "expr"})
    with pytest.raises(ValueError, match="unknown gait kind"):
        gait_from_dict({"kind": "square"})


def test_constructor_validation():
    with pytest.raises(ValueError, match="amplitude"):
        Sinusoid(float("nan"))
    with pytest.raises(ValueError, match=r"cos\[1\]"):
        Fourier(cos=(1.0, "x"))
    with pytest.raises(ValueError, match="sin must be a sequence"):
        Fourier(sin=1.0)
    with pytest.raises(ValueError, match="c must be"):
        Sinusoid(1.0).scaled(float("inf"))
    assert Fourier(cos=[1, 2]).cos == (1.0, 2.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        Sinusoid(1.0).amplitude = 2.0


# ------------------------------------------------------------ velocity modulated
def test_velocity_modulated_is_fast_below_offset_for_positive_modulation():
    A, m, O = 0.8, 0.5, 0.1
    g = velocity_modulated(A, m, offset=O)
    t, f = g.samples(20000)
    speed = np.abs(g(t, 1))
    below = f < O
    # shorter time spent below the offset, at a higher mean angular speed
    assert below.mean() < 0.4
    assert speed[below].mean() > 1.5 * speed[~below].mean()
    # mirrored behaviour for negative modulation and for the negated gait
    for mirrored in (velocity_modulated(A, -m, offset=O), (-velocity_modulated(A, m)).plus(O)):
        fm = mirrored(t)
        sm = np.abs(mirrored(t, 1))
        below_m = fm < O
        assert below_m.mean() > 0.6
        assert sm[below_m].mean() < sm[~below_m].mean() / 1.5
    # same range as the sinusoid; zero modulation gives the sinusoid
    assert g.max_abs() == pytest.approx(abs(O) + A, rel=1e-6)
    _assert_same_gait(velocity_modulated(A, 0.0, O), Sinusoid(A, offset=O))


def test_velocity_modulated_mean_is_bessel():
    for A, m, O in ((0.8, 0.5, 0.1), (1.2, -0.9, 0.0)):
        assert velocity_modulated(A, m, O).mean() == pytest.approx(O + A * j1(m), abs=1e-13)
