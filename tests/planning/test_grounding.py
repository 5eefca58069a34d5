"""Grounding across searches (planning/grounding.py): a refinement's first state reads its
frame-filtered pools and their classes from what the planner derived for earlier states, so
what it costs does not grow with the number of parts - and the plans are the same as where
each pool is filtered and analysed instance by instance."""
from __future__ import annotations

import pytest
from domains import courier

from setplan.planning import frame as frame_module
from setplan.planning import grounding, plan, symmetry


def _crowd(n: int):
    """n parcels to carry from A to B and n interchangeable robots at A: each refinement's
    frame admits every robot, and the robots form one class."""
    return courier(parcels=tuple((f"p{k:02d}", "A", "B") for k in range(n)),
                   robots=tuple((f"r{k:02d}", "A") for k in range(n)))


def _counted(monkeypatch, n: int) -> tuple[int, int, list[str]]:
    """(frame tests, class judgements, plan labels) of planning `_crowd(n)`."""
    calls = {"admits": 0, "eligible": 0}
    admits, eligible = frame_module.Frame.admits, symmetry.SearchSymmetry._eligible

    def counted_admits(self, *args):
        calls["admits"] += 1
        return admits(self, *args)

    def counted_eligible(self, *args):
        calls["eligible"] += 1
        return eligible(self, *args)

    monkeypatch.setattr(frame_module.Frame, "admits", counted_admits)
    monkeypatch.setattr(symmetry.SearchSymmetry, "_eligible", counted_eligible)
    result = plan(_crowd(n))
    assert result.success and result.plan_length == 3 * n
    monkeypatch.undo()
    return calls["admits"], calls["eligible"], [s.label() for s in result.plan]


def test_a_refinements_first_state_costs_the_same_for_any_number_of_parts(monkeypatch):
    admits20, eligible20, _ = _counted(monkeypatch, 20)
    admits40, eligible40, _ = _counted(monkeypatch, 40)
    # twice the parts, twice the refinements; a first state that tested every robot and
    # judged every robot's class would make it four times (before: 2806 -> 9646 tests)
    assert admits40 <= 2.2 * admits20
    assert eligible40 <= 2.2 * eligible20


@pytest.mark.parametrize("n", [3, 12, 20])
def test_the_plans_are_those_of_pools_filtered_and_analysed_one_by_one(monkeypatch, n):
    monkeypatch.setattr(grounding, "_INDEXED", 0)
    monkeypatch.setattr(symmetry, "_SMALL", 0)
    derived = [s.label() for s in plan(_crowd(n)).plan]
    monkeypatch.setattr(grounding, "_INDEXED", 10**9)
    monkeypatch.setattr(symmetry, "_SMALL", 10**9)
    one_by_one = [s.label() for s in plan(_crowd(n)).plan]
    assert derived == one_by_one
