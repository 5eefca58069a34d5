"""The fixture cell's own skills on L1, and its rules.

The fixture is a Manipulator that never moves and has no tool flange ("fixed", no "tool"
role), so none of the arm supplier's skills can bind it; these three can, and only it:
clamp (the arm sets the box, held from above, onto the fixture, which holds it from below),
unclamp (the arm takes it back, from above) and mount_lid (the arm puts the held lid onto the
clamped box). Registered with cell=, they exist only in this cell's domains.
"""
from __future__ import annotations

from setplan_panda.skills_l1 import ARM_FREE, MANIPULATOR, NO_TOOL, OBJECT
from setplan_vision.rules import localize_first

from setplan import (
    ArrayOf,
    Composite,
    Everything,
    FiniteSet,
    InputRole,
    Operator,
    OutputRole,
)


def _kind(kind: str) -> Composite:
    return Composite(OBJECT, {"kind": FiniteSet("Symbol", [kind])}, name=kind.capitalize())


FIXED = FiniteSet("Bool", [True])
EMPTY_FIXTURE = Composite(MANIPULATOR, {"holds": ArrayOf(Everything(OBJECT), 0, 0), "fixed": FIXED},
                          name="EmptyFixture")
CLAMPED = Composite(MANIPULATOR, {"holds": ArrayOf(_kind("box"), 1, 1), "fixed": FIXED}, name="FixtureHoldingBox")
ARM_BOX_FROM_ABOVE = Composite(MANIPULATOR, {"holds": ArrayOf(_kind("box"), 1, 1), "grasp": FiniteSet("Symbol", ["top"]),
                                             "tool": NO_TOOL}, name="ArmHoldingBoxFromAbove")
ARM_WITH_LID = Composite(MANIPULATOR, {"holds": ArrayOf(_kind("lid"), 1, 1), "tool": NO_TOOL}, name="ArmHoldingLid")


def _clamp(b, ctx):
    box = b["arm"]["holds"][0].with_roles(location="fixture")
    return {"arm": b["arm"].with_roles(holds=(), grasp=None),
            "fixture": b["fixture"].with_roles(holds=(box,), grasp="bottom")}


def _unclamp(b, ctx):
    box = b["fixture"]["holds"][0].with_roles(location="held")
    return {"arm": b["arm"].with_roles(holds=(box,), grasp="top"),
            "fixture": b["fixture"].with_roles(holds=(), grasp=None)}


def _mount_lid(b, ctx):
    lid, box = b["arm"]["holds"][0], b["fixture"]["holds"][0]
    return {"arm": b["arm"].with_roles(holds=(), grasp=None),
            "fixture": b["fixture"].with_roles(holds=(box.with_roles(lid=lid.id),))}


def l1_operators() -> list[Operator]:
    return [
        Operator("clamp", "L1", [InputRole("arm", ARM_BOX_FROM_ABOVE), InputRole("fixture", EMPTY_FIXTURE)],
                 [OutputRole("arm", ARM_FREE), OutputRole("fixture", CLAMPED)], _clamp,
                 description="set the box held from above onto the fixture, which holds it from below"),
        Operator("unclamp", "L1", [InputRole("arm", ARM_FREE), InputRole("fixture", CLAMPED)],
                 [OutputRole("arm", ARM_BOX_FROM_ABOVE), OutputRole("fixture", EMPTY_FIXTURE)], _unclamp,
                 description="take the box out of the fixture, from above"),
        Operator("mount_lid", "L1", [InputRole("arm", ARM_WITH_LID), InputRole("fixture", CLAMPED)],
                 [OutputRole("arm", ARM_FREE), OutputRole("fixture", CLAMPED)], _mount_lid,
                 precondition=lambda b, s: b["fixture"]["holds"][0].get("lid") is None,
                 description="put the held lid onto the box in the fixture; the lid is then attached"),
    ]


def _lidded(b, s) -> bool:
    return b["holder"]["holds"][0].get("lid") is not None


def register_rules(register, cell: str) -> None:
    localize_first(register, cell)
    register.rule("screw", _lidded, None, "screws go into the box once its lid is on", cell=cell)
