"""The swimmer registry: lookups, one-line errors naming the choices, models, reference torques."""

import math
import warnings

import numpy as np
import pytest

from swimoc import ExternalSwimmer, InternalSwimmer, Params, Sinusoid, periodic_orbit, registry
from swimoc.registry import (Registry, SwimmerFamily, make_model, model_names, reference_torque, register_model,
                             swimmer, swimmer_names)


def test_families_of_the_paper():
    assert swimmer_names()[:2] == ("external", "internal")
    ext, inn = swimmer("external"), swimmer("internal")
    assert (ext.angle, inn.angle) == ("phi", "alpha")
    assert ext.drives == inn.drives == ("angle", "torque")
    assert ext.models["linear"] is ExternalSwimmer and inn.models["linear"] is InternalSwimmer
    assert (ext.default_modes, inn.default_modes) == (10, 8)
    assert (ext.default_objective, inn.default_objective) == ("thrust", "turn")
    assert "turn" not in ext.objectives and "lateral" not in inn.objectives
    assert inn.angle_limit == pytest.approx(math.pi / 2) and ext.angle_limit is None
    assert set(ext.ocp_starts) == set(ext.objectives) and set(inn.ocp_starts) == set(inn.objectives)
    assert ext.baseline_for("lateral") == "velocity_modulated" and ext.baseline_for("thrust") == "sinusoid"


@pytest.mark.parametrize("call, word", [
    (lambda: swimmer("fish"), "swimmer"),
    (lambda: make_model("external", Params.paper(0.15, 0.4), model="cubic"), "external model"),
    (lambda: make_model("internal", Params.paper(0.2, 0.7), drive="speed"), "drive"),
    (lambda: swimmer("external").check_objective("turn"), "objective"),
    (lambda: registry.objectives["nonsense"], "objective"),
])
def test_unknown_names_give_one_line_errors_naming_the_choices(call, word):
    with pytest.raises(ValueError) as exc:
        call()
    msg = str(exc.value)
    assert "\n" not in msg and word in msg
    assert "choose one of" in msg or "must be one of" in msg


def test_make_model_uses_the_family_defaults_and_modes():
    p = Params.paper(0.2, 0.7)
    m = make_model("internal", p, drive="torque")
    assert isinstance(m, InternalSwimmer) and m.drive == "torque" and m.modes == 8
    assert make_model("external", p, modes=5).modes == 5
    assert ExternalSwimmer(p).modes == 10 and InternalSwimmer(p).modes == 8


def test_nodes_is_a_deprecated_alias_of_modes():
    p = Params.paper(0.15, 0.4)
    with pytest.warns(DeprecationWarning, match="modes"):
        m = ExternalSwimmer(p, nodes=6)
    assert m.modes == m.nodes == 6
    with pytest.raises(ValueError, match="modes"), warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        ExternalSwimmer(p, modes=5, nodes=6)


def test_register_model_adds_a_model_to_a_family():
    class Tagged(ExternalSwimmer):
        pass

    register_model("external", "_test_tagged", Tagged)
    try:
        assert "_test_tagged" in model_names("external")
        m = make_model("external", Params.paper(0.15, 0.4), modes=4, model="_test_tagged")
        assert type(m) is Tagged and m.modes == 4
        with pytest.raises(ValueError, match="already registered"):
            register_model("external", "_test_tagged", Tagged)
    finally:
        swimmer("external").models._entries.pop("_test_tagged")


def test_a_new_family_is_one_registration():
    fam = SwimmerFamily(name="_test_twin", angle="phi", drives=("angle",), models={"linear": ExternalSwimmer},
                        default_modes=4, default_intervals=16, reference_gait=Sinusoid(0.5),
                        first_order="swimoc.theory.adapters:ExternalFirstOrder", baseline="sinusoid",
                        ocp_starts={}, objectives=("thrust",))
    registry.register_swimmer(fam)
    try:
        assert "_test_twin" in swimmer_names()
        with pytest.raises(ValueError, match="drive must be one of angle"):
            make_model("_test_twin", Params.paper(0.15, 0.4), drive="torque")
        # the lazily imported adapter answers like the module it wraps
        p = Params.paper(0.15, 0.4)
        from swimoc.theory.external import dQ_first_order

        np.testing.assert_allclose(fam.theory(p).dQ(Sinusoid(1.0)), dQ_first_order(p, Sinusoid(1.0)), rtol=0, atol=0)
    finally:
        registry.swimmers._entries.pop("_test_twin")


def test_generic_registry():
    r = Registry("widget")
    r.register("a", 1)
    r.register("lazy", "math:pi")
    assert r["a"] == 1 and r["lazy"] == pytest.approx(3.14159265358979) and r.names() == ("a", "lazy")
    with pytest.raises(ValueError, match=r"unknown widget 'b'; choose one of: a, lazy"):
        r["b"]


def test_reference_torque_is_the_peak_torque_of_the_reference_sinusoid():
    # independent of the registry's own path: build the orbit by hand, with 10 modes as before the move
    p = Params.paper(0.15, 0.4)
    direct = periodic_orbit(ExternalSwimmer(p, "angle", 10), Sinusoid(1.0)).torque_max
    assert reference_torque("external", p) == pytest.approx(direct, rel=1e-12)
    from swimoc.ocp.cli import reference_torque as old_home

    assert old_home is reference_torque


def test_external_reference_torque_matches_leading_order_closed_form():
    # at small eps the external torque is tau~ = T0 phidot (+ O(eps)); phi = sin(2 pi t) peaks at 2 pi T0
    from swimoc.theory.external import T0

    p = Params.paper(0.15, 0.01)
    assert reference_torque("external", p) == pytest.approx(2 * math.pi * T0(p), rel=2e-2)


def test_registry_imports_no_model_at_module_level():
    # swimoc.physics.base reads the registry, so the registry must not import the models back at import time
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(registry))
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    names = [a.name for n in top for a in n.names] + [n.module or "" for n in top if isinstance(n, ast.ImportFrom)]
    assert not [n for n in names if n.startswith("swimoc") or n == "casadi"]


def test_first_order_adapters_share_one_interface(internal_params, external_params):
    from swimoc.theory.internal import InternalTheory

    g = Sinusoid(0.8, 0.3)
    pred = swimmer("internal").theory(internal_params).predict(g)
    th = InternalTheory(internal_params)
    # the adapter's line integrals against the Stokes area formulas (an independent quadrature)
    assert pred.dphi == pytest.approx(th.dphi_first_order(g, method="area", samples=8192), rel=1e-6)
    np.testing.assert_allclose(pred.dQ, th.dQ_first_order(g, method="area", samples=8192), rtol=1e-6)
    ext = swimmer("external").theory(external_params).predict(Sinusoid(1.0))
    assert ext.dphi == 0.0 and ext.drive == "angle" and set(ext.to_dict()) >= {"dQ", "dphi", "note"}
    # closed form eps C (2 pi)^2 A J1(A) for phi = A sin(2 pi t) (eq. Horiz), head-first (-e1)
    from scipy.special import j1

    from swimoc.theory.external import C

    assert ext.dQ[0] == pytest.approx(external_params.eps * C(external_params) * (2 * math.pi) ** 2 * j1(1.0),
                                      rel=1e-9)
    with pytest.raises(ValueError, match="drive"):
        swimmer("internal").theory(internal_params).dQ(g, drive="speed")
