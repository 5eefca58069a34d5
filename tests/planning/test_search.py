"""One level's forward search: A* optimality, GBFS validity, duplicates, limits, forbidden steps,
the partial-order reduction of independent items, incremental goal count."""
from __future__ import annotations

from dataclasses import replace

import pytest
from domains import courier, workshop

from setplan import Composite, FiniteSet, OutputRole, State
from setplan.operators import Outcome
from setplan.planning import Limits, search
from setplan.planning.heuristics import blind, goal_count
from setplan.planning.reduction import Reduction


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


def test_ucs_is_astar_with_a_zero_heuristic():
    domain = courier()
    ops, is_goal, h = level1(domain)
    res = search(domain.initial, ops, is_goal, h, "ucs")
    assert res.found and len(res.steps) == 7


@pytest.mark.parametrize("items", [2, 3, 8])
@pytest.mark.parametrize("algorithm", ["astar", "gbfs", "ucs"])
def test_independent_items_do_not_multiply_the_search(items, algorithm):
    domain = workshop(items)
    ops = domain.operators_at("L0")
    h = goal_count(domain.goal, domain.goal_holds)
    reduction = Reduction.build(domain.initial, ops, domain.goal)
    assert reduction is not None and len(set(reduction.group_of.values())) == items
    res = search(domain.initial, ops, domain.goal_holds, h, algorithm, reduction=reduction)
    assert res.found and len(res.steps) == 3 * items          # shortest: three stages each
    assert res.expansions <= 4 * items
    # the items are done one after another: the reduction fixes an order, it does not interleave
    order = [s.step.binding["item"].id for s in res.steps]
    assert order == sorted(order)


def test_without_the_reduction_the_interleavings_multiply():
    domain = workshop(4)
    ops = domain.operators_at("L0")
    res = search(domain.initial, ops, domain.goal_holds, goal_count(domain.goal, domain.goal_holds), "astar")
    assert res.found and len(res.steps) == 12 and res.expansions > 100


def test_reduction_applies_only_to_independent_groups():
    # a robot binds with every parcel: one group, nothing to reduce
    domain = courier()
    assert Reduction.build(domain.initial, domain.operators_at("L1"), domain.goal) is None
    # a goal without identities couples the groups
    domain = workshop(3)
    anonymous = [Composite("Item", {"stage": FiniteSet("Symbol", ["packed"])})]
    assert Reduction.build(domain.initial, domain.operators_at("L0"), anonymous) is None


def test_a_step_that_touches_another_group_ends_the_reduction():
    domain = workshop(2)
    cut = next(op for op in domain.operators_at("L0") if op.name == "cut")

    def sneaky(b, ctx):          # claims independence, but also packs the other item
        other = next(i for i in ctx.state if i.id != b["item"].id)
        return Outcome({"item": b["item"].with_roles(stage="cut"), "other": other.with_roles(stage="packed")})
    bad = replace(cut, implementation=sneaky,
                  outputs=cut.outputs + (OutputRole("other", Composite("Item")),))
    ops = [bad] + [op for op in domain.operators_at("L0") if op.name != "cut"]
    red = Reduction.build(domain.initial, ops, domain.goal)
    h = goal_count(domain.goal, domain.goal_holds)
    res = search(domain.initial, ops, domain.goal_holds, h, "astar", reduction=red)
    assert res.found                                  # repeated without the reduction
    assert domain.goal_holds(res.steps[-1].state)


def test_goal_count_updates_match_full_evaluation():
    domain = workshop(3)
    ops = domain.operators_at("L0")
    h = goal_count(domain.goal, domain.goal_holds)
    fresh = goal_count(domain.goal, domain.goal_holds)
    res = search(domain.initial, ops, domain.goal_holds, h, "astar")
    for s in res.steps:
        assert h(s.state) == fresh(s.state)
    assert fresh(res.steps[-1].state) == 0


def test_astar_applies_only_the_successors_it_reaches():
    # five items, one step each: every node has a child per item left, and A* goes straight
    # down the first one it reaches: 5 applied (eagerly, all 15 would run); the steps are
    # generated lazily too, one queue entry per node and operator: 5 generated, not 15
    domain = workshop(5)
    start = State([i.with_roles(stage="painted") for i in domain.initial])
    applied = []
    ops = []
    for op in domain.operators_at("L0"):
        def counted(b, ctx, _impl=op.implementation):
            applied.append(b["item"].id)
            return _impl(b, ctx)
        ops.append(replace(op, implementation=counted))
    h = goal_count(domain.goal, domain.goal_holds)
    res = search(start, ops, domain.goal_holds, h, "astar")
    assert res.found and len(res.steps) == 5 and res.generated == 5
    assert len(applied) == 5
    applied.clear()
    res = search(start, ops, domain.goal_holds, h, "gbfs")
    assert res.found and len(applied) == res.generated == 15    # greedy search evaluates every child


def test_focus_expands_the_part_of_the_first_unmet_goal():
    from setplan.planning.reduction import Focus
    domain = courier(parcels=(("p1", "A", "B"), ("p2", "C", "D")), robots=(("r1", "A"), ("r2", "C")),
                     rooms=("A", "B", "C", "D"))
    ops = domain.operators_at("L1")
    focus = Focus.build(domain.goal)
    candidates = [(op, step, True) for op in ops for step in op.ground(domain.initial)]
    chosen, parts = focus.select(domain.initial, candidates)
    assert parts == 2                                   # r1 with p1, r2 with p2
    assert {i.id for _, s, _ in chosen for i in s.binding.values()} == {"r1", "p1"}
    h = goal_count(domain.goal, domain.goal_holds)
    focused = search(domain.initial, ops, domain.goal_holds, h, "astar", focus=focus)
    plain = search(domain.initial, ops, domain.goal_holds, h, "astar")
    assert focused.found and len(focused.steps) == len(plain.steps) == 6
    assert focused.expansions < plain.expansions
    assert domain.goal_holds(focused.steps[-1].state)
