"""The dynamics seen by the phase transcription: the swimmer DAE augmented by quadratures.

Two formulations of the same physical problem (``|tau~| <= tau_bound``):

``'torque'``
    the control is the torque ``tau~`` itself (open loop), piecewise constant;
    the swimmer's torque-drive DAE.
``'angle'`` (internal swimmer)
    the control is the joint angle *rate* ``w = alphadot``, piecewise constant,
    ``alpha`` a state (``alpha' = w``); the swimmer's angle-drive DAE computes
    the joint torque, which is bounded at every stage and at the left end of
    every interval.  A servo on ``alpha(t)`` realises the optimum.

Integrated quantities are quadrature *states* (one local equation per stage),
never one long sum over the cycle: ``I_<angle>`` (the cycle mean of the anchored
angle), ``E`` (the actuation work ``int tau~ * rate dt``).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

__all__ = ["Formulation", "FORMULATIONS"]

FORMULATIONS = ("torque", "angle")


@dataclass(frozen=True, eq=False)
class Formulation:
    """Augmented dynamics ``xa' = f(xa, z, c)``, ``0 = g(xa, z, c)`` in physical units.

    Attributes
    ----------
    names : tuple of str
        Augmented state names (DAE states, then ``alpha`` for the angle
        formulation, then the quadratures).
    z_names : tuple of str
    periodic : tuple of bool
        Which augmented states are periodic (quadratures are not).
    ode, alg, torque, rate : casadi.Function
        ``(xa, z, c) ->`` right-hand side, algebraic residual, joint/external
        torque ``tau~``, and the actuated angle's rate.
    model : the swimmer model (torque or angle drive)
    control : str
        ``'tau'`` or ``'alphadot'``.
    """

    names: tuple[str, ...]
    z_names: tuple[str, ...]
    periodic: tuple[bool, ...]
    ode: ca.Function
    alg: ca.Function
    torque: ca.Function
    rate: ca.Function
    model: object
    control: str
    kind: str

    @property
    def na(self) -> int:
        """Number of augmented states."""
        return len(self.names)

    @property
    def nz(self) -> int:
        """Number of algebraic unknowns."""
        return len(self.z_names)

    def index(self, name: str) -> int:
        """Index of an augmented state."""
        return self.names.index(name)

    @classmethod
    def build(cls, problem, kind: str = "torque", modes: int | None = None) -> "Formulation":
        """The formulation ``kind`` of ``problem`` with ``modes`` tail modes."""
        if kind not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {FORMULATIONS}, got {kind!r}")
        if kind not in problem.family.ocp_formulations:
            raise ValueError("the angle formulation is offered for the internal swimmer (joint torque bounded); "
                             "the external swimmer's torque formulation already is the physical problem")
        model = problem.make_model("torque" if kind == "torque" else "angle", modes)
        dae = model.dae
        x, z, u = dae.x, dae.z, dae.u
        xn, zn = list(dae.x_names), list(dae.z_names)
        anchor_angle = "phi"
        quads = ["I_phi"]
        if problem.alpha_mean is not None:
            quads.append("I_alpha")
        quads.append("E")
        if kind == "torque":
            c = u  # the torque
            tau = u
            rate = z[zn.index(problem.family.angle_rate)]
            xa = ca.vertcat(x, *[ca.SX.sym(q) for q in quads])
            names = tuple(xn) + tuple(quads)
            periodic = tuple(dae.periodic) + (False,) * len(quads)
            base_rhs = dae.ode
            alpha = x[xn.index("alpha")] if "alpha" in xn else None
        else:
            alpha, c = ca.SX.sym("alpha"), ca.SX.sym("w")
            subs_u = ca.vertcat(alpha, c)
            base_rhs = ca.vertcat(ca.substitute(dae.ode, u, subs_u), c)
            tau_expr = dae.outputs["torque"]
            tau = ca.substitute(tau_expr, u, subs_u)
            rate = c
            xq = [ca.SX.sym(q) for q in quads]
            xa = ca.vertcat(x, alpha, *xq)
            names = tuple(xn) + ("alpha",) + tuple(quads)
            periodic = tuple(dae.periodic) + (True,) + (False,) * len(quads)
            alg_expr = ca.substitute(dae.alg, u, subs_u)
        phi = x[xn.index(anchor_angle)]
        qrates = [phi]
        if "I_alpha" in quads:
            qrates.append(alpha)
        qrates.append(tau * rate)
        rhs = ca.vertcat(base_rhs, *qrates)
        if kind == "torque":
            alg_expr = dae.alg
            c_sym = u
        else:
            c_sym = c
        args = [xa, z, c_sym]
        return cls(names=names, z_names=tuple(zn), periodic=periodic,
                   ode=ca.Function("ode_aug", args, [rhs]), alg=ca.Function("alg_aug", args, [alg_expr]),
                   torque=ca.Function("torque_aug", args, [tau]), rate=ca.Function("rate_aug", args, [rate]),
                   model=model, control="tau" if kind == "torque" else "alphadot", kind=kind)
