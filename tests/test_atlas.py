"""Motility atlases: definitions, resumable runs (SIGINT / SIGKILL), Dask, statuses, fast evaluators."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from swimoc.atlas import (DefinitionMismatch, RunOptions, SweepLocked, load_definition, open_atlas,
                          parse_definition, run_sweep)
from swimoc.atlas.journal import Journal

TINY = """
[atlas]
name = "tiny"
swimmer = "external"
evaluators = ["first_order", "orbit"]

[physics]
rho = 0.15

[gait]
family = "sinusoid"

[axes]
eps = [0.2, 0.4, 0.8]
amplitude = {{ start = 0.5, stop = 7.5, num = {num} }}

[resolution]
nodes = 6
n_time = 128  # every point within the 1e-6 error estimate (amplitudes up to 7.5)

[run]
chunk_points = 2
"""


def _write(tmp_path: Path, text: str, name: str = "tiny.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _assert_same(a, b) -> None:
    assert list(a.data_vars) == list(b.data_vars)
    for k in a.data_vars:
        if k == "wall_s":
            continue
        x, y = a[k].values, b[k].values
        if x.dtype.kind == "f":
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=0, err_msg=k)
            assert np.array_equal(np.isnan(x), np.isnan(y)), k
        else:
            assert np.array_equal(x, y), k
    for c in a.coords:
        assert np.array_equal(a[c].values, b[c].values), c


# ----------------------------------------------------------------------------- definitions
def test_definition_canonical_roundtrip_and_hash(tmp_path):
    d = load_definition(_write(tmp_path, TINY.format(num=8)))
    assert d.axis_names == ("eps", "amplitude") and d.shape == (3, 8)
    again = parse_definition(json.loads(d.to_json()))
    assert again == d and again.hash == d.hash and again.axis_names == ("eps", "amplitude")
    # the hash ignores name and description, not the physics
    renamed = parse_definition({**d.to_dict(), "atlas": {**d.to_dict()["atlas"], "name": "other"}})
    assert renamed.hash == d.hash
    changed = load_definition(_write(tmp_path, TINY.format(num=9), "b.toml"))
    assert changed.hash != d.hash
    # chunks: deterministic, cover every point once, one (rho, eps) per chunk
    chunks = d.chunks()
    flat = sorted(i for c in chunks for i in c)
    assert flat == list(range(d.n_points)) and chunks == d.chunks()
    for c in chunks:
        assert len({d.point(i)["eps"] for i in c}) == 1 and len(c) <= 2
    assert d.point(9) == {"rho": 0.15, "rf_over_L": 1e-3, "offset": 0.0, "phase": 0.0, "eps": 0.4,
                          "amplitude": 1.5}


@pytest.mark.parametrize("patch, needle", [
    (("[physics]", "[physics]\nrh0 = 1"), "'[physics].rh0'"),
    (("[gait]", "[gait]\namplitude = 1.0"), "[gait].amplitude: is also an axis"),
    (("eps = [0.2, 0.4, 0.8]", "eps = [0.2, -0.4]"), "[axes].eps[1]: must be > 0"),
    (("eps = [0.2, 0.4, 0.8]", "eps = [0.2, 0.2]"), "[axes].eps: values must be distinct"),
    (("eps = [0.2, 0.4, 0.8]", "tau_max = [1.0, 2.0]"), "'[axes].tau_max' (OCP axes need evaluator 'optimal')"),
    (("eps = [0.2, 0.4, 0.8]", "modulation = [0.1]"), "not a parameter of gait family 'sinusoid'"),
    (("n_time = 128", "n_time = 63"), "[resolution].n_time: must be even"),
    (("swimmer = \"external\"", "swimmer = \"fish\""), "[atlas].swimmer: must be one of external, internal"),
    (("[run]", "[ocp]\ntau_max = 1.0\n[run]"), "[ocp]: is only used by evaluator 'optimal'"),
    (("rho = 0.15", ""), "[physics].rho: is required"),
    (("num = 8", "num = 8, step = 1"), "give exactly one of 'num' or 'step'"),
])
def test_definition_errors_name_the_key(tmp_path, patch, needle):
    text = TINY.format(num=8).replace(*patch)
    with pytest.raises(ValueError) as e:
        load_definition(_write(tmp_path, text))
    assert needle in str(e.value)


def test_internal_first_order_needs_angle_drive(tmp_path):
    text = TINY.format(num=4).replace('swimmer = "external"', 'swimmer = "internal"\ndrive = "torque"')
    with pytest.raises(ValueError, match=r"\[atlas\].evaluators: first_order is available"):
        load_definition(_write(tmp_path, text))


# ----------------------------------------------------------------------------- resumability
def _wait_chunks(journal: Journal, n: int, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while len(journal.done_chunks()) < n:
        if proc.poll() is not None:
            raise AssertionError(f"sweep ended early (rc {proc.returncode}): {proc.stderr.read()}")
        if time.monotonic() - t0 > timeout:
            proc.kill()
            raise AssertionError("sweep too slow")
        time.sleep(0.02)


def _chunk_runs(journal: Journal) -> dict[int, str]:
    return {c: json.loads(journal.chunk_file(c).read_text())["run_id"] for c in journal.done_chunks()}


def test_interrupted_and_killed_sweep_resumes_point_for_point(tmp_path):
    toml = _write(tmp_path, TINY.format(num=8))
    defn = load_definition(toml)
    n_chunks = len(defn.chunks())
    whole = run_sweep(defn, tmp_path / "whole.nc", RunOptions(workers=0, progress=False))
    assert whole.complete and whole.chunks_computed == n_chunks
    assert not Journal(tmp_path / "whole.nc").exists()  # journal removed after a complete run

    out = tmp_path / "part.nc"
    journal = Journal(out)
    cmd = [sys.executable, "-m", "swimoc.atlas.cli", "run", str(toml), "--workers", "1", "--out", str(out),
           "--no-progress", "--keep-journal", "--throttle", "0.15"]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    # 1) Ctrl-C: exits 130 and writes a partial atlas
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, env=env)
    _wait_chunks(journal, 2, p)
    p.send_signal(signal.SIGINT)
    assert p.wait(timeout=60) == 130, p.stderr.read()
    after_int = _chunk_runs(journal)
    assert 2 <= len(after_int) < n_chunks
    part = open_atlas(out)
    assert 0 < part.attrs["points_pending"] < defn.n_points
    assert np.sum(part["status"].values == 0) == part.attrs["points_pending"]
    # 2) SIGKILL a few chunks later: nothing is assembled, the journal keeps what was finished
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, env=env)
    _wait_chunks(journal, len(after_int) + 2, p)
    p.kill()
    p.wait(timeout=30)
    p.stderr.close()
    after_kill = _chunk_runs(journal)
    assert len(after_int) + 2 <= len(after_kill) < n_chunks
    assert all(after_kill[c] == r for c, r in after_int.items())  # not recomputed
    before = {c: journal.chunk_file(c).read_bytes() for c in after_kill}
    # 3) resume with the same command (here in process): only the missing chunks are computed
    s = run_sweep(defn, out, RunOptions(workers=1, progress=False, keep_journal=True))
    assert s.complete and s.chunks_before == len(after_kill)
    assert s.chunks_computed == n_chunks - len(after_kill)
    final = _chunk_runs(journal)
    assert sorted(final) == list(range(n_chunks))
    assert all(journal.chunk_file(c).read_bytes() == b for c, b in before.items())
    assert sum(r == s.run_id for r in final.values()) == s.chunks_computed
    assert len(set(final.values())) == 3  # three runs, each chunk computed by exactly one of them
    _assert_same(open_atlas(tmp_path / "whole.nc"), open_atlas(out))
    # 4) and once more: nothing to do
    s2 = run_sweep(defn, out, RunOptions(workers=1, progress=False))
    assert s2.chunks_computed == 0 and s2.complete
    assert not journal.exists()


def test_changed_definition_is_refused(tmp_path):
    toml = _write(tmp_path, TINY.format(num=4))
    defn = load_definition(toml)
    out = tmp_path / "a.nc"
    # a partial run (journal only): compute 1 chunk, then simulate a kill by keeping the journal
    j = Journal(out)
    j.open(defn)
    from swimoc.atlas.evaluate import evaluate_chunk

    rec = evaluate_chunk({"definition": defn.to_dict(), "chunk": 0, "indices": list(defn.chunks()[0])})
    assert j.write(rec, defn.hash, "manual") and not j.write(rec, defn.hash, "again")  # never overwritten
    changed = load_definition(_write(tmp_path, TINY.format(num=5), "b.toml"))
    with pytest.raises(DefinitionMismatch, match="different sweep definition"):
        run_sweep(changed, out, RunOptions(workers=0, progress=False))
    s = run_sweep(defn, out, RunOptions(workers=0, progress=False))
    assert s.complete and s.chunks_before == 1
    # the complete netCDF (journal gone) also refuses another definition
    with pytest.raises(DefinitionMismatch, match="different sweep definition"):
        run_sweep(changed, out, RunOptions(workers=0, progress=False))
    # a second concurrent run is refused
    with Journal(out).locked():
        with pytest.raises(SweepLocked):
            run_sweep(defn, out, RunOptions(workers=0, progress=False))


def test_dask_cluster_gives_the_same_atlas(tmp_path):
    distributed = pytest.importorskip("distributed")
    defn = load_definition(_write(tmp_path, TINY.format(num=4)))
    local = run_sweep(defn, tmp_path / "local.nc", RunOptions(workers=2, progress=False))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        remote = run_sweep(defn, tmp_path / "dask.nc", RunOptions(scheduler=cluster.scheduler_address,
                                                                  progress=False))
    assert local.complete and remote.complete and remote.backend.startswith("dask")
    a, b = open_atlas(tmp_path / "local.nc"), open_atlas(tmp_path / "dask.nc")
    _assert_same(a, b)
    assert a.attrs["definition_hash"] == b.attrs["definition_hash"] == defn.hash


# ----------------------------------------------------------------------------- contents
def test_stored_atlas_contents_and_first_order(tmp_path):
    defn = load_definition(_write(tmp_path, TINY.format(num=8)))
    run_sweep(defn, tmp_path / "t.nc", RunOptions(workers=0, progress=False))
    ds = open_atlas(tmp_path / "t.nc")
    assert ds["dQ_x"].dims == ("eps", "amplitude")
    assert set(ds["status_orbit"].values.ravel()) == set(ds["status_first_order"].values.ravel()) == {1}
    # physics of the stored values: zero-mean sinusoids of a clamped tail neither rotate the swimmer nor move it
    # sideways (symmetry), and the angle drive's peak torque is linear in the amplitude
    assert np.max(np.abs(ds["dphi"].values)) < 1e-12 and np.max(np.abs(ds["dQ_y_fo"].values)) < 1e-15
    assert np.max(np.abs(ds["dQ_y"].values)) < 1e-10 * np.max(np.abs(ds["dQ_x"].values))
    tm = ds["torque_max"].sel(eps=0.4).values
    np.testing.assert_allclose(tm / ds["amplitude"].values, tm[0] / ds["amplitude"].values[0], rtol=1e-6)
    assert (ds["status"].values == 1).all()
    assert ds["status"].attrs["flag_meanings"].split()[:3] == ["pending", "ok", "invalid_input"]
    assert "0: pending" in ds["status"].attrs["legend"]
    assert json.loads(ds.attrs["definition_json"])["axes"][0]["name"] == "eps"
    assert "[axes]" in ds.attrs["definition_toml"]
    import casadi
    import xarray

    from swimoc import __version__
    from swimoc.provenance import provenance

    prov = provenance()
    assert ds.attrs["provenance_swimoc"] == __version__ and ds.attrs["provenance_casadi"] == casadi.__version__
    assert ds.attrs["provenance_git_commit"] == prov["git_commit"] and ds.attrs["provenance_xarray"] == \
        xarray.__version__
    # first order against an independent quadrature: the Stokes area integral C int_Omega e_phi (eq. Dq),
    # not the closed form eps C (2 pi)^2 A J1(A) that the atlas stores
    from swimoc.gaits import Sinusoid
    from swimoc.params import Params
    from swimoc.theory.external import dQ_first_order

    for eps in (0.2, 0.8):
        fo = [dQ_first_order(Params.paper(0.15, eps), Sinusoid(float(a)), method="area", n=4096)[0]
              for a in ds["amplitude"].values]
        np.testing.assert_allclose(ds["dQ_x_fo"].sel(eps=eps).values, fo, rtol=1e-6)
    # numerical close to first order at small eps, away from the switches
    r = ds["ratio_dQ_x"].sel(eps=0.2).values[:3]
    assert np.all(np.abs(r - 1) < 0.1), r


def test_failed_points_carry_their_status(tmp_path):
    text = """
[atlas]
name = "int"
swimmer = "internal"
[physics]
rho = 0.2
eps = 0.7
[gait]
family = "sinusoid"
[axes]
offset = [-1.2, 0.0]
amplitude = [0.2, 1.0]
[resolution]
nodes = 4
intervals = 64
"""
    defn = load_definition(_write(tmp_path, text))
    run_sweep(defn, tmp_path / "int.nc", RunOptions(workers=0, progress=False))
    ds = open_atlas(tmp_path / "int.nc")
    st = ds["status"].sel(offset=-1.2, amplitude=1.0).item()
    assert st == 2 and ds["status_orbit"].sel(offset=-1.2, amplitude=1.0).item() == 2
    assert "pi/2" in ds["message"].sel(offset=-1.2, amplitude=1.0).item()
    assert np.isnan(ds["dphi"].sel(offset=-1.2, amplitude=1.0).item())
    ok = ds["status"].values == 1
    assert ok.sum() == 3 and np.all(np.isfinite(ds["dphi"].values[ok]))
    # offset sinusoids rotate the internal swimmer, clockwise for offset < 0 ... as first order says
    assert np.sign(ds["dphi"].sel(offset=-1.2, amplitude=0.2).item()) == \
        np.sign(ds["dphi_fo"].sel(offset=-1.2, amplitude=0.2).item())
    assert ds.attrs["points_failed"] == 1 and ds.attrs["points_pending"] == 0
    assert "invalid_input" in (tmp_path / "int.log").read_text()


def test_fast_first_order_matches_theory():
    from swimoc.atlas.fast import WTable, external_sinusoid_fo, internal_sinusoid_dphi_fo
    from swimoc.gaits import Sinusoid
    from swimoc.params import Params
    from swimoc.theory.external import C, dQ_first_order
    from swimoc.theory.internal import InternalTheory

    p = Params.paper(0.15, 0.4)
    for a, o in ((1.0, 0.3), (5.0, -1.0)):
        np.testing.assert_allclose(external_sinusoid_fo(C(p), p.eps, a, o),
                                   dQ_first_order(p, Sinusoid(a, o, 0.4)), rtol=1e-10, atol=1e-15)
    th = InternalTheory(Params.paper(0.2, 0.7))
    table = WTable(th)
    for a, o in ((0.5, 0.3), (0.2, -0.9), (1.0, 0.5)):
        ref = th.dphi_first_order(Sinusoid(a, o))
        assert internal_sinusoid_dphi_fo(table, 0.7, a, o) == pytest.approx(ref, rel=1e-7)
    assert math.isnan(internal_sinusoid_dphi_fo(table, 0.7, 1.0, 0.8))


def test_vectorised_first_order_chunk_equals_point_by_point(monkeypatch):
    import swimoc.atlas.evaluate as ev

    d = parse_definition({"atlas": {"name": "fo", "swimmer": "external", "evaluators": ["first_order"]},
                          "physics": {"rho": 0.15}, "gait": {"family": "sinusoid", "offset": 0.3},
                          "axes": {"eps": [0.1, 0.2], "amplitude": {"start": 0.1, "stop": 10, "num": 50}}})
    task = {"definition": d.to_dict(), "chunk": 0, "indices": list(d.chunks()[-1])}  # spans both eps values
    fast = ev.evaluate_chunk(task)
    monkeypatch.setattr(ev, "_fast_first_order", lambda *a: None)
    slow = ev.evaluate_chunk(task)
    assert fast["status"] == slow["status"] and fast["indices"] == slow["indices"]
    for k in ("dQ_x_fo", "dQ_y_fo", "dphi_fo"):
        np.testing.assert_allclose(fast["values"][k], slow["values"][k], rtol=1e-13, atol=1e-300)


def test_optimal_definition_lines_along_the_warm_start_axis():
    d = parse_definition({"atlas": {"name": "g", "swimmer": "external", "drive": "torque", "evaluators": ["optimal"]},
                          "physics": {"rho": 0.15}, "ocp": {"objective": "thrust"},
                          "axes": {"tau_max": [1.0, 2.0, 5.0], "eps": [0.1, 0.4]}})
    assert d.ocp.warm_start_axis == "tau_max" and d.gait.family == "none"
    lines = d.chunks()
    assert len(lines) == 2
    for line in lines:
        assert [d.point(i)["tau_max"] for i in line] == [1.0, 2.0, 5.0]
        assert len({d.point(i)["eps"] for i in line}) == 1
    with pytest.raises(ValueError, match=r"\[gait\]: is not used by evaluator 'optimal' alone"):
        parse_definition({**d.to_dict(), "gait": {"family": "sinusoid", "amplitude": 1.0}})
    pytest.importorskip("swimoc.ocp.solve")
    from swimoc.atlas.optimal import check_available

    check_available(d)
    bad = parse_definition({**d.to_dict(), "ocp": {**d.to_dict()["ocp"], "objective": "turn"}})
    with pytest.raises(ValueError, match=r"\[ocp\].objective: 'turn' is not valid for the external swimmer"):
        check_available(bad)


def test_optimal_line_is_warm_started_from_the_neighbours_solution():
    """warm_start = "solution": each later point of a line gets its neighbour's optimum as start 'warm'."""
    pytest.importorskip("swimoc.ocp.solve")
    import swimoc.atlas.evaluate as ev

    d = parse_definition({"atlas": {"name": "w", "swimmer": "external", "drive": "torque", "evaluators": ["optimal"]},
                          "physics": {"rho": 0.15, "eps": 0.4},
                          "ocp": {"objective": "thrust", "intervals": 20, "start": "square2",
                                  "warm_start": "solution"},
                          "resolution": {"nodes": 6}, "axes": {"tau_max": [2.0, 2.5]}})
    (line,) = d.chunks()
    seen = []
    from swimoc.ocp import GaitOCP

    orig = GaitOCP.solve

    def spy(self, method=None, start="auto", verbose=False, refine=True, warm=None):
        seen.append(warm)
        return orig(self, method, start=start, verbose=verbose, refine=refine, warm=warm)

    mp = pytest.MonkeyPatch()
    mp.setattr(GaitOCP, "solve", spy)
    try:
        out = ev.evaluate_chunk({"definition": d.to_dict(), "chunk": 0, "indices": list(line)})
    finally:
        mp.undo()
    assert seen[0] is None and seen[1] is not None and seen[1].success
    assert seen[1].problem.tau_max == 2.0
    assert all(s == ev.STATUS_CODES["ok"] for s in out["status"]["optimal"])
    assert out["values"]["opt_objective"][1] > out["values"]["opt_objective"][0] > 0


def test_resolution_modes_name_and_family_defaults(tmp_path):
    base = TINY.format(num=2).replace("[resolution]\nnodes = 6\n", "[resolution]\n")
    ext = load_definition(_write(tmp_path, base))
    assert (ext.resolution.nodes, ext.resolution.intervals) == (10, 64)
    inner = base.replace('swimmer = "external"', 'swimmer = "internal"').replace("rho = 0.15", "rho = 0.2")
    d = load_definition(_write(tmp_path, inner))
    assert (d.resolution.nodes, d.resolution.intervals) == (8, 32)  # the internal family's defaults
    new = load_definition(_write(tmp_path, base.replace("[resolution]\n", "[resolution]\nmodes = 6\n")))
    old = load_definition(_write(tmp_path, TINY.format(num=2)))
    assert new.resolution.nodes == 6 and new.hash == old.hash  # same canonical form under either name
    with pytest.raises(ValueError, match=r"\[resolution\]\.modes"):
        load_definition(_write(tmp_path, TINY.format(num=2).replace("nodes = 6", "nodes = 6\nmodes = 6")))
