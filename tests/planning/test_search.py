"""One level's forward search: A* optimality, GBFS validity, duplicates, limits, forbidden steps."""
from __future__ import annotations

import pytest
from domains import courier

from setplan.planning import Limits, search
from setplan.planning.heuristics import blind, goal_count


def level1(domain):
    ops = domain.operators_at("L1")
    return ops, domain.goal_holds, goal_count(domain.goal, domain.goal_holds)


@pytest.mark.parametrize("heuristic", [goal_count, blind])
def test_astar_is_optimal_on_the_flat_level(heuristic):
    domain = courier()
    ops, is_goal, _ = level1(domain)
    res = search(domain.initial, ops, is_goal, heuristic(domain.goal, is_goal), "astar")
    assert res.found and len(res.steps) == 7
    assert is_goal(res.steps[-1].state)


def test_gbfs_returns_a_valid_plan():
    domain = courier()
    ops, is_goal, h = level1(domain)
    res = search(domain.initial, ops, is_goal, h, "gbfs")
    assert res.found and len(res.steps) >= 7 and is_goal(res.steps[-1].state)
    assert res.expansions > 0 and res.generated >= res.expansions


def test_limits_and_exhaustion():
    domain = courier()
    ops, is_goal, h = level1(domain)
    res = search(domain.initial, ops, is_goal, h, "astar", Limits(max_expansions=2))
    assert res.status == "limit" and res.reason.startswith("no plan within limits") and res.expansions == 2
    res = search(domain.initial, ops, is_goal, h, "astar", Limits(max_depth=3))
    # the depth bound cut the search: a limit, not a proof that no plan exists
    assert res.status == "limit" and res.reason == "no plan within limits: depth 3"
    res = search(domain.initial, [], is_goal, h)
    assert res.status == "exhausted" and res.steps == []


def test_duplicate_detection_keeps_the_search_finite():
    domain = courier(parcels=(("p1", "A", "A"),), rooms=("A", "B"))
    ops, _, h = level1(domain)
    res = search(domain.initial, ops, lambda s: False, lambda s: 0.0, "astar")
    # robot in A or B, empty-handed or holding p1 (which is then in the robot or in a room)
    assert res.status == "exhausted" and res.expansions == 6


def test_forbidden_steps_are_not_taken():
    domain = courier(parcels=(("p1", "A", "B"),))
    ops, is_goal, h = level1(domain)
    first = search(domain.initial, ops, is_goal, h, "astar")
    assert [s.step.operator.name for s in first.steps] == ["pick", "move", "drop"]
    banned = {(hash(domain.initial), first.steps[0].step.key())}
    res = search(domain.initial, ops, is_goal, h, "astar", forbidden=banned)
    assert not res.found        # the only robot cannot pick p1 from the start and must not return there


def test_unknown_algorithm():
    with pytest.raises(ValueError, match="unknown search algorithm"):
        search(courier().initial, [], lambda s: True, lambda s: 0, "dfs")
