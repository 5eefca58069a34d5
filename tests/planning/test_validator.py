"""The independent validator accepts the planner's plans and rejects mutated ones."""
from __future__ import annotations

import copy

import pytest
from domains import courier, courier_heuristic, routes

from setplan.planning import StepRef, plan, validate_plan, validate_tree

CASES = [(courier, "astar"), (courier, "gbfs"), (routes, "astar"), (routes, "gbfs"),
         (lambda: courier(parcels=(("p1", "A", "B"), ("p2", "C", "A")), robots=(("r1", "A"), ("r2", "B"))), "astar")]


@pytest.fixture(params=range(len(CASES)), ids=lambda i: f"{CASES[i][0].__name__}-{CASES[i][1]}")
def solved(request):
    make, algorithm = CASES[request.param]
    domain = make()
    result = plan(domain, algorithm=algorithm,
                  heuristic=courier_heuristic if domain.name == "courier" else "goal-count")
    assert result.success, result.reason
    return domain, result


def test_accepts_every_planned_plan(solved):
    domain, result = solved
    report = validate_plan(domain, result.plan)
    assert report.valid, report.problem
    assert domain.goal_holds(report.final_state)
    assert validate_tree(result).valid
    refs = [StepRef.from_json(s) for s in result.to_json()["plan"]]        # through JSON too
    assert validate_plan(domain, refs).valid


def refs_of(result):
    return [StepRef.of(s) for s in result.plan]


def test_rejects_a_dropped_step(solved):
    domain, result = solved
    refs = refs_of(result)
    for k in range(len(refs)):
        assert not validate_plan(domain, refs[:k] + refs[k + 1:]).valid, f"dropping step {k} went unnoticed"


def test_rejects_swapped_steps():
    domain = courier()
    refs = refs_of(plan(domain, algorithm="astar"))
    swapped = [refs[1], refs[0]] + refs[2:]                 # move before pick: pick is then impossible
    report = validate_plan(domain, swapped)
    assert not report.valid and report.step_index == 1 and "precondition" in report.problem


def test_rejects_a_wrong_binding():
    domain = courier()
    refs = refs_of(plan(domain, algorithm="astar"))
    k = next(i for i, r in enumerate(refs) if r.operator == "drop")
    bad = refs[k].bindings["parcel"]
    other = {"p1": "p2", "p2": "p1"}[bad]
    refs[k] = StepRef(refs[k].operator, dict(refs[k].bindings, parcel=other), refs[k].params)
    report = validate_plan(domain, refs)
    assert not report.valid and report.step_index == k
    refs[k] = StepRef("drop", {"robot": "r1", "parcel": "nobody"})
    assert "not a top-level instance" in validate_plan(domain, refs).problem
    refs[k] = StepRef("fly", {})
    assert "no operator 'fly'" in validate_plan(domain, refs).problem


def test_rejects_a_plan_that_misses_the_goal():
    domain = courier()
    refs = refs_of(plan(domain, algorithm="astar"))
    report = validate_plan(domain, refs[:3])
    assert not report.valid and "goal" in report.problem


def test_tree_check_rejects_a_tampered_refinement():
    domain = routes()
    result = plan(domain, algorithm="astar")
    tampered = copy.copy(result)
    node = copy.copy(result.tree[0])
    node.goal = [g.narrowed(ids=["somebody-else"]) for g in node.goal]     # claims another output
    tampered.tree = [node] + result.tree[1:]
    report = validate_tree(tampered)
    assert not report.valid and "condition 2" in report.problem


def test_rejects_a_teleporting_parameter():
    domain = routes()
    report = validate_plan(domain, [StepRef("walk", {"robot": "r1"}, {"to": "T"})])
    assert not report.valid and "not among the operator's choices" in report.problem


def test_rejects_an_output_outside_its_declared_concept_and_names_the_operator():
    from dataclasses import replace

    from setplan import Composite, FiniteSet, OutputRole
    domain = courier()
    refs = refs_of(plan(domain, algorithm="astar"))
    move = domain.operator("move")
    # a model that promises robots in room A but moves them anywhere
    liar = replace(move, outputs=(OutputRole("robot", Composite("Robot", {"at": FiniteSet("Symbol", ["A"])})),),
                   origin="plugin 'liar' (distribution liar 0.1)")
    bad = replace(domain, operators=[liar if op is move else op for op in domain.operators])
    report = validate_plan(bad, refs)
    k = next(i for i, r in enumerate(refs) if r.operator == "move" and r.params["to"] != "A")
    assert not report.valid and report.step_index == k
    assert "operator 'move' from plugin 'liar'" in report.problem and "declared concept" in report.problem

