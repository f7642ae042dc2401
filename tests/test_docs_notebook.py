"""The tutorial notebook (docs/tutorial.ipynb) runs from top to bottom and says what the code computes."""

import os
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "docs" / "tutorial.ipynb"


def _text(cell) -> str:
    return "".join(o.get("text", "") for o in cell.get("outputs", []) if o.get("output_type") == "stream")


@pytest.mark.slow
def test_tutorial_executes(tmp_path, monkeypatch):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")  # figures as outputs
    NotebookClient(nb, timeout=240, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(o.get("output_type") != "error" for c in code for o in c.get("outputs", []))
    out = "\n".join(_text(c) for c in code)
    # the swimmer in physical units: the Machin number of a 20 um Permalloy tail at 10 Hz in water
    eps = float(re.search(r"Machin number eps = ([0-9.]+)", out).group(1))
    assert eps == pytest.approx(0.2163, abs=1e-4)
    # bad units are refused with the key's name
    assert "[swimmer].viscosity: '1 mm' has dimension [length]" in out
    # speed = |dQ| L f: the block's value and the hand computation printed beside it agree
    block_speed = float(re.search(r"speed = ([0-9.]+) um/s", out).group(1))
    hand_speed = float(re.search(r"\n([0-9.]+) um/s", out).group(1))
    assert block_speed == pytest.approx(hand_speed, rel=1e-3)
    # the optimal gait beats the sinusoid at the same peak torque, and its re-simulation agrees
    ratio = float(re.search(r"ratio vs the best sinusoid ([0-9.]+)", out).group(1))
    assert ratio > 1.2
    m = re.search(r"re-simulated objective ([0-9.]+) vs optimised ([0-9.]+)", out)
    assert float(m.group(1)) == pytest.approx(float(m.group(2)), rel=0.02)
    # figures were drawn
    assert sum(1 for c in code for o in c.get("outputs", []) if "image/png" in o.get("data", {})) >= 4


def test_stored_notebook_has_outputs():
    """The documentation renders the stored outputs (nb_execution_mode = 'off'): they must be there, error-free."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.get("outputs") for c in code)
    assert all(o.get("output_type") != "error" for c in code for o in c["outputs"])
