"""A plugin's operator that breaks its contract (wrong return type, outputs that are not
Instances) or raises is reported naming the operator, its level and the plugin, instead of a
bare AttributeError somewhere in the planner; an OperatorFailure stays a failed step."""
from __future__ import annotations

import pytest

from setplan import Composite, InputRole, Instance, Operator, OperatorFailure, OutputRole, State
from setplan.operators import OperatorError, Step

PART = Composite("Part")
BOX = Instance("Part", "p1")


def _op(impl) -> Operator:
    return Operator("polish", "L1", (InputRole("part", PART),), (OutputRole("part", PART),), impl,
                    origin="polisher (acme-polisher)")


def _apply(impl):
    op = _op(impl)
    return op.apply(Step(op, {"part": BOX}), State([BOX]))


@pytest.mark.parametrize("impl, says", [
    (lambda b, ctx: [b["part"]], "returned list, not an Outcome or a mapping"),
    (lambda b, ctx: {"part": "p1"}, "output roles must hold Instances (or tuples of them); got part: str"),
    (lambda b, ctx: b["part"].no_such_attribute, "AttributeError"),
])
def test_a_broken_implementation_is_named_with_its_operator_and_plugin(impl, says):
    with pytest.raises(OperatorError) as err:
        _apply(impl)
    text = str(err.value)
    assert "operator 'polish' (level L1) from polisher (acme-polisher)" in text and says in text


def test_a_failure_stays_a_failure_and_a_good_result_passes():
    def fails(b, ctx):
        raise OperatorFailure("no path")
    with pytest.raises(OperatorFailure, match="no path"):
        _apply(fails)
    state, outcome = _apply(lambda b, ctx: {"part": b["part"].with_roles(polished=True)})
    assert state.get("p1")["polished"] is True
