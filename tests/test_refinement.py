"""The refinement predicate of section 3.2: all three conditions, and one failure each."""
from __future__ import annotations

from setplan import (
    Composite,
    FiniteSet,
    InputRole,
    Operator,
    OutputRole,
    Signature,
    check_refinement,
)

PARCEL = Composite("Parcel", name="Parcel")
DELIVERED = Composite("Parcel", {"at": FiniteSet("Symbol", ["B"])}, name="Parcel at B")
AT_B_BY_ROBOT = DELIVERED.narrowed(by=FiniteSet("Symbol", ["r1"]))
ROBOT = Composite("Robot", name="Robot")
ROBOT_AT_A = Composite("Robot", {"at": FiniteSet("Symbol", ["A"])})


def sig(inputs, outputs, name="s"):
    return Signature(tuple(inputs), tuple(outputs), name)


ABSTRACT = sig([("parcel", PARCEL)], [("parcel", DELIVERED)], "deliver")


def test_holds_with_detailed_outputs_and_orthogonal_inputs():
    network = sig([("parcel", PARCEL), ("robot", ROBOT_AT_A)],      # robot: orthogonal class
                  [("parcel", AT_B_BY_ROBOT), ("robot", ROBOT)])
    verdict = check_refinement(ABSTRACT, network)
    assert verdict and verdict.reasons == [] and verdict.explain() == "refinement holds"


def test_holds_with_narrower_input_and_equal_outputs():
    network = sig([("parcel", PARCEL.narrowed(ids=["p1"]))], [("parcel", DELIVERED)])
    assert check_refinement(ABSTRACT, network)


def test_holds_from_operators():
    impl = lambda binding, ctx: {}
    deliver = Operator("deliver", "L0", (InputRole("parcel", PARCEL),), (OutputRole("parcel", DELIVERED),), impl)
    carry = Operator("carry", "L1", (InputRole("parcel", PARCEL), InputRole("robot", ROBOT, consumed=False)),
                     (OutputRole("parcel", AT_B_BY_ROBOT),), impl)
    assert check_refinement(Signature.of(deliver), Signature.of(carry))


def test_condition_1_inputs_fails():
    other_parcel = Composite("Parcel", {"at": FiniteSet("Symbol", ["C"])})
    network = sig([("parcel", other_parcel)], [("parcel", DELIVERED)])
    abstract = sig([("parcel", Composite("Parcel", {"at": FiniteSet("Symbol", ["A"])}))], [("parcel", DELIVERED)])
    verdict = check_refinement(abstract, network)
    assert not verdict
    assert len(verdict.reasons) == 1 and verdict.reasons[0].startswith("condition 1 (inputs)")
    assert "'parcel'" in verdict.explain() and verdict.explain().startswith("refinement fails")


def test_condition_2_outputs_fails():
    network = sig([("parcel", PARCEL)], [("parcel", PARCEL)])          # wider than "at B"
    verdict = check_refinement(ABSTRACT, network)
    assert not verdict
    assert len(verdict.reasons) == 1 and "condition 2 (outputs)" in verdict.reasons[0]
    assert "abstract output 'parcel'" in verdict.explain()


def test_condition_3_cardinality_fails():
    network = sig([("parcel", PARCEL), ("second", PARCEL)], [("parcel", DELIVERED)])
    verdict = check_refinement(ABSTRACT, network)
    assert not verdict
    assert len(verdict.reasons) == 1 and "condition 3 (cardinality)" in verdict.reasons[0]
    assert "class 'Parcel'" in verdict.reasons[0] and "1 abstract inputs but 2 network inputs" in verdict.reasons[0]


def test_every_violation_is_reported_together():
    network = sig([("robot", ROBOT), ("x", Composite("Parcel", {"at": FiniteSet("Symbol", ["C"])})),
                   ("y", PARCEL)], [("robot", ROBOT)])
    abstract = sig([("parcel", Composite("Parcel", {"at": FiniteSet("Symbol", ["A"])}))], [("parcel", DELIVERED)])
    reasons = check_refinement(abstract, network).reasons
    assert [r.split(" (")[0] for r in reasons] == ["condition 1", "condition 1", "condition 2", "condition 3"]


class Opaque(FiniteSet):
    """A custom kind that knows its members but cannot decide inclusion either way."""

    def _included_in(self, other):
        return None

    def _includes(self, other):
        return None

    def finite_elements(self):
        return NotImplemented


def test_undecidable_inclusion_is_reported_as_undecidable_not_violated():
    opaque = Opaque("Parcel", ["p1"])
    network = sig([("parcel", opaque)], [("parcel", DELIVERED)])
    verdict = check_refinement(ABSTRACT, network)
    assert not verdict and verdict.status == "undecidable" and verdict.reasons == []
    assert verdict.explain().startswith("refinement undecidable") and "condition 1" in verdict.explain()
    # a decided violation next to an undecided pair: the verdict fails and names both
    both = check_refinement(ABSTRACT, sig([("parcel", opaque)], [("parcel", PARCEL)]))
    assert both.status == "fails" and "condition 2" in both.explain() and "undecidable" in both.explain()
