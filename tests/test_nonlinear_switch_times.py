"""Switch-aligned meshes for stored optima on the nonlinear tail (results/nonlinear/linear_optima).

The optima are piecewise-constant torques or piecewise-linear servo angles: collocating them on a uniform
mesh smears every switch or kink over an interval and loses the scheme's order.  Checked: the switch times
are found (steps; kinks where the slope changes, collinear knots dropped); on a mesh holding them the
nonlinear orbit of a kinked joint angle converges at a fraction of the uniform mesh's intervals.
"""

from __future__ import annotations

import numpy as np
import pytest

from swimoc import Params
from swimoc.gaits import PeriodicSpline, PiecewiseConstant
from swimoc.physics.nonlinear.orbit import nonlinear_orbit
from swimoc.physics.nonlinear.switching import switch_times, switched_mesh
from swimoc.registry import make_model


def test_switch_times_of_steps_and_kinks():
    e = np.array([0.0, 0.25, 0.7, 1.0])
    assert np.array_equal(switch_times(PiecewiseConstant(e, np.array([1.0, -1.0, 0.5]))), e)
    # knots at 0, 0.2, 0.3, 0.6 (period closed by the gait): slopes 1, 1, -4/3, 1/4 -> kinks at 0.3 and 0.6
    g = PeriodicSpline(np.array([0.0, 0.2, 0.3, 0.6]), np.array([0.0, 0.2, 0.3, -0.1]), degree=1)
    assert switch_times(g) == pytest.approx([0.0, 0.3, 0.6, 1.0], abs=1e-15)
    with pytest.raises(ValueError, match="gait"):
        switch_times(PeriodicSpline(np.linspace(0, 1, 8, endpoint=False), np.sin(np.linspace(0, 6, 8))))


def test_kink_aligned_mesh_converges_where_the_uniform_one_does_not():
    p = Params.paper(0.2, 0.7)
    model = make_model("internal", p, "angle", 4, model="nonlinear")
    # an offset triangle wave (it turns the swimmer) whose kinks (0.37, and the seam) are on no uniform grid
    gait = PeriodicSpline(np.array([0.0, 0.37]), np.array([-1.0, 0.2]), degree=1)
    e = switch_times(gait)

    def err(orb, ref):
        d = max(float(np.max(np.abs(np.asarray(orb.dQ) - ref.dQ))), abs(orb.dphi - ref.dphi))
        return d / max(float(np.max(np.abs(ref.dQ))), abs(ref.dphi))

    ref = nonlinear_orbit(model, gait, mesh=switched_mesh(e, 64), estimate_error=False)
    finer = nonlinear_orbit(model, gait, mesh=switched_mesh(e, 32), estimate_error=False)
    aligned = nonlinear_orbit(model, gait, mesh=switched_mesh(e, 8), estimate_error=False)
    uniform = nonlinear_orbit(model, gait, intervals=16, estimate_error=False)
    assert ref.success and finer.success and aligned.success and uniform.success
    assert err(finer, ref) < 1e-6  # the reference itself is converged
    # the same 16 intervals, aligned or not
    assert err(aligned, ref) < 1e-4 and err(uniform, ref) > 10 * err(aligned, ref)
