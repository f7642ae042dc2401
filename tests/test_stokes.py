"""Tests of swimoc.theory.stokes: winding numbers, signed areas and Stokes-area integrals."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import j1

from swimoc.theory.stokes import area_integral, area_integral_grid, signed_area, signed_chord, winding_number

TWO_PI = 2.0 * np.pi


def e_phi(y):
    return np.stack([np.cos(y), np.sin(y)])


def circle(n=400, r=1.0, cx=0.0, cy=0.0, turns=1, clockwise=False):
    s = TWO_PI * turns * np.arange(n) / n
    x, y = cx + r * np.cos(s), cy + r * np.sin(s)
    return (x, -y + 2 * cy) if clockwise else (x, y)


def gait_curve(kind, n=2048):
    """(phidot, phi) on a uniform grid for a few closed-form angle gaits."""
    t = np.arange(n) / n
    w = TWO_PI
    if kind == "sinusoid":
        A = 1.3
        return A * w * np.cos(w * t), A * np.sin(w * t)
    if kind == "modulated":  # phi = A sin(2 pi t + m cos 2 pi t)
        A, m = 2.0, 0.6
        th = w * t + m * np.cos(w * t)
        return A * np.cos(th) * w * (1.0 - m * np.sin(w * t)), A * np.sin(th)
    if kind == "harmonics":  # several turning points, self-intersecting (phidot, phi) curve
        phi = np.sin(w * t) + 0.5 * np.sin(2 * w * t) + 0.3 * np.cos(3 * w * t) + 0.3 * np.sin(5 * w * t + 0.3)
        dphi = w * np.cos(w * t) + w * np.cos(2 * w * t) - 0.9 * w * np.sin(3 * w * t) + 1.5 * w * np.cos(5 * w * t + 0.3)
        return dphi, phi
    raise AssertionError(kind)


# --------------------------------------------------------------------------- winding numbers
def test_winding_number_ccw_circle_inside_outside():
    x, y = circle(r=2.0, cx=0.5, cy=-1.0)
    px = np.array([0.5, 1.9, -1.0, 3.0, 0.5, -2.0])
    py = np.array([-1.0, -1.0, -0.5, -1.0, 1.5, 2.0])
    np.testing.assert_array_equal(winding_number(x, y, px, py), [1, 1, 1, 0, 0, 0])


def test_winding_number_clockwise_and_double_turn():
    xc, yc = circle(clockwise=True)
    assert winding_number(xc, yc, 0.1, 0.2) == -1
    assert signed_area(xc, yc) < 0
    x2, y2 = circle(n=800, turns=2)
    np.testing.assert_array_equal(winding_number(x2, y2, [0.0, 0.5, 1.5], [0.0, -0.3, 0.0]), [2, 2, 0])


def test_winding_number_figure_eight_lobes():
    # (sin 2s, sin s): the upper lobe runs up on the right (ccw, +1), the lower one down on the right (cw, -1)
    s = TWO_PI * np.arange(1000) / 1000
    x, y = np.sin(2 * s), np.sin(s)
    np.testing.assert_array_equal(winding_number(x, y, [0.0, 0.0, 0.3, 1.5], [0.5, -0.5, -0.6, 0.0]), [1, -1, -1, 0])
    # equal lobe areas of opposite sign
    assert abs(signed_area(x, y)) < 1e-10


def test_winding_number_grid_path_matches_pointwise_rule():
    x, y = gait_curve("harmonics", n=512)
    X, Y = np.meshgrid(np.linspace(-25, 25, 61), np.linspace(-2.2, 2.2, 47))
    W = winding_number(x, y, X, Y)  # few distinct heights: per-row crossing path
    assert W.shape == X.shape
    assert set(np.unique(W)) >= {0, 1, 2}  # the curve winds twice around some points
    rng = np.random.default_rng(3)
    idx = rng.choice(X.size, size=200, replace=False)
    pointwise = np.array([winding_number(x, y, X.flat[i], Y.flat[i]) for i in idx])  # dense path
    np.testing.assert_array_equal(pointwise, W.flat[idx])


# --------------------------------------------------------------------------- areas and chords
def test_signed_area_ellipse():
    a, b = 1.3, 0.4
    s = TWO_PI * np.arange(500) / 500
    x, y = a * np.cos(s), b * np.sin(s)
    assert signed_area(x, y) == pytest.approx(np.pi * a * b, rel=1e-9)
    assert signed_area(x[::-1], y[::-1]) == pytest.approx(-np.pi * a * b, rel=1e-9)
    # the shoelace formula is the polygon's area: below the ellipse's, O(h^2)
    poly = signed_area(x, y, interpolation="linear")
    assert poly == pytest.approx(0.5 * 500 * a * b * np.sin(TWO_PI / 500), rel=1e-12)
    # a repeated endpoint is dropped
    assert signed_area(np.append(x, x[0]), np.append(y, y[0])) == pytest.approx(np.pi * a * b, rel=1e-9)


def test_signed_area_of_gait_curve_is_int_phidot_squared():
    # eq. (pos): area(Omega) = oint psi dphi = int_0^1 phidot^2 dt > 0
    for kind in ("sinusoid", "modulated", "harmonics"):
        dphi, phi = gait_curve(kind)
        area = signed_area(dphi, phi)
        assert area > 0
        assert area == pytest.approx(np.mean(dphi**2), rel=1e-9)


def test_signed_chord_circle():
    x, y = circle(n=2000)
    yq = np.array([-0.999, -0.5, 0.0, 0.3, 0.95])
    np.testing.assert_allclose(signed_chord(x, y, yq), 2 * np.sqrt(1 - yq**2), rtol=1e-9)
    np.testing.assert_array_equal(signed_chord(x, y, [1.5, -2.0]), [0.0, 0.0])
    xc, yc = circle(n=2000, clockwise=True)
    np.testing.assert_allclose(signed_chord(xc, yc, yq), -2 * np.sqrt(1 - yq**2), rtol=1e-9)
    # polygon chord: exact for a polygon (square [-1, 1]^2 and a triangle), O(h^2) for the circle
    sq_x, sq_y = np.array([-1.0, 1.0, 1.0, -1.0]), np.array([-1.0, -1.0, 1.0, 1.0])
    np.testing.assert_array_equal(signed_chord(sq_x, sq_y, [-0.9, 0.0, 0.7], interpolation="linear"), [2.0, 2.0, 2.0])
    np.testing.assert_allclose(
        signed_chord([0.0, 2.0, 0.0], [0.0, 0.0, 1.0], [0.25, 0.5], interpolation="linear"), [1.5, 1.0], rtol=1e-15
    )
    np.testing.assert_allclose(signed_chord(x, y, yq, interpolation="linear"), 2 * np.sqrt(1 - yq**2), atol=1e-4)


# --------------------------------------------------------------------------- area integrals
def test_area_integral_ellipse_cosine_exact():
    # int_ellipse cos(y) dA = 2 a b int_-1^1 cos(b u) sqrt(1-u^2) du = 2 pi a J1(b)
    a, b = 1.3, 2.1
    s = TWO_PI * np.arange(2000) / 2000
    x, y = a * np.cos(s), b * np.sin(s)
    val = area_integral(np.cos, x, y)
    assert val.shape == ()
    assert float(val) == pytest.approx(TWO_PI * a * j1(b), rel=1e-10)
    ones = area_integral(np.ones_like, x, y)
    assert float(ones) == pytest.approx(np.pi * a * b, rel=1e-10)


@pytest.mark.parametrize("kind", ["sinusoid", "modulated", "harmonics"])
def test_area_integral_equals_time_line_integral(kind):
    # paper: int_Omega C e_phi dpsi dphi = C int_0^1 phidot^2 e_phi dt (C = 1 here)
    dphi, phi = gait_curve(kind, n=2048)
    line = np.mean(dphi**2 * e_phi(phi), axis=1)
    area = area_integral(e_phi, dphi, phi)
    assert area.shape == (2,)
    np.testing.assert_allclose(area, line, rtol=1e-6, atol=1e-9 * np.abs(line).max())


def test_area_integral_is_geometric_and_converges():
    # the area integral sees only the curve: a non-uniform resampling gives the same value
    n = 3000
    t = np.arange(n) / n
    A, m = 2.0, 0.6
    s = t + 0.08 * np.sin(TWO_PI * t)  # monotone reparametrisation of the period
    th = TWO_PI * s + m * np.cos(TWO_PI * s)
    dphi = A * np.cos(th) * TWO_PI * (1 - m * np.sin(TWO_PI * s))
    phi = A * np.sin(th)
    ref_d, ref_p = gait_curve("modulated", n=4096)
    ref = np.mean(ref_d**2 * e_phi(ref_p), axis=1)
    np.testing.assert_allclose(area_integral(e_phi, dphi, phi), ref, rtol=1e-6)
    # polygon version converges at second order
    err = [np.abs(area_integral(e_phi, *gait_curve("modulated", n=k), interpolation="linear") - ref).max() for k in (256, 512)]
    assert err[1] < err[0] / 3.5
    assert err[1] < 1e-3 * np.abs(ref).max()


def test_area_integral_linear_exact_for_polygons():
    # unit square [-1, 1]^2, counter-clockwise: int cos(y) dA = 2 * 2 sin(1); triangle (0,0),(2,0),(0,1): int y dA = 1/3
    sq_x, sq_y = np.array([-1.0, 1.0, 1.0, -1.0]), np.array([-1.0, -1.0, 1.0, 1.0])
    assert float(area_integral(np.cos, sq_x, sq_y, interpolation="linear")) == pytest.approx(4 * np.sin(1.0), rel=1e-14)
    tri_x, tri_y = np.array([0.0, 2.0, 0.0]), np.array([0.0, 0.0, 1.0])
    assert float(area_integral(lambda y: y, tri_x, tri_y, interpolation="linear")) == pytest.approx(1 / 3, rel=1e-14)
    assert signed_area(tri_x, tri_y, interpolation="linear") == pytest.approx(1.0, rel=1e-15)


def test_area_integral_degenerate_and_validation():
    # constant y: no enclosed area
    x = np.linspace(-1, 1, 50)
    assert np.all(area_integral(e_phi, x, np.full(50, 0.3)) == 0.0)
    with pytest.raises(ValueError, match="interpolation"):
        area_integral(np.cos, *circle(), interpolation="cubic")
    with pytest.raises(ValueError, match="field"):
        area_integral(lambda y: np.zeros(3), *circle())
    with pytest.raises(ValueError, match="curve_x"):
        winding_number([0, 1, 2], [0, 1], 0.0, 0.0)
    with pytest.raises(ValueError, match="n must be"):
        area_integral(np.cos, *circle(), n=1)


# --------------------------------------------------------------------------- pixel quadrature
def test_area_integral_grid_converges():
    a, b, cx = 1.5, 0.8, 0.3
    x, y = circle(n=600)
    x, y = cx + a * x, b * y
    exact = np.pi * a * b * (a**2 / 4 + cx**2)  # int x^2 dA over the shifted ellipse
    errs = []
    for k in (50, 100, 200, 400):
        gx = np.linspace(cx - 1.1 * a, cx + 1.1 * a, k)
        gy = np.linspace(-1.1 * b, 1.1 * b, k)
        X, Y = np.meshgrid(gx, gy)
        errs.append(abs(float(area_integral_grid(lambda P, Q: P**2, x, y, X, Y)) - exact) / exact)
    assert errs[-1] < 5e-3
    assert errs[-1] < errs[0] / 4


def test_area_integral_grid_agrees_with_area_integral_for_y_fields():
    dphi, phi = gait_curve("harmonics", n=1024)
    ref = area_integral(e_phi, dphi, phi)
    X, Y = np.meshgrid(np.linspace(-26, 26, 1200), np.linspace(-2.2, 2.2, 600), indexing="xy")
    grid = area_integral_grid(lambda P, Q: e_phi(Q), dphi, phi, X, Y)
    assert grid.shape == (2,)
    # pixel error ~ (cells cut by the curve) * cell area: compare on the scale of |ref|
    np.testing.assert_allclose(grid, ref, rtol=0, atol=3e-4 * np.abs(ref).max())
    # precomputed values and 'ij' indexing give the same
    Xi, Yi = X.T, Y.T
    np.testing.assert_allclose(area_integral_grid(e_phi(Yi), dphi, phi, Xi, Yi), grid, rtol=1e-12)
    with pytest.raises(ValueError, match="uniform"):
        area_integral_grid(e_phi(Y), dphi, phi, X**3, Y)
