"""Non-dimensional parameters of the flagellar swimmers (paper, Section 2).

Lengths are scaled by the tail length L, forces by B/L^2, moments by B/L and
time by 1/omega.  The model then depends on five numbers only:

``eps``
    Machin number ``xi_perp * omega * L**4 / B`` (tail compliance).
``rho``
    cargo radius over tail length, ``a / L``.
``gamma``
    drag anisotropy ``xi_par / xi_perp``.
``eta``
    cargo translational drag over tail drag, ``6 pi mu a / (xi_perp L)``.
``eta_rot``
    cargo rotational drag, ``8 pi mu a**3 / (xi_perp L**3)``.

The resistive-force coefficients are those of a straight slender body (Cox):
``xi_par = 2 pi mu / (log(L/r_f) + lambda_par)`` and
``xi_perp = 4 pi mu / (log(L/r_f) + lambda_perp)``.  See ``shared/paper/NOTES.md``
(items 1-2) for the corrected forms of ``eta`` and ``eta_rot`` and the value of
``gamma`` at the paper's defaults (0.578..., not 0.5).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["Params", "PAPER_RF_OVER_L", "PAPER_LAMBDA_PAR", "PAPER_LAMBDA_PERP", "check_positive", "finite_float",
           "RHO_MAX", "EPS_MAX"]

#: Tail slenderness r_f / L used for all simulations of the paper.
PAPER_RF_OVER_L = 1e-3
#: Cox's cross-section constants used in the paper.
PAPER_LAMBDA_PAR = -0.5
PAPER_LAMBDA_PERP = 0.5

#: Largest accepted cargo radius over tail length.  The model treats the tail by
#: resistive-force theory with no hydrodynamic interaction with the cargo (valid
#: for rho of order 1 or below; :mod:`swimoc.validity` warns from rho > 1); a cargo
#: a hundred tail lengths across is no flagellar swimmer, and the numbers the
#: model returns there (eta_rot ~ rho^3) are meaningless.
RHO_MAX = 100.0
#: Largest accepted Machin number.  The linear tail model already has the wrong
#: sign of dQ from eps ~ 20 (against a nonlinear tail; :mod:`swimoc.validity`
#: warns from eps > 1); at eps > 1e4 the tail is a string that stiffness no
#: longer holds and the model is out of its physics by orders of magnitude.
EPS_MAX = 1e4


def finite_float(name: str, value) -> float:
    """Return ``float(value)`` if it is a finite real number, else raise ``ValueError`` naming it."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def check_positive(name: str, value: float) -> float:
    """Return ``float(value)`` if it is finite and > 0, else raise ``ValueError`` naming it."""
    v = finite_float(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def _check_physical(rho: float, eps: float) -> None:
    """Refuse rho > RHO_MAX and eps > EPS_MAX with the reason (ValueError naming the parameter)."""
    if rho > RHO_MAX:
        raise ValueError(f"rho = {rho:g} is far outside the model (refused above {RHO_MAX:g}): rho = a/L is the "
                         "cargo radius in tail lengths, and resistive-force theory without cargo-tail interaction "
                         "needs rho of order 1 or below")
    if eps > EPS_MAX:
        raise ValueError(f"eps = {eps:g} is far outside the model (refused above {EPS_MAX:g}): the linear tail model "
                         "already gives the wrong sign of dQ from eps ~ 20")


def _log_factors(rf_over_L: float, lambda_par: float, lambda_perp: float) -> tuple[float, float]:
    rf_over_L = check_positive("rf_over_L", rf_over_L)
    if rf_over_L >= 1.0:
        raise ValueError(f"rf_over_L must be < 1 (slender tail), got {rf_over_L!r}")
    for name, lam in (("lambda_par", lambda_par), ("lambda_perp", lambda_perp)):
        if not math.isfinite(float(lam)):
            raise ValueError(f"{name} must be finite, got {lam!r}")
    log_l = math.log(1.0 / rf_over_L)
    f_par = log_l + float(lambda_par)
    f_perp = log_l + float(lambda_perp)
    if f_par <= 0.0:
        raise ValueError(f"log(L/r_f) + lambda_par must be > 0 (got {f_par:g}); check rf_over_L and lambda_par")
    if f_perp <= 0.0:
        raise ValueError(f"log(L/r_f) + lambda_perp must be > 0 (got {f_perp:g}); check rf_over_L and lambda_perp")
    return f_par, f_perp


@dataclass(frozen=True)
class Params:
    """The five non-dimensional numbers of the model (frozen, validated).

    Build it with :meth:`paper` (the paper's slenderness and lambdas),
    :meth:`from_slenderness` (any r_f/L and lambdas) or :meth:`from_dimensional`
    (SI inputs).  Direct construction is allowed for studies that vary gamma,
    eta or eta_rot independently.  Every value must be finite and > 0;
    otherwise a ``ValueError`` names the offending parameter.  Values far
    outside the model's physics are refused with the reason: ``rho >
    RHO_MAX = 100`` and ``eps > EPS_MAX = 1e4`` (milder departures from the
    model's assumptions give warnings, :mod:`swimoc.validity`).
    """

    eps: float
    rho: float
    gamma: float
    eta: float
    eta_rot: float

    def __post_init__(self) -> None:
        for name in ("eps", "rho", "gamma", "eta", "eta_rot"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        _check_physical(self.rho, self.eps)

    # ----------------------------------------------------------------- builders
    @classmethod
    def from_slenderness(
        cls,
        rho: float,
        eps: float,
        rf_over_L: float = PAPER_RF_OVER_L,
        lambda_par: float = PAPER_LAMBDA_PAR,
        lambda_perp: float = PAPER_LAMBDA_PERP,
    ) -> "Params":
        """Parameters for cargo radius ``rho = a/L`` and Machin number ``eps``.

        ``gamma = 0.5 (log(L/r_f) + lambda_perp) / (log(L/r_f) + lambda_par)``,
        ``eta = 1.5 rho (log(L/r_f) + lambda_perp)``,
        ``eta_rot = 2 rho**3 (log(L/r_f) + lambda_perp)``.
        """
        rho = check_positive("rho", rho)
        eps = check_positive("eps", eps)
        _check_physical(rho, eps)
        f_par, f_perp = _log_factors(rf_over_L, lambda_par, lambda_perp)
        return cls(eps=eps, rho=rho, gamma=0.5 * f_perp / f_par, eta=1.5 * rho * f_perp, eta_rot=2.0 * rho**3 * f_perp)

    @classmethod
    def paper(cls, rho: float, eps: float) -> "Params":
        """The paper's choice r_f/L = 1e-3, lambda_par = -0.5, lambda_perp = 0.5."""
        return cls.from_slenderness(rho, eps)

    @classmethod
    def from_dimensional(
        cls,
        *,
        L: float,
        a: float,
        r_f: float,
        mu: float,
        omega: float,
        B: float | None = None,
        E: float | None = None,
        lambda_par: float = PAPER_LAMBDA_PAR,
        lambda_perp: float = PAPER_LAMBDA_PERP,
    ) -> "Params":
        """Parameters from SI inputs (or strings with units, e.g. ``L="20 um"``, parsed by :mod:`swimoc.units`).

        ``L`` tail length [m], ``a`` cargo radius [m], ``r_f`` tail radius [m],
        ``mu`` viscosity [Pa s], ``omega`` the inverse time unit [1/s], and either
        the bending stiffness ``B`` [N m^2] or the Young modulus ``E`` [Pa]
        (then ``B = pi E r_f**4 / 4``).  The Machin number is
        ``eps = xi_perp omega L**4 / B``.  swimoc's gaits have period 1 in units
        of ``1/omega``, so ``omega`` is the beat frequency ``f`` in cycles per
        second (not ``2 pi f``); a string such as ``omega="10 Hz"`` or
        ``"62.8 rad/s"`` is read as 10 cycles per second.  For a full physical
        description with dimensional outputs see
        :class:`swimoc.units.DimensionalSwimmer`.
        """
        if any(isinstance(v, str) or hasattr(v, "magnitude") for v in (L, a, r_f, mu, omega, B, E)):
            from swimoc.quantities import si_arguments

            L, a, r_f, mu, omega, B, E = si_arguments(L=L, a=a, r_f=r_f, mu=mu, omega=omega, B=B, E=E)
        L = check_positive("L", L)
        a = check_positive("a", a)
        r_f = check_positive("r_f", r_f)
        mu = check_positive("mu", mu)
        omega = check_positive("omega", omega)
        if (B is None) == (E is None):
            raise ValueError("give exactly one of B (bending stiffness) or E (Young modulus)")
        if B is None:
            E = check_positive("E", E)
            B = math.pi * E * r_f**4 / 4.0
        B = check_positive("B", B)
        _, f_perp = _log_factors(r_f / L, lambda_par, lambda_perp)
        xi_perp = 4.0 * math.pi * mu / f_perp
        eps = xi_perp * omega * L**4 / B
        return cls.from_slenderness(a / L, eps, r_f / L, lambda_par, lambda_perp)

    # ------------------------------------------------------------------ helpers
    def replace(self, **changes: float) -> "Params":
        """A copy with some fields changed (validated again)."""
        d = asdict(self)
        d.update(changes)
        return Params(**d)

    def with_eps(self, eps: float) -> "Params":
        """The same swimmer at another Machin number."""
        return self.replace(eps=eps)

    def to_dict(self) -> dict[str, float]:
        """Plain dict, for JSON metadata."""
        return asdict(self)
