"""A no-plan run says which goal part was not reached and what blocked the operators that
produce it: an input nobody fills, or a precondition (naming the rules folded in) that refuses
every binding."""
from __future__ import annotations

from setplan import Composite, Domain, FiniteSet, InputRole, Instance, Operator, OutputRole, State
from setplan.diagnose import why_no_plan
from setplan.planning import plan

RAW = Composite("Part", {"state": FiniteSet("Word", ["raw"])})
DONE = Composite("Part", {"state": FiniteSet("Word", ["done"])}, ids={"p1"})


def _domain(precondition, inputs=(InputRole("part", RAW),)) -> Domain:
    op = Operator("finish", "L0", tuple(inputs), (OutputRole("part", DONE),),
                  lambda b, ctx: {"part": b["part"].with_roles(state="done")}, precondition=precondition,
                  origin="finisher (acme-finisher)")
    op.rules = ["finish: only on a clamped part"]
    from setplan import ConceptBase
    return Domain("d", {"Part": ConceptBase("Part"), "Word": ConceptBase("Word")}, ["L0"], [op],
                  State([Instance("Part", "p1", {"state": "raw"})]), [DONE])


def test_a_refusing_precondition_is_named_with_its_rules():
    d = _domain(lambda b, s: False)
    result = plan(d)
    assert result.status == "no-plan"
    lines = why_no_plan(d, result.final_state)
    assert lines[0].startswith("unreached goal part: ") and "done" in lines[0]
    assert "finish (L0 from finisher (acme-finisher)): its precondition refuses all 1 bindings" in lines[1]
    assert "only on a clamped part" in lines[1]


def test_an_input_nobody_fills_is_named():
    d = _domain(None, inputs=(InputRole("part", Composite("Part", {"state": FiniteSet("Word", ["cut"])})),))
    lines = why_no_plan(d, d.initial)
    assert "no instance in the state fills input role 'part'" in lines[1]


def test_a_reached_goal_gives_no_lines():
    d = _domain(None)
    result = plan(d)
    assert result.success and why_no_plan(d, result.final_state) == []
