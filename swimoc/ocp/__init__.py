"""Periodic optimal control of the flagellar swimmers (issue "Periodic optimal control").

A problem is stated apart from its transcription method::

    from swimoc.ocp import GaitOCP, DirectCollocation
    ocp = GaitOCP(swimmer="external", params=p, objective="thrust", tau_max=T)
    res = ocp.solve(DirectCollocation(intervals=60, degree=3), start="auto")
    res.success, res.objective_value, res.ratio_vs_baseline, res.resimulated["dQ"]
    periodic_orbit(ExternalSwimmer(p, "torque"), res.gait)   # the optimum is a reusable gait

Modules: :mod:`~swimoc.ocp.problem` (the problem and its objectives),
:mod:`~swimoc.ocp.options` (method and regularisation options),
:mod:`~swimoc.ocp.transcription` (direct collocation NLP, IPOPT),
:mod:`~swimoc.ocp.starts` (initial guesses), :mod:`~swimoc.ocp.baseline`
(best sinusoids), :mod:`~swimoc.ocp.validate` (re-simulation, first order),
:mod:`~swimoc.ocp.solve` (multi-start driver), :mod:`~swimoc.ocp.result`,
:mod:`~swimoc.ocp.bench`.

The optimiser sits below the products layer: storing, drawing and tabulating
optima is :mod:`swimoc.products.ocp_report` (formerly ``swimoc.ocp.report``),
the command ``swimoc optimize`` is :mod:`swimoc.products.ocp_cli` (formerly
``swimoc.ocp.cli``, a deprecated alias for one release).
"""

from swimoc.ocp.baseline import Baseline, best_sinusoid
from swimoc.ocp.options import DEFAULT_RAMP, DirectCollocation, IpoptOptions, TorqueRate
from swimoc.ocp.problem import DEFAULT_ALPHA_MAX, DEFAULT_NODES, OBJECTIVES, GaitOCP
from swimoc.ocp.result import OCPError, OCPResult

__all__ = ["GaitOCP", "DirectCollocation", "IpoptOptions", "TorqueRate", "OCPResult", "OCPError", "Baseline",
           "best_sinusoid", "OBJECTIVES", "DEFAULT_RAMP", "DEFAULT_ALPHA_MAX", "DEFAULT_NODES"]
