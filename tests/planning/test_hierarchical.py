"""The hierarchical planner on domains with known answers."""
from __future__ import annotations

import json

import pytest
from domains import courier, courier_heuristic, routes, workshop

from setplan import Composite
from setplan.planning import Limits, plan, validate_plan, validate_tree


@pytest.mark.parametrize("algorithm", ["astar", "gbfs"])
def test_courier(algorithm):
    domain = courier()
    result = plan(domain, algorithm=algorithm, heuristic=courier_heuristic)
    assert result.success, result.reason
    assert validate_plan(domain, result.plan) and validate_tree(result)
    assert result.levels["L0"].steps == 2
    assert {"pick", "drop"} <= {s.operator.name for s in result.plan}
    if algorithm == "astar":
        assert result.levels["L1"].steps == 7 and result.plan_length == 7
        assert result.backtracks == 0
    assert result.bottom_level == "L1" and result.levels["L0"].searches == 1
    assert result.levels["L1"].searches >= 2 and result.levels["L1"].expansions > 0
    data = json.loads(json.dumps(result.to_json(valid=True)))
    assert data["plan_length"] == result.plan_length and data["plan"][0]["level"] == "L1"
    assert set(data["levels"]["L1"]) == {"steps", "searches", "expansions", "generated", "backtracks", "time_s", "reused"}
    assert [n["operator"] for n in data["tree"] if "operator" in n] == ["deliver", "deliver"]


def test_courier_two_robots_astar_lengths():
    domain = courier(parcels=(("p1", "A", "B"),), robots=(("r1", "C"), ("r2", "A")))
    result = plan(domain, algorithm="astar")
    assert result.success and result.levels["L0"].steps == 1
    assert result.plan_length == 3                 # r2 picks, moves, drops
    assert {s.binding["robot"].id for s in result.plan} == {"r2"}


@pytest.mark.parametrize("algorithm", ["astar", "gbfs"])
def test_backtracking_finds_the_second_abstract_plan(algorithm):
    domain = routes()
    result = plan(domain, algorithm=algorithm)
    assert result.success, result.reason
    assert result.levels["L0"].backtracks >= 1 and result.backtracks >= 1
    assert [n.step.operator.name for n in result.tree if n.step] == ["go-south"]
    failed = [f for n in result.tree for f in n.failed]
    assert failed and failed[0].step.startswith("go-north") and failed[0].level == "L0"
    assert "L1: no plan" in failed[0].reason
    assert result.levels["L0"].steps == 1 and result.levels["L0"].searches == 2
    if algorithm == "astar":
        assert result.levels["L1"].steps == 2
    assert validate_plan(domain, result.plan) and validate_tree(result)
    tree = result.to_json()["tree"]
    assert tree[0]["failed"][0]["step"].startswith("go-north")


def test_limits_end_with_no_plan_within_limits():
    result = plan(courier(), limits=Limits(max_expansions=1))
    assert result.status == "limit" and not result.success
    assert "no plan within limits" in result.reason
    # a wall-clock bound is the caller's timeout: its own status and message, never "limit"
    result = plan(courier(), limits=Limits(max_time_s=0.0))
    assert result.status == "timeout" and "timeout" in result.reason and not result.success


def test_success_does_not_depend_on_the_clock():
    # no wall-clock bound by default: the same input gives the same plan under any load
    assert Limits().max_time_s is None
    first, second = plan(courier()), plan(courier())
    assert first.success and [s.key() for s in first.plan] == [s.key() for s in second.plan]
    assert first.to_json()["planning_cpu_s"] >= 0.0


def test_unreachable_goal_names_the_goal_concept():
    domain = courier()
    domain.goal = domain.goal + [Composite("Trophy", name="gold trophy")]
    result = plan(domain)
    assert result.status == "unreachable" and not result.success
    assert "gold trophy" in result.reason and "'Trophy'" in result.reason


def test_goal_already_met_gives_an_empty_plan():
    result = plan(courier(parcels=(("p1", "B", "B"),)))
    assert result.success and result.plan == []


def test_goal_count_gbfs_refinements_respect_the_refinement_relation():
    # the frame keeps a sub-plan off the parcels its abstract step did not bind
    result = plan(courier(), algorithm="gbfs")
    assert result.success
    assert validate_tree(result).valid, validate_tree(result).problem
    # without it, greedy sub-plans move other parcels, which the validator rejects
    loose = plan(courier(), algorithm="gbfs", frame=False)
    assert not (loose.success and validate_tree(loose).valid)


@pytest.mark.parametrize("items", [1, 2, 8])
@pytest.mark.parametrize("algorithm", ["astar", "ucs"])
def test_independent_items_plan_linearly_on_both_levels(items, algorithm):
    domain = workshop(items)
    result = plan(domain, algorithm=algorithm)
    assert result.success, result.reason
    assert result.levels["L0"].steps == 3 * items and result.plan_length == 6 * items
    assert result.levels["L0"].expansions <= 20 * items
    assert validate_plan(domain, result.plan) and validate_tree(result)


def test_a_failed_refinement_is_never_retried_in_the_same_situation():
    # without the reduction, greedy sub-plans wander over other items and break the next
    # abstract step: every failure must be a new (situation, step) pair
    result = plan(workshop(3), algorithm="gbfs", reduction=False, reuse=False, frame=False)
    failed = [f for n in result.tree for f in n.failed]
    pairs = [(f.situation, f.step) for f in failed]
    assert failed and len(pairs) == len(set(pairs))


def test_registered_heuristics_are_used_by_name():
    domain = courier()
    calls = []

    def factory(goal, goal_holds):
        calls.append(goal)
        return courier_heuristic(goal, goal_holds)
    domain.heuristics = {"courier": factory}
    result = plan(domain, heuristic="courier")
    assert result.success and calls
    with pytest.raises(ValueError, match="unknown heuristic 'nope'.*registered: \\['courier'\\]"):
        plan(domain, heuristic="nope")
    with pytest.raises(ValueError, match="unknown search algorithm"):
        plan(domain, algorithm="dfs")


def test_refinements_are_reused_where_they_fit_and_plans_stay_the_same():
    reused = plan(workshop(3), algorithm="astar", reduction=False, frame=False)
    searched = plan(workshop(3), algorithm="astar", reduction=False, reuse=False, frame=False)
    assert reused.success and searched.success
    assert reused.plan_length == searched.plan_length == 18
    assert reused.levels["L1"].reused > 0 and searched.levels["L1"].reused == 0
    assert reused.levels["L1"].generated < searched.levels["L1"].generated
    assert validate_plan(workshop(3), reused.plan) and validate_tree(reused)


def test_a_remembered_refinement_that_does_not_fit_is_searched_again():
    # after p1, the robot stands in B: the remembered pick in A does not apply to p2
    result = plan(courier(), heuristic=courier_heuristic)
    assert result.success and result.levels["L1"].reused == 0 and result.plan_length == 7
    assert validate_plan(courier(), result.plan) and validate_tree(result)


def test_uniform_cost_never_reuses():
    result = plan(workshop(3), algorithm="ucs", reduction=False)
    assert result.success and result.levels["L1"].reused == 0


def _trails_domain():
    """L0 `go` A-B-D or A-C-D; on L1 the path B-D does not exist, so the first abstract plan
    is thrown away after its first step was refined (with trajectories in its info)."""
    from domains import SYM, _bases

    from setplan import Domain, FiniteSet, InputRole, Instance, Operator, OutputRole, State
    from setplan.operators import Outcome
    robot = Composite("Robot", {"at": SYM}, name="robot")
    l0 = {"A": ("B", "C"), "B": ("D",), "C": ("D",)}
    l1 = {"A": ("B", "C"), "C": ("D",)}

    def go(b, ctx):
        return {"robot": b["robot"].with_roles(at=ctx.params["to"])}

    def walk(b, ctx):
        to = ctx.params["to"]
        return Outcome({"robot": b["robot"].with_roles(at=to)}, (),
                       {"trajectories": [{"arm": "legs", "phase": f"walk to {to}", "q": [[0.0], [1.0]]}]})

    ops = [Operator("go", "L0", (InputRole("robot", robot),), (OutputRole("robot", robot),), go,
                    parameters=lambda b, s: [{"to": n} for n in l0.get(b["robot"]["at"], ())]),
           Operator("walk", "L1", (InputRole("robot", robot),), (OutputRole("robot", robot),), walk,
                    parameters=lambda b, s: [{"to": n} for n in l1.get(b["robot"]["at"], ())])]
    goal = [Composite("Robot", {"at": FiniteSet("Symbol", ["D"])}, ids=["r"], name="r at D")]
    return Domain("trails", _bases("Robot"), ["L0", "L1"], ops,
                  State([Instance("Robot", "r", {"at": "A"})]), goal)


def test_a_thrown_away_plan_keeps_its_steps_and_phases_but_not_its_trajectories():
    """A failed refinement's partial plan is kept for the record, without the motions (at
    60 parts one copy per failure made gigabytes); the plan that succeeded keeps them all."""
    result = plan(_trails_domain(), algorithm="astar", reuse=False)
    assert result.success, result.reason
    data = result.to_json()
    failed = [f for n in data["tree"] for f in n["failed"]]
    assert failed and failed[0]["step"].startswith("go(") and "L1: no plan" in failed[0]["reason"]
    partial = failed[0]["partial"]
    assert partial and partial[0]["step"].startswith("go(")
    thrown = partial[0]["children"]
    assert thrown and all("trajectories" not in n for n in thrown)
    assert thrown[0]["phases"] == ["legs:walk to B"]
    kept = [c for n in data["tree"] for c in n["children"]]
    # each trajectory once in the file: in the flat plan, which the kept nodes refer to
    assert kept and [n["trajectories_at"] for n in kept] == [0, 1]
    assert all("trajectories" not in n for n in kept)
    assert [t["phase"] for s in data["plan"] for t in s["trajectories"]] == ["walk to C", "walk to D"]


def _detour_domain():
    """L0 `go` A-B, then B-D by the north corridor or B-E-D by the south; on L1 the north
    corridor does not exist, so the first abstract plan fails at its second step and the
    second one starts with the same first step in the same state."""
    from domains import SYM, _bases

    from setplan import Domain, FiniteSet, InputRole, Instance, Operator, OutputRole, State
    robot = Composite("Robot", {"at": SYM, "via": SYM}, name="robot")
    l0 = {"A": {"B": "start"}, "B": {"D": "north", "E": "south"}, "E": {"D": "south"}}
    l1 = {"A": {"B": "start"}, "B": {"E": "south"}, "E": {"D": "south"}}

    def move(b, ctx):
        return {"robot": b["robot"].with_roles(at=ctx.params["to"], via=ctx.params["via"])}

    ops = [Operator(name, level, (InputRole("robot", robot),), (OutputRole("robot", robot),), move,
                    parameters=lambda b, s, g=graph: [{"to": n, "via": v}
                                                      for n, v in g.get(b["robot"]["at"], {}).items()])
           for name, level, graph in (("go", "L0", l0), ("walk", "L1", l1))]
    goal = [Composite("Robot", {"at": FiniteSet("Symbol", ["D"])}, ids=["r"], name="r at D")]
    return Domain("detour", _bases("Robot"), ["L0", "L1"], ops,
                  State([Instance("Robot", "r", {"at": "A", "via": "none"})]), goal)


@pytest.mark.parametrize("reuse, searches", [(True, 4), (False, 5)])
def test_a_re_plan_takes_the_refinements_it_found_before_in_the_same_states(reuse, searches):
    """After go(B->D) fails on L1, the second abstract plan begins with go(A->B) from the
    same state: with reuse its refinement is the one found before (no search); --no-reuse
    searches it again, as the paper's experiment counts."""
    result = plan(_detour_domain(), algorithm="astar", reuse=reuse)
    assert result.success, result.reason
    assert [n.step.params["to"] for n in result.tree if n.step] == ["B", "E", "D"]
    assert result.levels["L0"].backtracks == 1
    assert result.levels["L1"].searches == searches
    assert [s.params["to"] for s in result.plan] == ["B", "E", "D"]
    assert validate_plan(_detour_domain(), result.plan) and validate_tree(result)


def test_a_goal_closing_step_that_fails_is_backtracked():
    # finish_a refines on L1 (it paints blue) and the goal cannot be closed after it: the
    # last step is banned where it was taken and the plan repaired with finish_b
    from domains import painter
    domain = painter()
    result = plan(domain)
    assert result.success, result.reason
    assert [s.operator.name for s in result.plan] == ["finish_b"]
    assert result.levels["L0"].backtracks == 1
    assert validate_plan(domain, result.plan) and validate_tree(result)
    failed = result.to_json()["tree"][0]["failed"]
    assert failed and failed[0]["step"].startswith("finish_a") and "close the goal" in failed[0]["reason"]


def test_a_failed_refinement_is_repaired_from_where_it_failed():
    # the routes domain: go-north cannot be refined; the repair searches from the state the
    # step failed in (here the start) with go-north banned there, and keeps what came before
    result = plan(routes())
    assert result.success and result.levels["L0"].backtracks == 1
    assert [n.step.operator.name for n in result.steps_at("L0")] == ["go-south"]


def test_a_black_box_failures_detail_reaches_the_failed_refinement():
    """OperatorFailure.detail (opaque to the planner) of the failure that explains a failed
    refinement is carried by FailedRefinement.detail and written to the plan JSON; the plan
    is the one found without it."""
    from dataclasses import replace

    from domains import CORRIDORS

    from setplan import BLACK_BOX, OperatorFailure
    domain = routes()
    walk = next(o for o in domain.operators if o.name == "walk")

    def blocked(b, ctx):
        if b["robot"]["at"] == "N" and ctx.params["to"] == "T":
            raise OperatorFailure("the corridor N-T is blocked", detail={"corridor": ["N", "T"]})
        return walk.implementation(b, ctx)

    def parameters(b, s):
        at = b["robot"]["at"]
        return [{"to": n} for n in CORRIDORS[at] + (("T",) if at == "N" else ())]
    domain.operators = [replace(walk, implementation=blocked, parameters=parameters, kind=BLACK_BOX)
                        if o is walk else o for o in domain.operators]
    result = plan(domain)
    assert result.success, result.reason
    assert [n.step.operator.name for n in result.tree if n.step] == ["go-south"]
    failed = [f for n in result.tree for f in n.failed]
    assert failed and failed[0].step.startswith("go-north")
    assert failed[0].detail == {"corridor": ["N", "T"]} and "N-T is blocked" in failed[0].reason
    data = json.loads(json.dumps(result.to_json()))
    assert data["tree"][0]["failed"][0]["detail"] == {"corridor": ["N", "T"]}
    # without a detail the plan file has none (an optional field)
    assert "detail" not in plan(routes()).to_json()["tree"][0]["failed"][0]
