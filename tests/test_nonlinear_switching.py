"""Switch-aligned collocation of piecewise-constant torques on the nonlinear tail (the OCP's re-simulation).

The reference is independent: the same DAE with its algebraic unknowns
eliminated numerically (a dense solve per right-hand side), integrated by
SciPy's stiff BDF across the switches (restarted at every switch) over
several periods until the cycle repeats.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from swimoc.params import Params
from swimoc.physics.nonlinear.external import NonlinearExternalSwimmer
from swimoc.physics.nonlinear.switching import piecewise_torque_orbit, switched_mesh

EDGES = np.array([0.0, 0.3, 0.55, 1.0])


def _values():
    a, b = 2.0, -1.2
    c = -(a * 0.3 + b * 0.25) / 0.45
    return np.array([a, b, c])


def _integrated_cycle(model, values, periods: int = 4):
    dae = model.dae
    x, z, u = dae.x, dae.z, dae.u
    Jz = ca.Function("Jz", [x, u], [ca.jacobian(dae.alg, z), ca.substitute(dae.alg, z, ca.DM.zeros(dae.nz))])
    ode = ca.Function("ode", [x, z, u], [dae.ode])

    ip = dae.x_names.index("phi")

    def rhs(_t, xx, tau):  # the DAE's states, then int phi dt (the frame: cycle mean of phi = 0)
        A, b = Jz(xx[:-1], tau)
        zz = np.linalg.solve(np.array(A), -np.array(b).ravel())
        return np.append(np.array(ode(xx[:-1], zz, tau)).ravel(), xx[ip])

    xx = np.zeros(dae.nx + 1)
    iq = [dae.x_names.index("Qx"), dae.x_names.index("Qy")]
    for _ in range(periods):
        start = xx.copy()
        for k, tau in enumerate(values):
            sol = solve_ivp(rhs, (EDGES[k], EDGES[k + 1]), xx, method="BDF", rtol=1e-11, atol=1e-13,
                            args=(float(tau),))
            assert sol.success, sol.message
            xx = sol.y[:, -1]
    dq = xx[iq] - start[iq]
    rot = -(xx[-1] - start[-1])
    c, s = np.cos(rot), np.sin(rot)
    return np.array([c * dq[0] - s * dq[1], s * dq[0] + c * dq[1]]), xx[ip] - start[ip]


def test_switched_mesh_holds_every_switch_and_is_graded():
    m = switched_mesh(EDGES, 8)
    assert m.size == 3 * 8 + 1 and m[0] == 0.0 and m[-1] == 1.0
    for e in EDGES:
        assert np.min(np.abs(m - e)) == 0.0
    assert np.all(np.isin(EDGES, m[::2]))  # the coarse mesh keeps them too
    h = np.diff(m)[:8]
    assert h[0] == pytest.approx(0.016 / 8) and np.all(np.diff(h) > 0)


def test_piecewise_torque_orbit_converges_to_stiff_integration_across_the_switches():
    """No smeared switch: the error against the BDF reference falls at least like h^2 per doubling of the
    intervals per piece (measured: 6e-5, 5e-6, 9e-7 relative at 8, 16, 32; a jump collocated inside an
    interval would give h^1) and is below 2e-6 relative at 32."""
    model = NonlinearExternalSwimmer(Params.paper(0.15, 0.4), "torque", modes=3)
    v = _values()
    ref_dq, ref_dphi = _integrated_cycle(model, v)
    scale = float(np.max(np.abs(ref_dq)))
    assert abs(ref_dq[1]) > 1e-3 * scale  # the asymmetric gait moves sideways: both components are checked
    # a zero-mean torque without time symmetry turns the nonlinear swimmer (the linear one would not turn)
    assert abs(ref_dphi) > 1e-3
    errs = []
    for per in (8, 16, 32):
        orbit = piecewise_torque_orbit(model, EDGES, v, per_piece=per, estimate_error=per == 32)
        errs.append(float(np.max(np.abs(orbit.dQ - ref_dq))) / scale)
        assert abs(orbit.dphi - ref_dphi) < 1e-5 * abs(ref_dphi)
    assert errs[0] / errs[1] > 4 and errs[1] / errs[2] > 4, errs
    assert errs[2] < 2e-6, errs
    assert orbit.stable and orbit.floquet_multipliers is not None
    assert orbit.convergence["work"] > 0  # the drive is the only source of energy
    assert orbit.error_estimate is not None and orbit.error_estimate > errs[2]  # conservative (modes dominate)
