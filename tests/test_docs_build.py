"""The documentation builds with warnings as errors (the README's command; CI runs it too)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytest.importorskip("sphinx", reason="documentation extra not installed (pip install '.[docs]'); CI builds it")
pytest.importorskip("numpydoc")
pytest.importorskip("myst_nb")


@pytest.mark.slow
def test_docs_build_without_warnings(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    out = tmp_path / "html"
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-E", "-W", "--keep-going", "-q", "-b", "html",
                           "-d", str(tmp_path / "doctrees"), str(ROOT / "docs"), str(out)],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    for page in ("index", "tutorial", "units", "theory", "resolution", "cli", "gallery/index",
                 "gallery/dimensional_examples", "gallery/atlases", "generated/swimoc.units"):
        assert (out / f"{page}.html").exists(), page
    cli = (out / "cli.html").read_text()
    assert "swimoc simulate" in cli and "--swimmer" in cli
    units = (out / "units.html").read_text()
    assert "f where eps = 1" in units  # the worked-example table from results/dimensional/table.md
