"""The arm supplier's skills on the discrete robot-centric level L1.

Robot-centric style: the arm owns what it holds. Its gripper content is an array of
objects (empty or one), its tool flange an array of tools; grasp says how it holds.
"""
from __future__ import annotations

from setplan import ArrayOf, Composite, Everything, FiniteSet, InputRole, Instance, Operator, OutputRole

MANIPULATOR, OBJECT, TOOL = "Manipulator", "Object", "Tool"
LEVEL = "L1"
MODEL = "franka-panda"      # the arm model: the component's name and the arm-model service's

NOTHING = ArrayOf(Everything(OBJECT), 0, 0)
NO_TOOL = ArrayOf(Everything(TOOL), 0, 0)
ARM = Composite(MANIPULATOR, {"holds": ArrayOf(Everything(OBJECT), 0, 1),
                              "tool": ArrayOf(Everything(TOOL), 0, 1)}, name="Arm")
ARM_FREE = Composite(MANIPULATOR, {"holds": NOTHING, "tool": NO_TOOL}, name="FreeArm")
ARM_HOLDING = Composite(MANIPULATOR, {"holds": ArrayOf(Everything(OBJECT), 1, 1),
                                      "grasp": FiniteSet("Symbol", ["top", "bottom"]), "tool": NO_TOOL},
                        name="ArmHoldingObject")
ARM_WITH_TOOL = Composite(MANIPULATOR, {"holds": NOTHING, "tool": ArrayOf(Everything(TOOL), 1, 1)},
                          name="ArmWithTool")
ON_TABLE = FiniteSet("Symbol", ["table"])
OBJECT_ON_TABLE = Composite(OBJECT, {"location": ON_TABLE}, name="ObjectOnTable")
TOOL_ON_TABLE = Composite(TOOL, {"location": ON_TABLE}, name="ToolOnTable")
FLIP = {"top": "bottom", "bottom": "top"}


def arm_instance(name: str) -> Instance:
    return Instance(MANIPULATOR, name, {"model": MODEL, "holds": (), "grasp": None, "tool": ()})


def _free(arm: Instance) -> Instance:
    return arm.with_roles(holds=(), grasp=None, tool=())


def _pick(b, ctx):
    obj = b["object"].with_roles(location="held")
    return {"arm": b["arm"].with_roles(holds=(obj,), grasp="top")}


def _place(b, ctx):
    obj = b["arm"]["holds"][0].with_roles(location="table")
    return {"arm": _free(b["arm"]), "object": obj}


def _handover(b, ctx):
    giver, taker = b["giver"], b["taker"]
    return {"giver": _free(giver),
            "taker": taker.with_roles(holds=giver["holds"], grasp=FLIP[giver["grasp"]])}


def _pick_tool(b, ctx):
    return {"arm": b["arm"].with_roles(tool=(b["tool"].with_roles(location="held"),))}


def _place_tool(b, ctx):
    return {"arm": _free(b["arm"]), "tool": b["arm"]["tool"][0].with_roles(location="table")}


def l1_operators() -> list[Operator]:
    return [
        Operator("pick", LEVEL, [InputRole("arm", ARM_FREE), InputRole("object", OBJECT_ON_TABLE)],
                 [OutputRole("arm", ARM_HOLDING)], _pick, description="grasp an object from the table, from above"),
        Operator("place", LEVEL, [InputRole("arm", ARM_HOLDING)],
                 [OutputRole("arm", ARM_FREE), OutputRole("object", OBJECT_ON_TABLE)], _place,
                 description="set the held object down on the table"),
        Operator("handover", LEVEL, [InputRole("giver", ARM_HOLDING), InputRole("taker", ARM_FREE)],
                 [OutputRole("giver", ARM_FREE), OutputRole("taker", ARM_HOLDING)], _handover,
                 description="hand the object to the other arm, which grasps it from the other side"),
        Operator("pick_tool", LEVEL, [InputRole("arm", ARM_FREE), InputRole("tool", TOOL_ON_TABLE)],
                 [OutputRole("arm", ARM_WITH_TOOL)], _pick_tool, description="grasp a tool from its place"),
        Operator("place_tool", LEVEL, [InputRole("arm", ARM_WITH_TOOL)],
                 [OutputRole("arm", ARM_FREE), OutputRole("tool", TOOL_ON_TABLE)], _place_tool,
                 description="put the tool back to its place"),
    ]
