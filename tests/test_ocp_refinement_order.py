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
