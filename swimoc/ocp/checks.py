"""Typed checks of a rate-limited optimum: its re-simulation and its first-order prediction.

:func:`swimoc.ocp.validate.resimulate` returns a :class:`Resimulation`,
:func:`swimoc.ocp.validate.first_order` a :class:`FirstOrderCheck`.  Both are
frozen records with one failure convention (``success``, ``status`` text,
``raise_for_status()``) and keep the read-only mapping access of the former
dicts (``res.resimulated["objective"]``, ``.get``, ``dict(...)``) so the
JSON keys already shipped stay as they were (:meth:`to_dict`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

__all__ = ["Resimulation", "FirstOrderCheck"]


class _Record(Mapping):
    """Read-only mapping view of a record's :meth:`to_dict` (plus its non-JSON extras)."""

    _extras: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """JSON-ready dict: the set fields (None left out), nested records as dicts, then :attr:`extra`."""
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in self._extras or f.name == "extra" or v is None:
                continue
            out[f.name] = v.to_dict() if isinstance(v, _Record) else (list(v) if isinstance(v, tuple) else v)
        out.update({k: v for k, v in self.extra.items() if k != "orbit"})
        return out

    def _view(self) -> dict:
        d = self.to_dict()
        d.update({k: v for k, v in self.extra.items() if k == "orbit"})
        for n in self._extras:
            if getattr(self, n) is not None:
                d[n] = getattr(self, n)
        for n, v in d.items():
            if isinstance(getattr(self, n, None), _Record):
                d[n] = getattr(self, n)
        return d

    def __getitem__(self, key: str):
        return self._view()[key]

    def __iter__(self):
        return iter(self._view())

    def __len__(self) -> int:
        return len(self._view())

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]):
        """The record of a dict with its keys; keys without a field are kept in :attr:`extra` (and in the JSON)."""
        names = {f.name for f in fields(cls)} - {"extra"}
        kw = {k: (tuple(v) if k == "dQ" and v is not None else v) for k, v in data.items() if k in names}
        return cls(**kw, extra={k: v for k, v in data.items() if k not in names})


@dataclass(frozen=True, eq=False)
class Resimulation(_Record):
    """The optimal torque re-simulated at finer resolution (see :func:`swimoc.ocp.validate.resimulate`).

    Attributes
    ----------
    ok : bool
        The optimiser's objective is within ``RESIM_TOL`` of the re-simulated one.
    status : str
        Why the re-simulation failed ('' if it ran).
    dQ, dphi, energy, objective, torque_max : re-simulated cycle quantities
    objective_error, dQ_error, dphi_error, error : relative errors of the optimiser against them
    method, discretisation, residual, wall_s : how it was solved
    orbit : OrbitResult
        The re-simulated periodic orbit (not in :meth:`to_dict`).
    angle : Resimulation, optional
        The hinge's cross-check: the realised angle re-simulated with the angle drive.
    alpha_mean_shift, torque_excess : float, optional
    extra : dict
        Entries without a field of their own (kept in :meth:`to_dict`).
    """

    ok: bool = False
    status: str | None = None
    dQ: tuple | None = None
    dphi: float | None = None
    energy: float | None = None
    objective: float | None = None
    torque_max: float | None = None
    objective_error: float | None = None
    dQ_error: float | None = None
    dphi_error: float | None = None
    error: float | None = None
    method: str | None = None
    discretisation: dict | None = None
    residual: float | None = None
    wall_s: float | None = None
    alpha_mean_shift: float | None = None
    torque_excess: float | None = None
    angle: "Resimulation | None" = None
    orbit: Any = field(repr=False, default=None)
    extra: dict = field(repr=False, default_factory=dict)

    _extras = ("orbit",)

    @property
    def success(self) -> bool:
        """True if the re-simulation ran and agrees (``ok``)."""
        return bool(self.ok)

    def raise_for_status(self) -> "Resimulation":
        """Return self if ``ok``, else raise :class:`~swimoc.ocp.result.OCPError` with the reason."""
        if not self.ok:
            from swimoc.ocp.result import OCPError

            raise OCPError(self.status or f"re-simulation disagrees by {self.objective_error}",
                           "resimulation_mismatch")
        return self

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "Resimulation":
        """The record of :func:`~swimoc.ocp.validate.resimulate`'s dict (nested ``angle`` too)."""
        d = dict(data)
        if isinstance(d.get("angle"), Mapping) and not isinstance(d["angle"], Resimulation):
            d["angle"] = cls.from_mapping(d["angle"])
        return super().from_mapping(d)


@dataclass(frozen=True, eq=False)
class FirstOrderCheck(_Record):
    """First-order prediction of an optimum (see :func:`swimoc.ocp.validate.first_order`).

    Attributes
    ----------
    dQ, dphi, energy, objective : predicted cycle quantities (None if not applicable)
    theory : str
        What the formula was evaluated on.
    bound : float, optional
        Leading-order bound on the displacement (external thrust and lateral).
    status : str, optional
        Why the theory does not apply (then no prediction).
    quadrature_note : str, optional
    ratio_to_resimulated : float, optional
        Prediction over the re-simulated objective.
    realised : FirstOrderCheck, optional
        The hinge's second prediction, on the realised angle.
    extra : dict
        Entries without a field of their own (kept in :meth:`to_dict`).
    """

    dQ: tuple | None = None
    dphi: float | None = None
    energy: float | None = None
    objective: float | None = None
    theory: str | None = None
    bound: float | None = None
    status: str | None = None
    quadrature_note: str | None = None
    ratio_to_resimulated: float | None = None
    realised: "FirstOrderCheck | None" = None
    extra: dict = field(repr=False, default_factory=dict)

    @property
    def success(self) -> bool:
        """True if the theory gave a prediction."""
        return self.objective is not None

    def raise_for_status(self) -> "FirstOrderCheck":
        """Return self if there is a prediction, else raise :class:`~swimoc.ocp.result.OCPError`."""
        if not self.success:
            from swimoc.ocp.result import OCPError

            raise OCPError(self.status or "no first-order prediction", "first_order_unavailable")
        return self

    def compared_with(self, resimulated_objective) -> "FirstOrderCheck":
        """The same check with :attr:`ratio_to_resimulated` against ``resimulated_objective`` (if both exist)."""
        if self.objective is None or not resimulated_objective:
            return self
        return replace(self, ratio_to_resimulated=float(self.objective / resimulated_objective))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "FirstOrderCheck":
        """The record of :func:`~swimoc.ocp.validate.first_order`'s dict (nested ``realised`` too)."""
        d = dict(data)
        if isinstance(d.get("realised"), Mapping) and not isinstance(d["realised"], FirstOrderCheck):
            d["realised"] = cls.from_mapping(d["realised"])
        return super().from_mapping(d)
