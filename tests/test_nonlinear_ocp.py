"""The gait OCP on the geometrically nonlinear tail (issue #12, items 5-6): threading of ``model``."""

from __future__ import annotations

import numpy as np
import pytest

from swimoc.ocp import GaitOCP
from swimoc.params import Params


def test_model_field_threads_to_the_registry_model():
    p = Params.paper(0.15, 0.4)
    lin = GaitOCP("external", p)
    nl = GaitOCP("external", p, model="nonlinear")
    assert lin.model == "linear" and lin.linear_core
    assert type(lin.make_model("torque", 3)).__name__ == "ExternalSwimmer"
    m = nl.make_model("torque", 3)
    assert type(m).__name__ == "NonlinearExternalSwimmer" and m.modes == 3 and m.drive == "torque"
    assert not nl.linear_core
    assert nl.to_dict()["model"] == "nonlinear" and lin.to_dict()["model"] == "linear"
    mi = GaitOCP("internal", Params.paper(0.2, 0.7), objective="turn", model="nonlinear").make_model("angle", 3)
    assert type(mi).__name__ == "NonlinearInternalSwimmer" and mi.drive == "angle"


def test_unknown_model_is_a_one_line_error_naming_it():
    with pytest.raises(ValueError, match="model"):
        GaitOCP("external", Params.paper(0.15, 0.4), model="elastica")


def test_cli_optimize_has_a_model_option():
    from swimoc.cli import build_parser

    args = build_parser().parse_args(["optimize", "external", "--model", "nonlinear"])
    assert args.model == "nonlinear"
    from swimoc.products.ocp_cli import _build

    problem, _ = _build(args)
    assert problem.model == "nonlinear"


def _thrust(eps: float, model: str):
    from swimoc.ocp.options import PhaseCollocation

    method = PhaseCollocation(strokes=1, per_phase=8, screen_per_phase=4, keep=1, screen_modes=3, transitions=False)
    return GaitOCP("external", Params.paper(0.15, eps), "thrust", tau_max=2.0, nodes=3, model=model).solve(method)


def test_nonlinear_thrust_ocp_converges_beats_the_sinusoid_and_tends_to_the_linear_optimum():
    """The physical thrust OCP on the nonlinear tail (3 modes, one stroke family, 8 graded intervals per phase)
    at eps = 0.1 and 0.2: IPOPT converges, the optimum re-simulated independently (7 modes, switch-aligned
    collocation) agrees within RESIM_TOL and is stable, it beats the best sinusoid of the same model, and it
    tends to the linear OCP's optimum as eps -> 0.

    Rate: the optimal values differ by O(eps^2) absolute (relative O(eps); measured exponent 1.9 from eps =
    0.1 to 0.2, relative differences 1.4e-3 and 2.6e-3).  The dQ of a time-reversal-symmetric gait differs
    only at O(eps^3) (results/nonlinear/convergence.md); a torque-driven bang-bang gait is not symmetric
    (the tail relaxes *after* each switch), so the O(eps^2) difference of the dropped quadratic terms
    remains, as for the asymmetric gaits of issue #12.
    """
    from swimoc.ocp.search import RESIM_TOL

    diff = {}
    for eps in (0.1, 0.2):
        nl, lin = _thrust(eps, "nonlinear"), _thrust(eps, "linear")
        assert nl.success, (nl.return_status, nl.message)
        assert lin.success, (lin.return_status, lin.message)
        d = nl.to_dict()
        assert d["problem"]["model"] == "nonlinear" and "nonlinear" in d["problem_solved"]
        rs = d["resimulated"]
        assert rs["ok"] and rs["objective_error"] < RESIM_TOL and rs["modes"] == 7 and rs["stable"]
        assert "switch-aligned" in rs["method"]
        assert nl.baseline.orbit.model["model"] == "nonlinear"  # the sinusoid is evaluated on the same model
        assert nl.objective_value > 1.3 * nl.baseline.objective > 0
        diff[eps] = abs(nl.objective_value - lin.objective_value)
        assert diff[eps] < 5e-3 * lin.objective_value
    rate = np.log(diff[0.2] / diff[0.1]) / np.log(2.0)
    assert 1.5 < rate < 2.5, (diff, rate)
