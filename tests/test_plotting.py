"""Tests of swimoc.plotting and of the store -> redraw path of the figure scripts (fast, headless)."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.image import AxesImage
from matplotlib.patches import Circle
from matplotlib.quiver import Quiver

from swimoc import ExternalSwimmer, InternalSwimmer, Params, Sinusoid, periodic_orbit, velocity_modulated
from swimoc.io import load_arrays, save_arrays
from swimoc.plotting import (DEFAULT_STYLE, OrbitData, field_from_samples, motility_map, new_figure,
                             plot_snapshots, plot_time_series, plot_trajectory, savefig, swimmer_outline)
from swimoc.theory.external import velocity_field

ROOT = Path(__file__).resolve().parents[1]
TWO_PI = 2.0 * np.pi


def load_script(name: str):
    """Import problems/<name>.py as a module (scripts are not a package)."""
    path = ROOT / "problems" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"_swimoc_problem_{name}", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses resolve their module through sys.modules
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def p_ext():
    return Params.paper(rho=0.15, eps=0.4)


@pytest.fixture(scope="module")
def ext_orbit(p_ext):
    return periodic_orbit(ExternalSwimmer(p_ext, modes=6), Sinusoid(1.0), n_time=64)


@pytest.fixture(scope="module")
def vm_orbit(p_ext):
    return periodic_orbit(ExternalSwimmer(p_ext, modes=6), velocity_modulated(1.0, 0.6), n_time=64)


@pytest.fixture(scope="module")
def int_orbit():
    model = InternalSwimmer(Params.paper(rho=0.2, eps=0.7), modes=6)
    return periodic_orbit(model, velocity_modulated(1.2, 0.7), intervals=24)


def axes(w=5.0, h=4.0):
    fig = new_figure(w, h)
    return fig, fig.add_subplot(111)


# ----------------------------------------------------------------------------- OrbitData
def test_orbit_data_closes_period_and_roundtrips(ext_orbit, tmp_path):
    d = OrbitData.from_orbit(ext_orbit)
    assert d.t[0] == 0.0 and d.t[-1] == 1.0 and d.t.size == ext_orbit.t.size + 1
    np.testing.assert_allclose(d.Q[:, -1], ext_orbit.dQ, atol=1e-14)
    np.testing.assert_allclose(d.angle[-1], d.angle[0])
    path = save_arrays(tmp_path / "o.npz", d.to_arrays("x_"))
    arrays, _ = load_arrays(path)
    d2 = OrbitData.from_arrays(arrays, "x_")
    assert (d2.kind, d2.actuation, d2.rho) == ("external", "phi", 0.15)
    for name in ("t", "angle", "angle_dot", "phi", "Q", "dQ", "tail_x", "tail_y", "torque"):
        np.testing.assert_array_equal(getattr(d2, name), getattr(d, name))


def test_orbit_data_cycles_match_solver_path(int_orbit):
    d = OrbitData.from_orbit(int_orbit)
    assert d.kind == "internal" and d.actuation == "alpha"
    np.testing.assert_allclose(d.cycle_starts(7), int_orbit.path(7), atol=1e-15)
    c1, r1 = d.circle()
    c2, r2 = int_orbit.circle()
    np.testing.assert_allclose(c1, c2)
    assert r1 == pytest.approx(r2)
    t, angle, phi, Q = d.over_cycles(3)
    # the period ends land on the cycle starts and phi drifts by dphi per period
    for n in range(4):
        k = int(np.argmin(np.abs(t - n)))
        np.testing.assert_allclose(Q[:, k], d.cycle_starts(3)[n], atol=1e-13)
        assert phi[k] == pytest.approx(d.phi[0] + n * d.dphi, abs=1e-13)


# ----------------------------------------------------------------------------- motility maps
def test_motility_map_quiver_colour_and_positive_omega(p_ext, ext_orbit):
    fig, ax = axes()
    art = motility_map(ax, lambda y: velocity_field(p_ext, y), psi_range=(-9, 9), y_range=(-2, 2),
                       curves=[ext_orbit], component="e1", resolution=300)
    assert isinstance(art.quiver, Quiver) and art.quiver in ax.collections
    assert isinstance(art.image, AxesImage) and art.colorbar is not None
    assert art.zero_contour is not None  # C cos(phi) vanishes at +-pi/2 inside the window
    (om,) = art.omegas
    # counter-clockwise gait curve: winding +1 only, pixel area = int phidot^2 dt (eq. pos)
    assert set(np.unique(om.winding)) == {0, 1}
    phidot = ext_orbit.sample("phidot")
    assert om.signed_area == pytest.approx(np.mean(phidot**2), rel=0.02)
    # the shading image has the +1 colour at the centre of Omega and nothing outside
    rgba = om.image.get_array()
    mid = rgba[rgba.shape[0] // 2, rgba.shape[1] // 2]
    np.testing.assert_allclose(mid[:3], to_rgba(DEFAULT_STYLE.positive)[:3])
    assert mid[3] == pytest.approx(DEFAULT_STYLE.omega_alpha)
    assert rgba[0, 0, 3] == 0.0


def test_motility_map_clockwise_and_figure_eight_shading():
    s = TWO_PI * np.arange(400) / 400
    cw = (np.cos(s), -np.sin(s), "clockwise")
    eight = (np.sin(2 * s), np.sin(s), "figure eight")
    fig, ax = axes()
    art = motility_map(ax, lambda y: np.cos(y), psi_range=(-1.5, 1.5), y_range=(-1.5, 1.5), curves=[cw, eight],
                       ylabel="alpha", resolution=240)
    assert art.quiver is None and art.image is not None  # scalar field: colour map only
    a_cw, a_eight = art.omegas
    assert a_cw.signed_area == pytest.approx(-np.pi, rel=0.03)
    assert set(np.unique(a_cw.winding)) == {-1, 0}
    assert set(np.unique(a_eight.winding)) == {-1, 0, 1}
    assert abs(a_eight.signed_area) < 0.05  # the two lobes cancel
    rgba = a_cw.image.get_array()
    np.testing.assert_allclose(rgba[120, 120, :3], to_rgba(DEFAULT_STYLE.negative)[:3])
    assert ax.get_legend() is not None


def test_field_from_samples_matches_field(p_ext):
    y = np.linspace(-3, 3, 601)
    f = field_from_samples(y, velocity_field(p_ext, y))
    q = np.array([[-1.0, 0.3], [2.0, 0.0]])
    np.testing.assert_allclose(f(q), velocity_field(p_ext, q), rtol=1e-4, atol=1e-9)
    with pytest.raises(ValueError):
        field_from_samples(y[::-1], velocity_field(p_ext, y))


def test_motility_map_rejects_bad_input(p_ext):
    fig, ax = axes()
    with pytest.raises(ValueError):
        motility_map(ax, None, psi_range=(1, -1), y_range=(-1, 1))
    with pytest.raises(ValueError):
        motility_map(ax, lambda y: velocity_field(p_ext, y), psi_range=(-1, 1), y_range=(-1, 1), component="e3")


# ----------------------------------------------------------------------------- trajectories
def test_plot_trajectory_external(ext_orbit):
    fig, ax = axes()
    art = plot_trajectory(ax, ext_orbit, cycles=4)
    np.testing.assert_allclose(art.cycle_starts, ext_orbit.path(4), atol=1e-15)
    x, y = art.line.get_data()
    np.testing.assert_allclose([x[-1], y[-1]], 4 * ext_orbit.dQ, atol=1e-13)
    assert art.circle is None  # no rotation: straight on average


def test_plot_trajectory_internal_draws_circle(int_orbit):
    fig, ax = axes()
    art = plot_trajectory(ax, int_orbit, cycles=2000, fit_circle=True)
    assert isinstance(art.circle, Circle)
    centre, radius = int_orbit.circle()
    assert art.circle.get_radius() == pytest.approx(radius)
    # every cycle start lies on the circle
    dist = np.hypot(*(art.cycle_starts - centre).T)
    np.testing.assert_allclose(dist, radius, rtol=1e-9)


def test_plot_time_series_layouts(ext_orbit, int_orbit):
    fig = new_figure(5, 6)
    ax = [fig.add_subplot(3, 1, i + 1) for i in range(3)]
    with pytest.raises(ValueError):
        plot_time_series(ax, ext_orbit)
    art = plot_time_series(ax[:2], ext_orbit, cycles=2)
    t, phi = art.actuation.get_data()
    assert t[-1] == pytest.approx(2.0) and np.max(phi) == pytest.approx(1.0, abs=1e-3)
    assert art.phi is None
    fig = new_figure(5, 6)
    ax = [fig.add_subplot(3, 1, i + 1) for i in range(3)]
    art = plot_time_series(ax, int_orbit, cycles=2)
    assert art.phi is not None and len(art.Q) == 2


# ----------------------------------------------------------------------------- snapshots
@pytest.mark.parametrize("layout", ["row", "overlay", "grid"])
def test_plot_snapshots_count_and_geometry(ext_orbit, layout):
    fig, ax = axes(8, 3)
    art = plot_snapshots(ax, ext_orbit, n=5, layout=layout)
    cargos = [p for p in ax.patches if isinstance(p, Circle)]
    assert len(cargos) == 5 and len(art.tails) == 5
    assert all(c.get_radius() == pytest.approx(0.15) for c in cargos)
    # cargo frame: the tail starts on the cargo boundary, at rho e_phi from its centre
    for c, tail, off in zip(art.cargos, art.tails, art.offsets):
        x, y = tail.get_data()
        assert np.hypot(x[0] - c.center[0], y[0] - c.center[1]) == pytest.approx(0.15, abs=1e-12)
        np.testing.assert_allclose(c.center, off, atol=1e-12)
        length = np.sum(np.hypot(np.diff(x), np.diff(y)))
        assert 1.0 <= length < 1.05  # inextensible tail, small deflection


def test_snapshots_attachment_frame(int_orbit):
    d = OrbitData.from_orbit(int_orbit)
    centre, tail, _ = swimmer_outline(d, 3, frame="attachment")
    np.testing.assert_allclose(tail[:, 0], 0.0, atol=1e-12)  # origin at the contact point
    assert np.hypot(*centre) == pytest.approx(d.rho)
    fig, ax = axes(8, 3)
    art = plot_snapshots(ax, int_orbit, n=4)
    assert len(art.cargos) == 4
    with pytest.raises(ValueError):
        plot_snapshots(ax, int_orbit, frame="lab")


def test_savefig_writes_png(tmp_path, ext_orbit):
    fig, ax = axes()
    plot_trajectory(ax, ext_orbit, cycles=2)
    path = savefig(fig, tmp_path / "sub" / "traj")
    assert path.suffix == ".png" and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plotting_never_imports_pyplot():
    code = "import sys, swimoc.plotting; assert 'matplotlib.pyplot' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


# ----------------------------------------------------------------------------- scripts: compute -> store -> redraw
def test_demo_compute_then_plot_from_npz(tmp_path):
    demo = load_script("demo")
    opts = demo.DemoOptions(out=tmp_path, nodes=6, n_time=64, cycles=3)
    summary = demo.compute(opts)
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert set(on_disk["gaits"]) == {"sine", "modulated"}
    for r in on_disk["gaits"].values():
        vals = r["dQ_numerical"] + r["dQ_first_order"] + [r["dphi"], r["torque_max"]]
        assert all(isinstance(v, float) and np.isfinite(v) for v in vals)
    assert on_disk["nodes"] == 6 and on_disk["provenance"]["swimoc"]
    assert summary["gaits"]["sine"]["dQ_numerical"][0] < 0  # head first
    assert summary["gaits"]["modulated"]["dQ_numerical"][1] > 0  # lateral drift to +e2
    (tmp_path / "demo.json").unlink()  # the redraw needs the arrays only
    pngs = demo.plot(opts)
    assert [p.name for p in pngs] == ["motility_map.png", "trajectories.png"]
    assert all(p.stat().st_size > 10_000 for p in pngs)
    assert "dQ/period" in demo.report(summary)


def test_paper_external_redraw_from_npz_alone(tmp_path):
    mod = load_script("paper_figures_external")
    opts = mod.ExternalFigureOptions(out=tmp_path, nodes=6, n_time=64, n_amplitudes=24, a_max=8.0)
    for f in ("fig2", "fig4"):
        mod.COMPUTE[f](opts)
        (tmp_path / f"{f}.json").unlink()
        assert mod.PLOT[f](opts).stat().st_size > 10_000
    rows = (tmp_path / "fig4_table.csv").read_text().splitlines()
    assert rows[0].startswith("A,dQx_numerical,dQx_first_order") and len(rows) == 25
    arrays, _ = load_arrays(tmp_path / "fig4.npz")
    assert arrays["switch_num"].size == 2  # two switches below A = 8
    np.testing.assert_allclose(arrays["switch_num"], arrays["switch_first"], rtol=0.05)
