"""The screwdriver supplier's skills on L1: take a screw from a feeder, drive it in.

The screwdriver is a tool held by an arm; its bit carries at most one screw (`bit`).
"""
from __future__ import annotations

from bisect import bisect_left

from setplan import ArrayOf, Composite, Everything, FiniteSet, InputRole, Instance, Operator, OutputRole

MANIPULATOR, OBJECT, TOOL, FIXTURE = "Manipulator", "Object", "Tool", "Fixture"
LEVEL = "L1"

NOTHING = ArrayOf(Everything(OBJECT), 0, 0)
SCREWDRIVER = Composite(TOOL, {"kind": FiniteSet("Symbol", ["screwdriver"])}, name="Screwdriver")
ARM_WITH_SCREWDRIVER = Composite(MANIPULATOR, {"holds": NOTHING, "tool": ArrayOf(SCREWDRIVER, 1, 1)},
                                 name="ArmWithScrewdriver")
ARM_HOLDING_WORKPIECE = Composite(MANIPULATOR, {"holds": ArrayOf(Everything(OBJECT), 1, 1)},
                                  name="ArmHoldingWorkpiece")
SCREW_IN_FEEDER = Composite(OBJECT, {"kind": FiniteSet("Symbol", ["screw"]),
                                     "location": FiniteSet("Symbol", ["magazine"])}, name="ScrewInFeeder")
SCREW_ON_BIT = Composite(OBJECT, {"kind": FiniteSet("Symbol", ["screw"]),
                                  "location": FiniteSet("Symbol", ["bit"])}, name="ScrewOnBit")
FEEDER = Composite(FIXTURE, {"kind": FiniteSet("Symbol", ["screw-feeder"])}, name="ScrewFeeder")


def screwdriver_instance(name: str = "screwdriver") -> Instance:
    return Instance(TOOL, name, {"kind": "screwdriver", "bit": None, "location": "table"})


def _bit(arm: Instance) -> Instance:
    return arm["tool"][0]


def _pick_screw(b, ctx):
    arm, screw = b["arm"], b["screw"]
    driver = _bit(arm).with_roles(bit=screw.id)
    return {"arm": arm.with_roles(tool=(driver,)), "screw": screw.with_roles(location="bit"),
            "feeder": b["feeder"].with_roles(next_slot=b["feeder"]["next_slot"] + 1)}


def with_hole(filled: tuple, hole) -> tuple:
    """The sorted `filled` with `hole` in its place: one copy per step (a set and a sort of
    every filled hole made each insertion cost O(N log N) in Python, 1000 screws quadratic)."""
    filled = tuple(filled)
    i = bisect_left(filled, hole)
    return filled if i < len(filled) and filled[i] == hole else filled[:i] + (hole,) + filled[i:]


def _screw(b, ctx):
    driver, holder, screw = b["driver"], b["holder"], b["screw"]
    piece = holder["holds"][0]
    filled = with_hole(piece["filled"], screw["hole"])
    return {"driver": driver.with_roles(tool=(_bit(driver).with_roles(bit=None),)),
            "holder": holder.with_roles(holds=(piece.with_roles(filled=filled),)),
            "screw": screw.with_roles(location="hole")}


def l1_operators() -> list[Operator]:
    return [
        Operator("pick_screw", LEVEL,
                 [InputRole("arm", ARM_WITH_SCREWDRIVER), InputRole("screw", SCREW_IN_FEEDER),
                  InputRole("feeder", FEEDER)],
                 [OutputRole("arm", ARM_WITH_SCREWDRIVER), OutputRole("screw", SCREW_ON_BIT),
                  OutputRole("feeder", FEEDER)],
                 _pick_screw,
                 precondition=lambda b, s: _bit(b["arm"])["bit"] is None
                 and b["screw"].get("slot") == b["feeder"]["next_slot"],
                 description="take the screw the feeder presents onto the magnetic bit"),
        Operator("screw", LEVEL,
                 [InputRole("driver", ARM_WITH_SCREWDRIVER), InputRole("holder", ARM_HOLDING_WORKPIECE),
                  InputRole("screw", SCREW_ON_BIT)],
                 [OutputRole("driver", ARM_WITH_SCREWDRIVER), OutputRole("holder", ARM_HOLDING_WORKPIECE),
                  OutputRole("screw", Composite(OBJECT, {"location": Everything("Symbol")}))],
                 _screw,
                 precondition=lambda b, s: _bit(b["driver"])["bit"] == b["screw"].id
                 and b["screw"]["hole"] not in b["holder"]["holds"][0].get("filled", ()),
                 description="drive the screw on the bit into its hole of the held workpiece"),
    ]
