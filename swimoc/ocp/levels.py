"""The NLPs of a phase-transcription search, one per resolution, and the grading of their meshes.

:class:`Levels` builds each :class:`~swimoc.ocp.phase_nlp.PhaseNLP` once per (modes, intervals per phase,
phases) and shares the interval kernels between them; :func:`grading_for` grades a phase's intervals so
that the first one after a switch resolves the tail's relaxation.
"""

from __future__ import annotations

from dataclasses import replace

from swimoc.ocp.formulation import Formulation
from swimoc.ocp.phase_nlp import PhaseNLP, Scales

__all__ = ["Levels", "grading_for", "FIRST_INTERVAL"]


class Levels:
    """NLPs per resolution (built once per problem and resolution)."""

    def __init__(self, problem, method, ref_samples: dict, c_scale: float) -> None:
        self.problem, self.method, self.ref, self.c_scale = problem, method, ref_samples, c_scale
        self.cache: dict = {}
        self.kernels: dict = {}  # interval kernels shared by the levels' NLPs (swimoc.ocp.assembly.Kernel)
        self.screen_max = method.strokes

    def nlp(self, modes: int, per_phase: int, phases: int, max_iter: int | None = None,
            grading: float | None = None) -> PhaseNLP:
        """The NLP at a resolution, graded for phases of a half stroke of the family the phase count
        stands for, or with the given ``grading``; ``max_iter``: with that IPOPT iteration cap (the
        screening's)."""
        key = (modes, per_phase, phases) + ((int(max_iter),) if max_iter is not None else ()) \
            + ((float(grading),) if grading is not None else ())
        if key not in self.cache:
            if (modes, "form") not in self.cache:
                self.cache[(modes, "form")] = Formulation.build(self.problem, self.method.formulation, modes)
            form = self.cache[(modes, "form")]
            scales = Scales.from_samples(form, self.ref, self.c_scale)
            m = self.method
            strokes = phases // (4 if m.transitions and phases % 4 == 0 and phases > 2 * self.screen_max else 2)
            g = grading_for(1.0 / (2 * max(strokes, 1)), per_phase, m.grading) if grading is None else float(grading)
            ipopt = m.ipopt if max_iter is None else replace(m.ipopt, max_iter=int(max_iter))
            self.cache[key] = PhaseNLP(self.problem, form, phases, per_phase, m.degree, g, scales, ipopt,
                                       phase_controls=m.phase_controls(self.problem), kernels=self.kernels)
        return self.cache[key]


#: First interval after a switch, in periods, at 6 intervals per phase (scaled by 6 / per_phase): resolves
#: the tail's relaxation (eps / lambda_1 ~ 0.03 at eps = 0.4) whatever the phase's length.
FIRST_INTERVAL = 0.004


def grading_for(phase: float, per_phase: int, minimum: float) -> float:
    """Grading ratio g with first interval ``FIRST_INTERVAL * 6 / per_phase`` in a phase of length ``phase``."""
    f0 = min(FIRST_INTERVAL * 6.0 / per_phase / phase, 1.0 / per_phase)
    if per_phase == 1 or f0 >= 1.0 / per_phase:
        return max(minimum, 1.0)
    lo, hi = 1.0 + 1e-9, 8.0
    for _ in range(60):  # bisection on f0(g) = (g - 1) / (g**m - 1), decreasing in g
        mid = 0.5 * (lo + hi)
        if (mid - 1.0) / (mid**per_phase - 1.0) > f0:
            lo = mid
        else:
            hi = mid
    return float(min(max(0.5 * (lo + hi), minimum), 4.0))
