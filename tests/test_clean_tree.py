"""The README's commands leave ``git status`` clean (issue #10, item 6)."""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _git(*args) -> subprocess.CompletedProcess:
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)


@pytest.fixture(scope="module")
def checkout():
    if shutil.which("git") is None or _git("rev-parse", "--show-toplevel").returncode != 0:
        pytest.skip("not a git checkout")
    if Path(_git("rev-parse", "--show-toplevel").stdout.strip()).resolve() != ROOT:
        pytest.skip("tests are not in their own checkout")


def _demo():
    spec = importlib.util.spec_from_file_location("swimoc_demo_script", ROOT / "problems" / "demo.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def test_demo_writes_only_where_git_ignores(checkout, tmp_path):
    demo = _demo()
    default = Path(demo.DemoOptions().out).resolve()
    rel = default.relative_to(ROOT)
    # what the demo writes, by running it (small) into a temporary directory
    demo.main(["--out", str(tmp_path), "--nodes", "4", "--n-time", "32", "--cycles", "2"])
    written = sorted(p.name for p in tmp_path.iterdir())
    assert {"summary.json", "demo.npz", "motility_map.png", "trajectories.png"} <= set(written)
    for name in written:
        assert _git("check-ignore", "-q", str(rel / name)).returncode == 0, f"{rel / name} is not git-ignored"
    assert _git("ls-files", str(rel)).stdout.strip() == "", f"{rel} holds tracked files the demo would rewrite"


def test_install_products_are_ignored(checkout):
    for path in ("build/lib/swimoc/__init__.py", "swimoc.egg-info/PKG-INFO", "swimoc/_version.py",
                 ".pytest_cache/README.md", "tests/__pycache__/x.pyc"):
        assert _git("check-ignore", "-q", path).returncode == 0, path
