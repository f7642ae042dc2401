"""Shared fixtures: the paper's parameter sets, their torque bounds, a tiny atlas definition.

Values are the paper's (Cicconofri & DeSimone: external swimmer rho = 0.15,
eps = 0.4, Figs. 2-4; internal rho = 0.2, eps = 0.7, Figs. 5-6).  The torque
bounds are the peak torques of the reference sinusoids
(:func:`swimoc.registry.reference_torque`), computed once per session.
"""

from __future__ import annotations

import pytest

from swimoc.params import Params

#: A first-order-only atlas of 2 x 3 points (milliseconds to run).
TINY_TOML = """\
[atlas]
name = "tiny"
swimmer = "external"
evaluators = ["first_order"]

[physics]
rho = 0.15
eps = 0.4

[gait]
family = "sinusoid"

[axes]
offset = [0.0, 0.5]
amplitude = { start = 0.5, stop = 1.5, num = 3 }
"""


@pytest.fixture(scope="session")
def external_params() -> Params:
    """The external swimmer's parameters of the paper: rho = 0.15, eps = 0.4."""
    return Params.paper(0.15, 0.4)


@pytest.fixture(scope="session")
def internal_params() -> Params:
    """The internal swimmer's parameters of the paper: rho = 0.2, eps = 0.7."""
    return Params.paper(0.2, 0.7)


@pytest.fixture(scope="session")
def tau_bounds(external_params, internal_params) -> dict[str, float]:
    """Default torque bounds (peak |tau~| of the reference sinusoids) by swimmer name."""
    from swimoc.registry import reference_torque

    return {"external": reference_torque("external", external_params),
            "internal": reference_torque("internal", internal_params)}


@pytest.fixture
def tiny_toml(tmp_path):
    """Path of a tiny first-order-only atlas definition (external swimmer, 2 x 3 sinusoids)."""
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_TOML)
    return path
