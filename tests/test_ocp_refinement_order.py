"""The search refines the chosen screened optima, and when every one of them fails to refine, the next
screened optima in rank order until one refines (swimoc.ocp.search._refinement_order).  Found on the
nonlinear-tail thrust OCP of the benchmark (eps = 10): the two-stroke families' fine NLPs diverge, the
one-stroke family's refines; the search used to return a failure."""

from __future__ import annotations

from types import SimpleNamespace

from swimoc.ocp.search import _refinement_order


def _run(chosen, backups, succeeds):
    fine, order = [], []
    for c in _refinement_order(chosen, backups, fine):
        order.append(c)
        fine.append(SimpleNamespace(success=c in succeeds))
    return order


def test_backups_only_while_nothing_refined():
    assert _run(["a", "b"], ["c", "d"], {"a"}) == ["a", "b"]  # a chosen one refined: no backups
    assert _run(["a", "b"], ["c", "d"], {"b"}) == ["a", "b"]
    assert _run(["a"], ["c", "d", "e"], {"d"}) == ["a", "c", "d"]  # first backup that refines ends it
    assert _run(["a"], ["c", "d"], set()) == ["a", "c", "d"]  # all fail: every one tried, then failure
    assert _run([], ["c"], set()) == ["c"]


def test_a_fine_solve_stopped_at_the_iteration_cap_is_resumed_warm():
    """A refinement that stops at IPOPT's iteration cap is resumed once from its last iterate, warm (found on
    the optimal-gain atlas: the best family's fine solve stopped at 314 iterations, nearly converged, and the
    backup family won with half its objective); any other outcome is kept as it is."""
    import numpy as np

    from swimoc.ocp.resume import RESUMED_STATUSES, resumed as _resumed
    from swimoc.ocp.transcription import RawSolution

    def raw(status, w, its, wall):
        return RawSolution(w=np.asarray(w, float), f=0.0, g=np.zeros(0), success=status == "Solve_Succeeded",
                           return_status=status, iterations=its, wall_s=wall, max_violation=0.0)

    calls = []

    class NLP:
        def solve(self, w0, scale, min_thrust, tie_break, warm=False):
            calls.append((np.asarray(w0).tolist(), scale, min_thrust, tie_break, warm))
            return raw("Solve_Succeeded", [2.0], 49, 0.5)

    assert "Maximum_Iterations_Exceeded" in RESUMED_STATUSES
    out = _resumed(NLP(), raw("Maximum_Iterations_Exceeded", [1.0], 300, 2.0), 3.0, 1.0, 0.0)
    assert calls == [([1.0], 3.0, 1.0, 0.0, True)]  # from the last iterate, warm, the same parameters
    assert out.success and out.w.tolist() == [2.0] and out.iterations == 349 and out.wall_s == 2.5
    for status in ("Solve_Succeeded", "Infeasible_Problem_Detected", "Restoration_Failed"):
        calls.clear()
        r = raw(status, [1.0], 10, 1.0)
        assert _resumed(NLP(), r, 3.0, 1.0, 0.0) is r and not calls
    # a diverging run (infeasible last iterate) is not resumed
    r = RawSolution(w=np.ones(1), f=0.0, g=np.zeros(0), success=False, return_status="Maximum_Iterations_Exceeded",
                    iterations=600, wall_s=9.0, max_violation=0.3)
    assert _resumed(NLP(), r, 3.0, 1.0, 0.0) is r and not calls
