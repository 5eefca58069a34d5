"""Harmonizing shortens plans where the goal base is nested, changes nothing where it is not,
and every optimized plan is valid for the ORIGINAL domain (operators and goal)."""
from __future__ import annotations

import pytest
from setplan_harmonizer import harmonize, translate_plan

from setplan.planning import plan, validate_plan

from .domains import courier, crane, fleet

# (domain factory, original length, optimized length), measured with A* + goal count
CASES = [
    (lambda: courier.domain(1), 16, 10),
    (lambda: courier.domain(2), 32, 20),
    (lambda: crane.domain(1), 16, 10),
    (lambda: crane.domain(2), 32, 20),
    (lambda: fleet.domain(), 6, 6),
]


@pytest.mark.parametrize("factory,original_len,optimized_len", CASES)
def test_plan_lengths_and_validity(factory, original_len, optimized_len):
    domain = factory()
    assert domain.validate() == []
    optimized = harmonize(domain)
    assert optimized.validate() == []
    before = plan(domain, algorithm="astar")
    after = plan(optimized, algorithm="astar")
    assert before.success and after.success, (before.reason, after.reason)
    assert (before.plan_length, after.plan_length) == (original_len, optimized_len)
    assert validate_plan(domain, before.plan).valid
    report = validate_plan(domain, translate_plan(after.plan))
    assert report.valid, report.problem
    # the back-translated final state meets the original goal
    assert domain.goal_holds((optimized.translation.state if optimized.translation else (lambda s: s))(after.final_state))


def test_unaffected_domain_is_unchanged():
    d = fleet.domain()
    h = harmonize(d)
    assert h.operators == d.operators and h.initial == d.initial and h.goal == d.goal
    assert h.bases == d.bases and h.goal_test is None
    assert h.notes["harmonizer"]["changed"] is False


def test_overall_goal_stays_firm():
    """A finished parcel still aboard is a top-level Parcel of the optimized state and meets
    the goal concept, yet the overall goal (judged in the original representation) fails."""
    from setplan_harmonizer.harmonize import translator_of

    from setplan import Instance, State
    from setplan.state import match_goal
    h = harmonize(courier.domain(1))
    tr = translator_of(h)
    p = Instance("Parcel", "p1", {"stage": 3, "at": "D"})
    aboard = tr.forward_state(State([Instance("Vehicle", "v", {"at": "D", "cargo": (p,)})]))
    loose = [c.narrowed() for c in h.goal]
    assert match_goal(aboard, [type(c)(c.base, {"stage": c.roles["stage"]}, c.ids) for c in loose])
    assert not h.goal_holds(aboard)
    delivered = tr.forward_state(State([p, Instance("Vehicle", "v", {"at": "D", "cargo": ()})]))
    assert h.goal_holds(delivered)


def test_harmonized_report_and_extension():
    h = harmonize(courier.domain(2))
    rep = h.notes["harmonizer"]
    assert rep["changed"] and rep["reformulations"][0]["holder_base"] == "Vehicle"
    assert rep["reformulations"][0]["element_base"] == "Parcel"
    assert h.bases["Parcel"].with_empty and not courier.domain(2).bases["Parcel"].with_empty
    assert {w["name"] for w in rep["wrapped_operators"]} == {"process", "deliver", "drive", "load",
                                                              "unload", "treat"}
    assert any("∅" in i.id and i.empty for i in h.initial)
    # the same goal, read in the harmonized domain: met by unheld elements only
    from setplan_harmonizer.concepts import Unheld
    assert all(isinstance(g, Unheld) for g in h.goal)
    assert [g.concept for g in h.goal] == courier.domain(2).goal
