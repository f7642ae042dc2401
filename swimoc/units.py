"""Physical units in: a swimmer described in micrometres, hertz and pascal-seconds.

A :class:`DimensionalSwimmer` holds the physical description of a swimmer (SI
floats, parsed from strings with units by `pint <https://pint.readthedocs.io>`_)
and turns it into the five non-dimensional numbers of :class:`swimoc.Params`
and the scales needed to bring results back into physical units
(:mod:`swimoc.dimensional`).

The ``[swimmer]`` table (TOML) -- every value a string with its unit::

    [swimmer]
    tail_length = "20 um"            # L
    cargo_radius = "3 um"            # a
    filament_radius = "20 nm"        # r_f (Cox drag and B = pi E r_f^4 / 4)
    youngs_modulus = "100 GPa"       # E, or bending_stiffness = "1.26e-20 N*m^2" (B)
    viscosity = "1 mPa*s"            # mu
    frequency = "10 Hz"              # beat frequency f (cycles per second)
    temperature = "20 degC"          # for the Brownian diffusion of the cargo (optional)
    # optional: lambda_par = -0.5, lambda_perp = 0.5 (Cox constants, plain numbers),
    #           drag_par / drag_perp = "... Pa*s" (resistive-force coefficients instead of Cox's),
    #           fluid_density = "998 kg/m^3" (for the Reynolds number)

Time: swimoc's gaits have period 1 in units of ``1/omega``, so ``omega`` *is*
the beat frequency ``f`` (one period per time unit), and the Machin number is
``eps = xi_perp f L^4 / B``.  A frequency given in angular units (``rad/s``,
``rpm``) is converted to cycles per second (``62.83 rad/s`` -> 10 Hz), never
read as ``2 pi f``.  The Sperm number uses the angular frequency, as the
literature does: ``Sp = L (xi_perp 2 pi f / B)^(1/4) = (2 pi eps)^(1/4)``.

Bad input (a missing key, an unknown unit, a dimension that does not fit) raises
a one-line ``ValueError`` naming the key.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

from swimoc.params import PAPER_LAMBDA_PAR, PAPER_LAMBDA_PERP, Params
from swimoc.quantities import (_FROM_DIMENSIONAL, NUMBER_KEYS, QUANTITY_KEYS, parse_quantity,  # noqa: F401
                               si_arguments, unit_registry)

__all__ = ["DimensionalSwimmer", "parse_quantity", "si_arguments", "unit_registry", "load_swimmer", "resolve_swimmer_table",
           "physics_from_swimmer", "definition_with_swimmer",
           "QUANTITY_KEYS", "NUMBER_KEYS"]


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise ValueError(f"{name} must be a finite plain number (a Cox constant), got {value!r}")
    return float(value)


@dataclass(frozen=True)
class DimensionalSwimmer:
    """A swimmer in physical units (SI floats; build it with :meth:`from_mapping` / :meth:`from_toml`).

    Attributes
    ----------
    tail_length, cargo_radius : float
        ``L`` and ``a`` [m].
    bending_stiffness : float
        ``B`` [N m^2] (given, or ``pi E r_f^4 / 4`` from ``youngs_modulus``).
    viscosity, frequency : float
        ``mu`` [Pa s] and beat frequency ``f`` [Hz].
    filament_radius : float or None
        ``r_f`` [m]; needed for Cox's drag and for ``youngs_modulus``.
    youngs_modulus : float or None
        ``E`` [Pa], if that is how the stiffness was given.
    temperature : float or None
        [K]; without it no Brownian diffusion is reported.
    lambda_par, lambda_perp : float
        Cox's constants (default the paper's -0.5, 0.5).
    drag_par, drag_perp : float or None
        Resistive-force coefficients [Pa s] given directly (else Cox's).
    fluid_density : float or None
        [kg/m^3], for the oscillatory Reynolds number ``rho_f f L^2 / mu``.
    """

    tail_length: float
    cargo_radius: float
    bending_stiffness: float
    viscosity: float
    frequency: float
    filament_radius: float | None = None
    youngs_modulus: float | None = None
    temperature: float | None = None
    lambda_par: float = PAPER_LAMBDA_PAR
    lambda_perp: float = PAPER_LAMBDA_PERP
    drag_par: float | None = None
    drag_perp: float | None = None
    fluid_density: float | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None or f.name in NUMBER_KEYS:
                continue
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{f.name} must be a finite number > 0 (SI units), got {v!r}")
        if (self.drag_par is None) != (self.drag_perp is None):
            raise ValueError("give both drag_par and drag_perp, or neither (then Cox's drag from filament_radius)")
        if self.drag_perp is None and self.filament_radius is None:
            raise ValueError("filament_radius is required (Cox's drag), unless drag_par and drag_perp are given")
        if self.filament_radius is not None and self.filament_radius >= self.tail_length:
            raise ValueError(f"filament_radius ({self.filament_radius:g} m) must be smaller than tail_length "
                             f"({self.tail_length:g} m)")

    # ------------------------------------------------------------ constructors
    @classmethod
    def from_mapping(cls, table: Mapping[str, Any], where: str = "[swimmer]") -> "DimensionalSwimmer":
        """Parse a ``[swimmer]`` table (strings with units; see the module docstring).

        Exactly one of ``bending_stiffness`` and ``youngs_modulus`` must be given;
        ``youngs_modulus`` needs ``filament_radius`` (``B = pi E r_f^4 / 4``).
        Unknown keys, missing keys and wrong dimensions raise ``ValueError``
        naming the key.
        """
        if not isinstance(table, Mapping):
            raise ValueError(f"{where} must be a table of quantities, got {type(table).__name__}")
        known = set(QUANTITY_KEYS) | set(NUMBER_KEYS)
        for k in table:
            if k not in known:
                raise ValueError(f"{where}: unknown key {k!r}; allowed: {', '.join(sorted(known))}")
        for k, (_, _, example, required) in QUANTITY_KEYS.items():
            if required and k not in table:
                raise ValueError(f"{where}.{k} is required (e.g. {k} = {example!r})")
        if ("bending_stiffness" in table) == ("youngs_modulus" in table):
            raise ValueError(f"{where}: give exactly one of bending_stiffness (B) or youngs_modulus (E)")
        vals: dict[str, Any] = {k: parse_quantity(k, v, where=where) for k, v in table.items()
                                if k in QUANTITY_KEYS}
        for k in NUMBER_KEYS:
            if k in table:
                vals[k] = _number(f"{where}.{k}", table[k])
        if "youngs_modulus" in vals:
            if "filament_radius" not in vals:
                raise ValueError(f"{where}.youngs_modulus needs {where}.filament_radius (B = pi E r_f^4 / 4)")
            vals["bending_stiffness"] = math.pi * vals["youngs_modulus"] * vals["filament_radius"] ** 4 / 4.0
        for k, v in vals.items():
            if k not in NUMBER_KEYS and v <= 0:
                raise ValueError(f"{where}.{k} must be > 0, got {table[k]!r}")
        try:
            return cls(**vals)
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None

    @classmethod
    def from_toml(cls, path: str | Path) -> "DimensionalSwimmer":
        """Read the ``[swimmer]`` table of a TOML file (or its top level if it has no such table)."""
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text())
        except FileNotFoundError:
            raise FileNotFoundError(f"swimmer file not found: {path}") from None
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{path}: not valid TOML ({exc})") from None
        table = data.get("swimmer", data)
        if not isinstance(table, Mapping) or not table:
            raise ValueError(f"{path}: no [swimmer] table")
        return cls.from_mapping(table, where=f"{path.name}: [swimmer]" if "swimmer" in data else path.name)

    def replace(self, **changes: Any) -> "DimensionalSwimmer":
        """A copy with some values changed: SI floats, or strings with units (``frequency="20 Hz"``)."""
        import dataclasses

        si = {k: parse_quantity(k, v) if k in QUANTITY_KEYS and (isinstance(v, str) or hasattr(v, "magnitude"))
              else v for k, v in changes.items()}
        if "youngs_modulus" in si and "bending_stiffness" not in si:
            si["bending_stiffness"] = math.pi * si["youngs_modulus"] * (si.get("filament_radius")
                                                                       or self.filament_radius) ** 4 / 4.0
        return dataclasses.replace(self, **si)

    # --------------------------------------------------------------- derived
    @property
    def log_factors(self) -> tuple[float, float] | None:
        """``(log(L/r_f) + lambda_par, log(L/r_f) + lambda_perp)`` (None without ``filament_radius``)."""
        if self.filament_radius is None:
            return None
        lg = math.log(self.tail_length / self.filament_radius)
        return lg + self.lambda_par, lg + self.lambda_perp

    @property
    def xi_par(self) -> float:
        """Tangential drag per length [Pa s]: given, or Cox's ``2 pi mu / (log(L/r_f) + lambda_par)``."""
        if self.drag_par is not None:
            return self.drag_par
        return 2.0 * math.pi * self.viscosity / self._log_factor(0)

    @property
    def xi_perp(self) -> float:
        """Normal drag per length [Pa s]: given, or Cox's ``4 pi mu / (log(L/r_f) + lambda_perp)``."""
        if self.drag_perp is not None:
            return self.drag_perp
        return 4.0 * math.pi * self.viscosity / self._log_factor(1)

    def _log_factor(self, i: int) -> float:
        f = self.log_factors[i]
        if f <= 0:
            name = ("lambda_par", "lambda_perp")[i]
            raise ValueError(f"log(L/r_f) + {name} must be > 0 (got {f:g}); check filament_radius and {name}")
        return f

    @property
    def machin(self) -> float:
        """Machin number ``eps = xi_perp f L^4 / B`` (f the beat frequency: the gaits have period 1)."""
        return self.xi_perp * self.frequency * self.tail_length**4 / self.bending_stiffness

    @property
    def sperm(self) -> float:
        """Sperm number ``L (xi_perp 2 pi f / B)^(1/4) = (2 pi eps)^(1/4)`` (angular frequency, as in the literature)."""
        return (2.0 * math.pi * self.machin) ** 0.25

    @property
    def reynolds(self) -> float | None:
        """Oscillatory Reynolds number ``rho_f f L^2 / mu`` (None without ``fluid_density``)."""
        if self.fluid_density is None:
            return None
        return self.fluid_density * self.frequency * self.tail_length**2 / self.viscosity

    @property
    def params(self) -> Params:
        """The non-dimensional :class:`~swimoc.Params` of this swimmer."""
        rho, eps = self.cargo_radius / self.tail_length, self.machin
        if self.drag_perp is None:
            return Params.from_slenderness(rho, eps, self.filament_radius / self.tail_length,
                                           self.lambda_par, self.lambda_perp)
        mu, a, L = self.viscosity, self.cargo_radius, self.tail_length
        return Params(eps=eps, rho=rho, gamma=self.drag_par / self.drag_perp,
                      eta=6.0 * math.pi * mu * a / (self.drag_perp * L),
                      eta_rot=8.0 * math.pi * mu * a**3 / (self.drag_perp * L**3))

    def scales(self) -> dict[str, float]:
        """SI scales of the non-dimensional variables.

        ``length`` L [m]; ``time`` 1/f [s] (one period); ``velocity`` L f [m/s];
        ``force`` B/L^2 [N]; ``moment`` B/L [N m]; ``torque`` eps B/L = xi_perp f L^3
        [N m] (the unit of swimoc's ``tau~ = tau / eps``); ``power`` eps B f / L =
        xi_perp f^2 L^3 [W] (unit of ``tau~ x angular rate``).
        """
        L, f, B, eps = self.tail_length, self.frequency, self.bending_stiffness, self.machin
        return {"length": L, "time": 1.0 / f, "velocity": L * f, "force": B / L**2, "moment": B / L,
                "torque": eps * B / L, "power": eps * B * f / L}

    def diffusion(self) -> dict[str, float] | None:
        """Brownian diffusion of the cargo (a sphere) at :attr:`temperature` (None without it).

        ``D_r = kT / (8 pi mu a^3)`` [rad^2/s], ``D_t = kT / (6 pi mu a)`` [m^2/s]
        (Stokes-Einstein), from :mod:`swimoc.physics.brownian`.
        """
        if self.temperature is None:
            return None
        from swimoc.physics import brownian

        return {"rotational": brownian.rotational_diffusion(self.temperature, self.viscosity, self.cargo_radius),
                "translational": brownian.translational_diffusion(self.temperature, self.viscosity,
                                                                  self.cargo_radius)}

    def validity_warnings(self) -> list[str]:
        """Where this swimmer leaves the model's assumptions (one sentence each; empty if none)."""
        out = []
        eps = self.machin
        if eps > 1.0:
            out.append(f"Machin number eps = {eps:.3g} > 1: outside the small-compliance regime of the paper's "
                       "model (first-order theory unreliable; linearised tail questionable)")
        if self.filament_radius is not None and self.tail_length / self.filament_radius < 20:
            out.append(f"L/r_f = {self.tail_length / self.filament_radius:.3g} < 20: the tail is not slender, "
                       "Cox's resistive-force coefficients are poor")
        if self.cargo_radius >= self.tail_length:
            out.append(f"a/L = {self.cargo_radius / self.tail_length:.3g} >= 1: the cargo is larger than the tail")
        re = self.reynolds
        if re is not None and re > 0.1:
            out.append(f"Reynolds number rho_f f L^2 / mu = {re:.3g} > 0.1: inertia is not negligible (Stokes flow "
                       "assumed)")
        return out

    def _repr_html_(self) -> str:
        """Short HTML summary: the inputs and the derived numbers (what a notebook shows)."""
        import html

        p = self.params
        rows = [(k, v) for k, v in self.to_table().items()]
        rows += [("Machin number eps", f"{self.machin:.4g}"), ("Sperm number", f"{self.sperm:.4g}"),
                 ("rho = a/L", f"{p.rho:.4g}"), ("gamma, eta, eta_rot", f"{p.gamma:.4g}, {p.eta:.4g}, {p.eta_rot:.4g}")]
        rows += [("warning", w) for w in self.validity_warnings()]
        body = "".join(f"<tr><th style='text-align:left'>{html.escape(str(k))}</th>"
                       f"<td style='text-align:left'>{html.escape(str(v))}</td></tr>" for k, v in rows)
        return f"<div><strong>DimensionalSwimmer</strong><table>{body}</table></div>"

    def to_table(self) -> dict[str, Any]:
        """The ``[swimmer]`` table in SI (strings with units; round-trips through :meth:`from_mapping`)."""
        out: dict[str, Any] = {}
        for k, (_, unit, _, _) in QUANTITY_KEYS.items():
            v = getattr(self, k)
            if v is None or (k == "bending_stiffness" and self.youngs_modulus is not None):
                continue
            out[k] = f"{float(v)!r} {unit}"
        out["lambda_par"], out["lambda_perp"] = self.lambda_par, self.lambda_perp
        return out


def load_swimmer(source: str | Path | Mapping[str, Any] | DimensionalSwimmer) -> DimensionalSwimmer:
    """A :class:`DimensionalSwimmer` from a TOML path, a ``[swimmer]`` mapping, or itself."""
    if isinstance(source, DimensionalSwimmer):
        return source
    if isinstance(source, Mapping):
        return DimensionalSwimmer.from_mapping(source)
    return DimensionalSwimmer.from_toml(source)


def resolve_swimmer_table(table: Mapping[str, Any], where: str = "[swimmer]") -> dict[str, Any]:
    """Resolve a ``[swimmer]`` table of an atlas or plan definition into its physics values.

    Returns ``{"rho", "eps", "rf_over_L", "lambda_par", "lambda_perp", "swimmer"}`` where
    ``swimmer`` is the parsed :class:`DimensionalSwimmer` (for the dimensional
    outputs).  Drag coefficients given directly cannot be expressed through
    ``rf_over_L`` and are refused here (use the API).
    """
    sw = DimensionalSwimmer.from_mapping(table, where=where)
    if sw.drag_perp is not None:
        raise ValueError(f"{where}: drag_par/drag_perp are not supported in definitions; give filament_radius")
    return {"rho": sw.cargo_radius / sw.tail_length, "eps": sw.machin,
            "rf_over_L": sw.filament_radius / sw.tail_length, "lambda_par": sw.lambda_par,
            "lambda_perp": sw.lambda_perp, "swimmer": sw}


def physics_from_swimmer(swimmer_t: Mapping[str, Any], physics_t: Mapping[str, Any] | None = None,
                         axis_names: tuple[str, ...] = (), where: str = "[swimmer]") -> dict[str, Any]:
    """The ``[physics]`` table of a definition completed from its ``[swimmer]`` table.

    The swimmer fixes ``rho``, ``rf_over_L`` and ``eps``; an ``eps`` axis is allowed (read as a sweep of
    the beat frequency, :func:`swimoc.dimensional.dimensionalise_atlas`); ``rho``/``rf_over_L`` axes and
    other values of the same keys in ``[physics]`` are refused (equal ones are accepted).  Definitions use the paper's Cox
    constants, so other ``lambda_par``/``lambda_perp`` are refused too.

    Returns
    -------
    dict
        ``physics_t`` with ``rho``, ``rf_over_L`` and (unless an axis) ``eps`` filled in.
    """
    r = resolve_swimmer_table(swimmer_t, where=where)
    if (r["lambda_par"], r["lambda_perp"]) != (PAPER_LAMBDA_PAR, PAPER_LAMBDA_PERP):
        raise ValueError(f"{where}.lambda_par/lambda_perp: definitions use the paper's Cox constants "
                         f"({PAPER_LAMBDA_PAR}, {PAPER_LAMBDA_PERP}); drop them or use the API")
    out = dict(physics_t or {})
    for k in ("rho", "eps", "rf_over_L"):
        if k in out:
            v = out[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isclose(v, r[k], rel_tol=1e-9):
                raise ValueError(f"[physics].{k} = {v!r} is fixed by {where} to {r[k]:.6g}; give it in one place only")
            out[k] = r[k]
            continue
        if k in axis_names and k != "eps":
            raise ValueError(f"[axes].{k}: {where} fixes {k} (a/L, r_f/L); drop the axis or the {where} table")
        if k not in axis_names:
            out[k] = r[k]
    return out


def definition_with_swimmer(data: Mapping[str, Any]) -> dict[str, Any]:
    """A definition (atlas or plan, as parsed TOML) with its ``[swimmer]`` table turned into ``[physics]`` values.

    The ``[swimmer]`` table is removed and :func:`physics_from_swimmer` fills ``[physics]`` (the axes are
    read from ``[axes]``, a table or a list of ``{name, values}``).  The stored TOML source keeps the
    table, so the physical units can be recovered from a stored atlas
    (:func:`swimoc.dimensional.dimensionalise_atlas`).
    """
    out = dict(data)
    table = out.pop("swimmer")
    axes = out.get("axes", {})
    names = tuple(a.get("name") for a in axes if isinstance(a, Mapping)) if isinstance(axes, list) else tuple(axes)
    out["physics"] = physics_from_swimmer(table, out.get("physics", {}), names)
    return out
