"""The gait OCP on the geometrically nonlinear tail (issue #12, items 5-6): threading of ``model``."""

from __future__ import annotations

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


def test_nonlinear_thrust_ocp_converges_resimulates_and_beats_the_best_sinusoid():
    """A small physical thrust OCP on the nonlinear tail (3 modes, 2 stroke families, 4 intervals per phase):
    IPOPT converges, the optimum re-simulated independently (7 modes, switch-aligned collocation) agrees
    within RESIM_TOL and is stable, and it beats the best sinusoid of the same model and torque bound."""
    from swimoc.ocp.options import PhaseCollocation
    from swimoc.ocp.search import RESIM_TOL

    pr = GaitOCP("external", Params.paper(0.15, 0.4), "thrust", tau_max=2.0, nodes=3, model="nonlinear")
    res = pr.solve(PhaseCollocation(strokes=2, per_phase=4, keep=1, screen_modes=3, transitions=False))
    assert res.success, (res.return_status, res.message)
    d = res.to_dict()
    assert d["problem"]["model"] == "nonlinear" and "nonlinear" in d["problem_solved"]
    rs = d["resimulated"]
    assert rs["ok"] and rs["objective_error"] < RESIM_TOL and rs["modes"] == 7 and rs["stable"]
    assert "switch-aligned" in rs["method"]
    assert res.baseline.orbit.model["model"] == "nonlinear"  # the sinusoid is evaluated on the same model
    assert res.objective_value > 1.5 * res.baseline.objective > 0
