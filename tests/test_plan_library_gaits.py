"""The planning products' OCP gait library: the pinned gait files load and give the stored controls."""

import json
from pathlib import Path

import numpy as np
import pytest

from swimoc.params import Params
from swimoc.planning.library import ocp_library, zero_start_gait

ROOT = Path(__file__).resolve().parents[1]
GAITS = ROOT / "results" / "planning" / "library_gaits"


def test_pinned_library_gaits_reproduce_the_stored_union_controls():
    lib = ocp_library(Params.paper(0.2, 0.7), GAITS / "internal_thrust_rate_limited.npz",
                      GAITS / "internal_turn_rate_limited.npz")
    stored = json.loads((ROOT / "results" / "planning" / "reachability" / "policy_union.json").read_text())
    ctl = {c["name"]: c for c in stored["controls"]}
    for name, dq, dphi in zip(lib.names, lib.dQ, lib.dphi):
        c = ctl[f"ocp_{name}"]
        assert np.allclose(dq, c["dQ"], rtol=1e-6, atol=1e-12)
        assert dphi == pytest.approx(c["dphi"], rel=1e-6, abs=1e-12)


def test_a_gait_that_never_crosses_zero_is_refused():
    t = np.linspace(0.0, 1.0, 16, endpoint=False)
    with pytest.raises(ValueError, match="never cross alpha = 0"):
        zero_start_gait(t, -0.7 + 0.5 * np.sin(2 * np.pi * t))
