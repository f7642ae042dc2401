"""Provenance records swimoc's own commit, never the working directory's repository (issue #10, item 4)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import swimoc
from swimoc.provenance import UNKNOWN, provenance, source_tree_commit

ROOT = Path(swimoc.__file__).resolve().parents[1]


def _git(*args, cwd):
    env = {k: v for k, v in os.environ.items() if not k.startswith("GIT_")}
    env.update(GIT_AUTHOR_NAME="t", GIT_AUTHOR_EMAIL="t@t", GIT_COMMITTER_NAME="t", GIT_COMMITTER_EMAIL="t@t")
    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True, env=env).stdout.strip()


def _checkout_head():
    if shutil.which("git") is None:
        pytest.skip("git not available")
    try:
        top = Path(_git("rev-parse", "--show-toplevel", cwd=ROOT)).resolve()
    except subprocess.CalledProcessError:
        pytest.skip("swimoc is not running from a git checkout")
    if top != ROOT:
        pytest.skip("swimoc is not running from its own checkout")
    return _git("rev-parse", "HEAD", cwd=ROOT)


@pytest.fixture
def unrelated_repo(tmp_path):
    if shutil.which("git") is None:
        pytest.skip("git not available")
    repo = tmp_path / "other"
    repo.mkdir()
    _git("init", "-q", ".", cwd=repo)
    (repo / "f.txt").write_text("x\n")
    _git("add", "f.txt", cwd=repo)
    _git("commit", "-q", "-m", "unrelated", cwd=repo)
    return repo, _git("rev-parse", "HEAD", cwd=repo)


def _provenance_in(cwd: Path, pythonpath: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("GIT_")}
    env["PYTHONPATH"] = str(pythonpath)
    code = "import json; from swimoc.provenance import provenance; print(json.dumps(provenance()))"
    r = subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_block_has_explicit_commit_and_dirty_flag():
    p = provenance()
    for k in ("swimoc", "git_commit", "git_dirty", "commit_source", "python", "numpy", "casadi", "date"):
        assert k in p
    assert p["git_commit"] == UNKNOWN or len(p["git_commit"]) == 40
    assert p["git_dirty"] in (True, False, UNKNOWN)


def test_source_tree_commit_from_an_unrelated_repository(unrelated_repo):
    head = _checkout_head()
    repo, other_head = unrelated_repo
    p = _provenance_in(repo, ROOT)
    assert p["git_commit"] == head != other_head
    assert p["commit_source"] == "source tree" and isinstance(p["git_dirty"], bool)


def test_installed_copy_inside_an_unrelated_repository(unrelated_repo):
    """A copy of the package inside another repository (a venv in a project): not that repository's HEAD."""
    repo, other_head = unrelated_repo
    site = repo / "site"
    shutil.copytree(ROOT / "swimoc", site / "swimoc", ignore=shutil.ignore_patterns("__pycache__", "_version.py"))
    assert source_tree_commit(site / "swimoc") is None
    p = _provenance_in(repo, site)
    assert p["git_commit"] == UNKNOWN and p["git_dirty"] == UNKNOWN and p["commit_source"] == UNKNOWN
    (site / "swimoc" / "_version.py").write_text("GIT_COMMIT = '" + "a" * 40 + "'\nGIT_DIRTY = False\n")
    p = _provenance_in(repo, site)
    assert p["git_commit"] == "a" * 40 != other_head
    assert p["git_dirty"] is False and p["commit_source"] == "recorded at build"


def test_build_hook_records_the_checkout_commit(tmp_path):
    """``setup.py``'s build_py writes swimoc/_version.py (commit + dirty flag) into the build dir only."""
    head = _checkout_head()
    r = subprocess.run([sys.executable, "setup.py", "-q", "build_py", "--build-lib", str(tmp_path / "lib")],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    ns: dict = {}
    exec((tmp_path / "lib" / "swimoc" / "_version.py").read_text(), ns)
    assert ns["GIT_COMMIT"] == head and isinstance(ns["GIT_DIRTY"], bool)
    assert not (ROOT / "swimoc" / "_version.py").exists()


def test_every_json_writer_carries_the_block(tmp_path):
    import numpy as np

    from swimoc.io import load_arrays, read_json, save_arrays, write_json

    write_json(tmp_path / "a.json", {"x": 1})
    assert read_json(tmp_path / "a.json")["provenance"]["git_commit"] == provenance()["git_commit"]
    save_arrays(tmp_path / "b.npz", {"y": np.arange(3)}, {"k": 2})
    _, meta = load_arrays(tmp_path / "b.npz")
    assert meta["provenance"]["git_commit"] == provenance()["git_commit"] and meta["k"] == 2


def test_netcdf_attributes_carry_the_same_block(tmp_path):
    import tomllib

    from swimoc.atlas.definition import parse_definition
    from swimoc.atlas.runner import RunOptions, run_sweep
    from swimoc.atlas.store import open_atlas

    defn = parse_definition(tomllib.loads('[atlas]\nname = "prov"\nswimmer = "external"\nevaluators = '
                                          '["first_order"]\n[physics]\nrho = 0.15\neps = 0.4\n[gait]\nfamily = '
                                          '"sinusoid"\n[axes]\namplitude = [0.5, 1.0]\n'))
    run_sweep(defn, tmp_path / "prov.nc", RunOptions(workers=0, progress=False))
    attrs = open_atlas(tmp_path / "prov.nc").attrs
    p = provenance()
    for k in ("git_commit", "git_dirty", "commit_source", "swimoc"):
        assert attrs[f"provenance_{k}"] == str(p[k]), k
