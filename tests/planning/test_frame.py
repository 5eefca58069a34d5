"""A refinement's frame: steps binding another instance of the abstract step's classes are
excluded; other classes, "no object" elements and instances made within are free."""
from __future__ import annotations

from domains import courier

from setplan import Instance
from setplan.operators import Step
from setplan.planning.frame import frame


def test_the_frame_keeps_a_refinement_on_its_own_instances():
    domain = courier(parcels=(("p1", "A", "B"), ("p2", "A", "C")))
    state = domain.initial
    deliver = domain.operator("deliver")
    pick = next(op for op in domain.operators_at("L1") if op.name == "pick")
    move = next(op for op in domain.operators_at("L1") if op.name == "move")
    allows = frame(Step(deliver, {"parcel": state["p1"]}), state)
    assert allows(Step(pick, {"robot": state["r1"], "parcel": state["p1"]}))
    assert not allows(Step(pick, {"robot": state["r1"], "parcel": state["p2"]}))     # another parcel
    assert allows(Step(move, {"robot": state["r1"]}, {"to": "B"}))                      # another class
    made = Instance("Parcel", "p9", {"at": "A"})                                      # made within
    assert allows(Step(pick, {"robot": state["r1"], "parcel": made}))
    nothing = Instance("Parcel", "∅.r1", {"at": "A"}, empty=True)
    assert allows(Step(pick, {"robot": state["r1"], "parcel": nothing}))


def test_a_holder_bound_through_its_element_is_seen_as_the_holder():
    domain = courier(parcels=(("p1", "A", "B"), ("p2", "A", "C")))
    state = domain.initial
    deliver = domain.operator("deliver")
    pick = next(op for op in domain.operators_at("L1") if op.name == "pick")
    # as a harmonized operator does: the robot role reads the robot the element stands for
    from dataclasses import replace
    viewed = replace(pick)
    viewed.binding_view = lambda role, inst: ("Robot", "r1", ()) if role == "robot" else (inst.base, inst.id, ())
    allows = frame(Step(deliver, {"parcel": state["p1"]}), state)
    assert allows(Step(viewed, {"robot": state["p2"], "parcel": state["p1"]}))
