"""The controllability/noise budget of steering under Brownian noise: measured numbers, not a model fit.

Three ingredients decide whether a feedback law can bring the swimmer within
``tol`` of a target:

* **heading control vs rotational diffusion.**  The largest turn per cycle
  ``u`` of a gait library against the heading's random walk ``sqrt(2 D_r n)``:
  control wins only after ``n_h = 2 D_r / u^2`` cycles.  Below that the heading
  is effectively uncontrolled, and the lateral position error it causes over
  ``n`` cycles of travel at speed ``v`` has the standard deviation
  ``v sqrt(2 D_r n^3 / 3)`` (integrated random walk).
* **translational diffusion on the final approach.**  Over the last ``r`` of
  the approach the lateral spread is ``sqrt(2 D_t r / v)``.
* **the instantaneous direction cone.**  The half-width of the directions of
  travel a library offers (in the frame that stays continuous across a gait
  change) gives a lateral speed ``v sin(cone)`` with no turn.

:func:`noise_budget` evaluates these for a library and a distance;
:func:`alpha_jump_artefact` measures by the full model how much of the
direction change of an offset gait is an artefact of a jump of the joint angle;
:func:`surrogate_rates` measures success rates of the pursuit law on the cheap
cycle-map plant over many seeds, with each noise switched on alone.
"""

from __future__ import annotations

import math

import numpy as np

from swimoc.gaits.base import Gait
from swimoc.planning.execute import Noise
from swimoc.planning.library import GaitLibrary

__all__ = ["noise_budget", "alpha_jump_artefact", "surrogate_rates"]


class _OffsetRamp(Gait):
    """One-period transition ``O (3 t^2 - 2 t^3) + A sin 2 pi t`` (t in [0, 1)): not a periodic gait.

    Played for exactly one period after ``A sin 2 pi t`` and before
    ``O + A sin 2 pi t``, it keeps alpha and its rate continuous.  Its ``spec``
    names it but does not parse (a transition, not a SPEC gait).
    """

    def __init__(self, offset: float, amplitude: float) -> None:
        self.offset, self.amplitude = float(offset), float(amplitude)

    def _eval(self, t, derivative):
        w = 2.0 * math.pi
        ramp = (3 * t**2 - 2 * t**3, 6 * t - 6 * t**2, 6 - 12 * t, -12 + 0 * t)[derivative]
        sine = (np.sin(w * t), w * np.cos(w * t), -w**2 * np.sin(w * t), -w**3 * np.cos(w * t))[derivative]
        return self.offset * ramp + self.amplitude * sine

    def to_dict(self) -> dict:
        """``{'kind': 'offset-ramp', 'offset': O, 'amplitude': A}``."""
        return {"kind": "offset-ramp", "offset": self.offset, "amplitude": self.amplitude}

    def spec(self) -> str:
        """A label (not parseable by :func:`~swimoc.gaits.parse_gait_spec`)."""
        return f"offset-ramp:offset={self.offset!r},amplitude={self.amplitude!r}"


def noise_budget(lib: GaitLibrary, noise: Noise, distance: float, tol: float = 0.05,
                 final: float = 0.3) -> dict:
    """Budget numbers for a target at ``distance`` (L): see the module docstring.

    Parameters
    ----------
    lib : GaitLibrary
    noise : Noise
    distance : float
        Straight-line distance to the target [L].
    tol : float
        Success radius [L].
    final : float
        Length of the final approach [L] whose translational spread is reported.

    Returns
    -------
    dict
        ``speed`` (cruise, L/cycle), ``turn_rate`` (rad/cycle), ``cone`` (rad),
        ``travel_cycles``, ``heading_control_cycles`` (2 D_r / u^2),
        ``heading_std_travel`` (sqrt(2 D_r n)), ``turn_travel`` (u n),
        ``lateral_std_heading`` (v sqrt(2 D_r n^3 / 3)), ``lateral_std_translation``
        (sqrt(2 D_t n)), ``final_lateral_std`` (translation over the last ``final`` L),
        ``cone_lateral_final`` (v sin(cone) over the same cycles), ``tol``.
    """
    v = float(lib.speed[lib.cruise])
    u = lib.turn_rate
    n = float(distance) / v
    nf = float(final) / v
    return {"speed": v, "turn_rate": u, "cone": lib.cone, "travel_cycles": n,
            "heading_control_cycles": 2.0 * noise.D_r / u**2 if u > 0 else math.inf,
            "heading_std_travel": math.sqrt(2.0 * noise.D_r * n), "turn_travel": u * n,
            "lateral_std_heading": v * math.sqrt(2.0 * noise.D_r * n**3 / 3.0),
            "lateral_std_translation": math.sqrt(2.0 * noise.D_t * n),
            "final": float(final), "final_lateral_std": math.sqrt(2.0 * noise.D_t * nf),
            "cone_lateral_final": v * math.sin(lib.cone) * nf, "tol": float(tol)}


def alpha_jump_artefact(params, amplitude: float = 0.7, offset: float = 0.4, cycles: int = 30,
                        steps_per_period: int = 32) -> dict:
    """Direction change from ``A sin 2 pi t`` to ``O + A sin 2 pi t``: joint-angle jump vs smooth ramp.

    Both start from ``cycles`` periods of ``A sin 2 pi t``.  'jump' then plays
    ``O + A sin 2 pi t`` at once (alpha jumps by O at the switch; the time
    stepper, restarted from the old tail state, integrates no impulsive torque);
    'ramp' inserts one period ``O (3 t^2 - 2 t^3) + A sin 2 pi t`` first (alpha
    and its rate continuous).  Returns the change of the direction of travel
    [deg] (over the last ``cycles - 5`` periods of each gait) and the heading
    change during the ramp.
    """
    from swimoc.gaits import Sinusoid
    from swimoc.planning.cyclemap import make_model
    from swimoc.solvers import simulate

    model = make_model("internal", params)
    nodes = model.nodes

    def chain(segments):
        c, X, ph, dirs, turns = None, np.zeros(2), 0.0, [], []
        for g, n in segments:
            tr = simulate(model, g, periods=n, steps_per_period=steps_per_period, c0=c).trajectory
            c = np.asarray(tr.x[:nodes, -1], dtype=float)
            phi = ph + np.asarray(tr.outputs["phi"], dtype=float)
            R = np.array([[math.cos(ph), -math.sin(ph)], [math.sin(ph), math.cos(ph)]])
            Q = X[:, None] + R @ np.vstack([tr["Qx"], tr["Qy"]])
            i0 = 5 * steps_per_period if n > 5 else 0
            d = Q[:, -1] - Q[:, i0]
            dirs.append(math.degrees(math.atan2(d[1], d[0])))
            turns.append(float(phi[-1] - phi[0]))
            X, ph = Q[:, -1], float(phi[-1])
        return dirs, turns

    base, new = Sinusoid(amplitude), Sinusoid(amplitude, offset=offset)
    dj, _ = chain([(base, cycles), (new, cycles)])
    dr, tr = chain([(base, cycles), (_OffsetRamp(offset, amplitude), 1), (new, cycles)])

    def wrap(a):
        return (a + 180.0) % 360.0 - 180.0

    return {"amplitude": amplitude, "offset": offset, "cycles": cycles,
            "direction_change_jump_deg": wrap(dj[1] - dj[0]), "direction_change_ramp_deg": wrap(dr[2] - dr[0]),
            "heading_change_during_ramp": tr[1]}


def surrogate_rates(lib: GaitLibrary, params, target, noise: Noise, seeds=range(100), tol: float = 0.05,
                    options=None) -> dict:
    """Success rates of :func:`~swimoc.planning.feedback.pursuit` on :func:`~swimoc.planning.feedback.cycle_map_plant`.

    For the full noise, rotational diffusion alone and translational diffusion
    alone (same seeds): ``{'both': rate, 'rotational_only': .., 'translational_only': ..,
    'seeds': n, 'cycles_median': {...}}``.  The cheap plant has one noise step
    per period and no gait-change transients (stated in its docstring).
    """
    from swimoc.planning.feedback import cycle_map_plant, pursuit

    out = {"seeds": len(list(seeds)), "cycles_median": {}}
    for label, nz in (("both", noise), ("rotational_only", Noise(noise.D_r, 0.0)),
                      ("translational_only", Noise(0.0, noise.D_t))):
        runs = [pursuit(lib, params, target, nz, int(s), tol, options, plant=cycle_map_plant(lib, nz))
                for s in seeds]
        out[label] = float(np.mean([r.success for r in runs]))
        out["cycles_median"][label] = float(np.median([r.cycles for r in runs]))
    return out
