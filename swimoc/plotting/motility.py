"""Motility maps: the fields of the paper's Stokes formulas over the (psi, y) plane, with Omega.

For both swimmers the first-order net motion over one period is an area
integral over the domain ``Omega`` bounded by the gait curve
``t -> (psi(t), y(t))`` -- ``psi = phidot, y = phi`` (external swimmer, eq.
``Dq``) or ``psi = alphadot, y = alpha`` (internal swimmer, eqs. ``Dphi`` and
``Dq_int``)::

    Delta Q = eps int_Omega V dpsi dy,     Delta phi = eps int_Omega W dpsi dy.

:func:`motility_map` draws such a field as the paper does, over the
``(psi, y)`` plane with ``psi`` horizontal: a vector field ``V`` as arrows
(their direction is the direction of ``V`` in the plane of locomotion
``(e1, e2)``, independent of the axes' scales) and/or a scalar field (``W``, or
a component of ``V``) as a diverging colour map with its zero contour.  Each
gait curve is drawn as the boundary of Omega, with the region shaded by its
winding number (:func:`swimoc.theory.stokes.winding_number`; counter-clockwise
+1 in one colour, clockwise -1 in another) and an arrow giving the
orientation.  Gait curves ``(phidot, phi)`` always run counter-clockwise
(eq. ``pos``), so their Omega is shaded +1.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.colors import TwoSlopeNorm, to_rgba
from matplotlib.patches import Patch

from swimoc.plotting.data import OrbitData
from swimoc.plotting.style import DEFAULT_STYLE, LABELS, PlotStyle
from swimoc.theory.stokes import winding_number

__all__ = ["OmegaCurve", "OmegaShading", "MotilityMapArtists", "motility_map", "field_from_samples", "omega_curve",
           "draw_omega"]

_COMPONENTS = {0: 0, 1: 1, "e1": 0, "e2": 1, "x": 0, "y": 1}


@dataclass(frozen=True, eq=False)
class OmegaCurve:
    """A closed gait curve ``(psi(t), y(t))`` over one period (endpoint not repeated).

    ``label`` names it in the legend; ``color`` is its boundary colour (None:
    the style's colour cycle).
    """

    psi: np.ndarray
    y: np.ndarray
    label: str = ""
    color: str | None = None

    def __post_init__(self) -> None:
        psi = np.array(self.psi, dtype=float).ravel()
        y = np.array(self.y, dtype=float).ravel()
        if psi.shape != y.shape or psi.size < 3:
            raise ValueError("OmegaCurve: psi and y must be 1-D arrays of the same length >= 3")
        if not (np.all(np.isfinite(psi)) and np.all(np.isfinite(y))):
            raise ValueError("OmegaCurve: psi and y must be finite")
        if psi.size > 3 and np.hypot(psi[-1] - psi[0], y[-1] - y[0]) < 1e-12 * (1.0 + np.ptp(psi) + np.ptp(y)):
            psi, y = psi[:-1], y[:-1]  # repeated endpoint
        object.__setattr__(self, "psi", psi)
        object.__setattr__(self, "y", y)


@dataclass(frozen=True, eq=False)
class OmegaShading:
    """What :func:`draw_omega` drew for one curve.

    ``winding`` (ny, npsi) is the winding number on the pixel centres
    ``psi_grid`` x ``y_grid``; ``signed_area`` the pixel estimate
    ``sum(winding) dpsi dy`` (inside the plotted window); ``image`` the shading
    artist, ``line`` the boundary, ``arrows`` the orientation arrows.
    """

    label: str
    winding: np.ndarray
    psi_grid: np.ndarray
    y_grid: np.ndarray
    signed_area: float
    image: Any
    line: Any
    arrows: tuple


@dataclass(frozen=True, eq=False)
class MotilityMapArtists:
    """Artists of a motility map: ``quiver`` (or None), scalar ``image`` and ``zero_contour``
    (or None), ``colorbar`` (or None) and one :class:`OmegaShading` per curve."""

    quiver: Any
    image: Any
    zero_contour: Any
    colorbar: Any
    omegas: tuple[OmegaShading, ...]


def field_from_samples(y: Sequence[float], values: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """A field ``f(y)`` interpolating stored samples (linear in ``y``).

    ``values`` has shape ``(ny,)`` (scalar field) or ``(m, ny)`` (vector field);
    the result of ``f`` has shape ``y.shape`` or ``(m,) + y.shape``.  Used to
    redraw maps from an ``.npz`` without the theory modules.
    """
    yy = np.asarray(y, dtype=float).ravel()
    vals = np.asarray(values, dtype=float)
    if vals.shape[-1] != yy.size or vals.ndim > 2 or yy.size < 2 or np.any(np.diff(yy) <= 0):
        raise ValueError("field_from_samples: y must increase and values have shape (ny,) or (m, ny)")

    def field(q: np.ndarray) -> np.ndarray:
        """The interpolated field at ``q``."""
        q = np.asarray(q, dtype=float)
        if vals.ndim == 1:
            return np.interp(q, yy, vals)
        return np.stack([np.interp(q, yy, row) for row in vals])

    return field


def omega_curve(orbit: Any, label: str = "", color: str | None = None) -> OmegaCurve:
    """The boundary of Omega of a periodic orbit: ``(phidot, phi)`` or ``(alphadot, alpha)``.

    ``orbit`` is an :class:`~swimoc.plotting.data.OrbitData`, an ``OrbitResult``
    or a tuple ``(psi, y)`` / ``(psi, y, label)``.
    """
    if isinstance(orbit, OmegaCurve):
        return orbit
    if isinstance(orbit, tuple):
        if len(orbit) == 3:
            return OmegaCurve(orbit[0], orbit[1], label=str(orbit[2]) or label, color=color)
        if len(orbit) == 2:
            return OmegaCurve(orbit[0], orbit[1], label=label, color=color)
        raise ValueError("a curve tuple must be (psi, y) or (psi, y, label)")
    data = orbit if isinstance(orbit, OrbitData) else OrbitData.from_orbit(orbit)
    psi, y = data.curve()
    return OmegaCurve(psi, y, label=label, color=color)


def _grid_counts(n: int | tuple[int, int]) -> tuple[int, int]:
    if isinstance(n, (tuple, list)):
        if len(n) != 2:
            raise ValueError("n must be an int or a pair (n_psi, n_y)")
        a, b = int(n[0]), int(n[1])
    else:
        a = b = int(n)
    if a < 2 or b < 2:
        raise ValueError(f"n must be >= 2, got {n!r}")
    return a, b


def _check_range(name: str, r: Sequence[float]) -> tuple[float, float]:
    lo, hi = (float(v) for v in r)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"{name} must be a pair lo < hi of finite numbers, got {r!r}")
    return lo, hi


def _evaluate(field: Callable, psi: np.ndarray, y: np.ndarray, depends_on_psi: bool) -> np.ndarray:
    vals = np.asarray(field(psi, y) if depends_on_psi else field(y), dtype=float)
    if vals.shape == y.shape or (vals.shape[0] == 2 and vals.shape[1:] == y.shape):
        return vals
    raise ValueError(f"field returned shape {vals.shape}; expected {y.shape} or (2,) + {y.shape}")


def draw_omega(ax, curve: OmegaCurve | tuple, *, psi_range: Sequence[float], y_range: Sequence[float],
               resolution: int = 400, color: str | None = None, style: PlotStyle = DEFAULT_STYLE,
               arrows: int = 2, zorder: float = 3.0) -> OmegaShading:
    """Shade Omega of one closed curve by winding number and draw its oriented boundary.

    Parameters
    ----------
    ax : matplotlib Axes
    curve : OmegaCurve or (psi, y[, label])
        One period of the curve (endpoint not repeated).
    psi_range, y_range : (lo, hi)
        Window of the pixel grid (the axes limits).
    resolution : int
        Pixels along each axis for the winding-number image.
    color : str, optional
        Boundary colour (default: the curve's, else the first style colour).
    arrows : int
        Number of orientation arrows placed along the boundary.

    Returns
    -------
    OmegaShading
    """
    curve = omega_curve(curve)
    p0, p1 = _check_range("psi_range", psi_range)
    y0, y1 = _check_range("y_range", y_range)
    res = int(resolution)
    if res < 8:
        raise ValueError(f"resolution must be >= 8, got {resolution!r}")
    dpsi, dy = (p1 - p0) / res, (y1 - y0) / res
    pg = p0 + dpsi * (np.arange(res) + 0.5)
    yg = y0 + dy * (np.arange(res) + 0.5)
    P, Y = np.meshgrid(pg, yg)
    wind = winding_number(curve.psi, curve.y, P, Y)
    rgba = np.zeros(wind.shape + (4,))
    pos, neg = np.array(to_rgba(style.positive)), np.array(to_rgba(style.negative))
    level = np.minimum(np.abs(wind), 3)
    alpha = 1.0 - (1.0 - style.omega_alpha) ** level  # |w| = 2 stacks two layers
    rgba[wind > 0] = pos
    rgba[wind < 0] = neg
    rgba[..., 3] = np.where(wind != 0, alpha, 0.0)
    image = ax.imshow(rgba, origin="lower", extent=(p0, p1, y0, y1), aspect="auto", interpolation="nearest",
                      zorder=zorder)
    col = color or curve.color or style.colors[0]
    xs, ys = np.append(curve.psi, curve.psi[0]), np.append(curve.y, curve.y[0])
    (line,) = ax.plot(xs, ys, color=col, lw=style.line_width, zorder=zorder + 0.5,
                      label=curve.label or None)
    arrow_artists = []
    m = curve.psi.size
    for k in range(max(0, int(arrows))):
        i = int((k + 0.35) * m / max(1, arrows)) % m
        j = (i + max(1, m // 100)) % m
        arrow_artists.append(ax.annotate(
            "", xy=(curve.psi[j], curve.y[j]), xytext=(curve.psi[i], curve.y[i]),
            arrowprops={"arrowstyle": "-|>", "color": col, "lw": style.line_width, "mutation_scale": 14},
            zorder=zorder + 0.6))
    return OmegaShading(label=curve.label, winding=wind, psi_grid=pg, y_grid=yg,
                        signed_area=float(np.sum(wind) * dpsi * dy), image=image, line=line,
                        arrows=tuple(arrow_artists))


def motility_map(ax, field: Callable | None, *, psi_range: Sequence[float], y_range: Sequence[float],
                 curves: Sequence[Any] = (), n: int | tuple[int, int] = (17, 15), component: Any = None,
                 ylabel: str = "phi", xlabel: str | None = None, quiver: bool | None = None,
                 colorbar: bool = True, field_label: str | None = None, depends_on_psi: bool = False,
                 resolution: int = 400, style: PlotStyle = DEFAULT_STYLE, arrows: int = 2,
                 legend: bool = True, legend_loc: str = "upper right") -> MotilityMapArtists:
    """Draw a motility map over the ``(psi, y)`` plane, optionally with the domains Omega of gaits.

    Parameters
    ----------
    ax : matplotlib Axes
    field : callable or None
        ``field(y)`` (or ``field(psi, y)`` with ``depends_on_psi=True``) for an
        array ``y`` returns ``(2,) + y.shape`` (a vector field ``V``, in the
        lab frame ``(e1, e2)``) or ``y.shape`` (a scalar field, e.g. ``W``).
        For the external swimmer ``lambda y: swimoc.theory.external.velocity_field(p, y)``;
        for stored samples see :func:`field_from_samples`.  None draws the
        curves only.
    psi_range, y_range : (lo, hi)
        Window: horizontal ``psi`` (``phidot`` or ``alphadot``), vertical ``y``
        (``phi`` or ``alpha``).
    curves : sequence
        Gait curves: :class:`OmegaCurve`, ``(psi, y, label)`` tuples, or
        orbits (``OrbitData``/``OrbitResult``) whose ``(angle rate, angle)``
        curve is used.  Each is drawn by :func:`draw_omega`.
    n : int or (n_psi, n_y)
        Arrow grid of the quiver.
    component : {None, 0, 1, 'e1', 'e2', 'norm'}
        For a vector field, the scalar drawn as a colour map (``V.e1``,
        ``V.e2`` or ``|V|``); None: arrows only.  Ignored for scalar fields
        (always colour-mapped).
    ylabel : {'phi', 'alpha'} or str
        Vertical coordinate; 'phi'/'alpha' select the standard labels (and
        the matching ``psi`` label).  Any other string is used verbatim.
    xlabel : str, optional
        Overrides the horizontal label.
    quiver : bool, optional
        Draw arrows (default: True for vector fields).
    colorbar : bool
        Add a colour bar for the scalar colour map.
    field_label : str, optional
        Colour-bar label (default derived from ``component``).
    resolution : int
        Pixels per axis of the colour map and the Omega shading.
    style : PlotStyle
    arrows : int
        Orientation arrows per curve.
    legend : bool
        Legend of the labelled curves and of the winding-number shading.
    legend_loc : str
        Legend location.

    Returns
    -------
    MotilityMapArtists
    """
    p0, p1 = _check_range("psi_range", psi_range)
    y0, y1 = _check_range("y_range", y_range)
    res = int(resolution)
    image = contour = cbar = qv = None
    if field is not None:
        yg = np.linspace(y0, y1, res)
        pg = np.linspace(p0, p1, res if depends_on_psi else 2)
        PG, YG = np.meshgrid(pg, yg)
        vals = _evaluate(field, PG, YG, depends_on_psi)
        is_vector = vals.ndim == YG.ndim + 1
        scalar = None
        label = field_label
        if not is_vector:
            scalar = vals
            label = label or ""
        elif component is not None:
            if component == "norm":
                scalar = np.hypot(vals[0], vals[1])
                label = label or r"$|\mathbf{V}|$"
            elif component in _COMPONENTS:
                k = _COMPONENTS[component]
                scalar = vals[k]
                label = label or rf"$\mathbf{{V}}\cdot\mathbf{{e}}_{k + 1}$"
            else:
                raise ValueError(f"component must be None, 0, 1, 'e1', 'e2' or 'norm', got {component!r}")
        if scalar is not None:
            vmax = float(np.max(np.abs(scalar))) or 1.0
            if component == "norm":
                norm_kw = {"vmin": 0.0, "vmax": vmax}
                cmap = "Greys"
            else:
                norm_kw = {"norm": TwoSlopeNorm(vcenter=0.0, vmin=-vmax, vmax=vmax)}
                cmap = style.cmap
            image = ax.imshow(scalar, origin="lower", extent=(p0, p1, y0, y1), aspect="auto", cmap=cmap,
                              alpha=style.cmap_alpha, interpolation="bilinear", zorder=1, **norm_kw)
            if np.nanmin(scalar) < 0.0 < np.nanmax(scalar):
                contour = ax.contour(PG, YG, scalar, levels=[0.0], colors="0.25", linewidths=0.9,
                                     linestyles="--", zorder=2)
            if colorbar:
                cbar = ax.figure.colorbar(image, ax=ax, shrink=0.9, pad=0.02)
                cbar.solids.set(alpha=1.0)
                cbar.set_label(label)
                cbar.formatter.set_powerlimits((-2, 3))
                cbar.update_ticks()
        if quiver is None:
            quiver = is_vector
        if quiver:
            if not is_vector:
                raise ValueError("quiver=True needs a vector field")
            na, nb = _grid_counts(n)
            qa = np.linspace(p0, p1, na + 2)[1:-1]
            qb = np.linspace(y0, y1, nb + 2)[1:-1]
            QA, QB = np.meshgrid(qa, qb)
            V = _evaluate(field, QA, QB, depends_on_psi)
            big = float(np.max(np.hypot(V[0], V[1]))) or 1.0
            qv = ax.quiver(QA, QB, V[0] / big, V[1] / big, angles="uv", pivot="middle", color=style.quiver_color,
                           scale=1.15 * max(na, nb), width=0.0045, headwidth=3.5, zorder=4, alpha=0.85)
    omegas = []
    for i, c in enumerate(curves):
        oc = omega_curve(c)
        col = oc.color or style.colors[i % len(style.colors)]
        omegas.append(draw_omega(ax, oc, psi_range=(p0, p1), y_range=(y0, y1), resolution=res, color=col,
                                 style=style, arrows=arrows))
    ax.set_xlim(p0, p1)
    ax.set_ylim(y0, y1)
    if ylabel in ("phi", "alpha"):
        ax.set_ylabel(LABELS[ylabel])
        ax.set_xlabel(xlabel or LABELS[ylabel + "dot"])
    else:
        ax.set_ylabel(ylabel)
        if xlabel:
            ax.set_xlabel(xlabel)
    if legend and omegas:
        handles = [o.line for o in omegas if o.label]
        for sign, col, text in ((1, style.positive, r"$\Omega$, winding $+1$"),
                                (-1, style.negative, r"$\Omega$, winding $-1$")):
            if any(np.any(np.sign(o.winding) == sign) for o in omegas):
                handles.append(Patch(fc=col, alpha=style.omega_alpha, ec="none", label=text))
        ax.legend(handles=handles, loc=legend_loc, framealpha=0.9)
    return MotilityMapArtists(quiver=qv, image=image, zero_contour=contour, colorbar=cbar, omegas=tuple(omegas))
