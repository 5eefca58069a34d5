"""The cell's rules on L1, folded into the suppliers' skills by the kernel.

The paper's rules: localize before every pick, screw pickup or assembly (and the estimate is
spent by the interaction); screwing needs the box held by one arm, from below, and the
screwdriver in the other; a box grasped from below cannot be set down upright by that arm.
"""
from __future__ import annotations

from setplan import Composite, FiniteSet, InputRole, Operator, OutputRole, Outcome

from .cell import FIXTURE


def _localized(role: str):
    return lambda b, s: bool(b[role].get("localized"))


def _spend(role: str, output: str):
    """After the interaction the pose estimate is stale: mark the output not localized."""
    def effect(binding, outcome: Outcome) -> Outcome:
        outputs = dict(outcome.outputs)
        if output == role:
            outputs[output] = outputs[output].with_roles(localized=False)
        else:                                   # the object now sits inside an arm
            arm = outputs[output]
            if arm.get("holds"):
                arm = arm.with_roles(holds=tuple(o.with_roles(localized=False) for o in arm["holds"]))
            if arm.get("tool"):
                arm = arm.with_roles(tool=tuple(t.with_roles(localized=False) for t in arm["tool"]))
            outputs[output] = arm
        return Outcome(outputs, outcome.removed, outcome.info)
    return effect


def _holder_grasps_from_below(b, s) -> bool:
    return b["holder"].get("grasp") == "bottom" and b["holder"]["holds"][0].get("lid") is not None


def _grasp_allows_upright_placement(b, s) -> bool:
    return b["arm"].get("grasp") == "top"


def register_rules(register) -> None:
    register.rule("pick", _localized("object"), _spend("object", "arm"), "localize the object before a pick")
    register.rule("pick_tool", _localized("tool"), _spend("tool", "arm"), "localize the tool before a pick")
    register.rule("pick_screw", _localized("feeder"), _spend("feeder", "feeder"),
                  "localize the magazine before every screw pickup")
    register.rule("screw", _holder_grasps_from_below, None,
                  "screwing needs the lidded box held from below by the other arm")
    register.rule("place", _grasp_allows_upright_placement, None,
                  "a box held from below cannot be set down upright by that arm", level="L1")


def _assemble(b, ctx):
    """The held box is turned onto the lid (its opening meets the lid) and lifted with it."""
    arm, lid = b["arm"], b["lid"]
    return {"arm": arm.with_roles(holds=(arm["holds"][0].with_roles(lid=lid.id),))}


def l1_operators() -> list[Operator]:
    from setplan import ArrayOf, Everything
    holding = Composite("Manipulator", {"holds": ArrayOf(Composite("Object", {"kind": FiniteSet("Symbol", ["box"])}), 1, 1),
                                        "grasp": FiniteSet("Symbol", ["bottom"])}, name="ArmHoldingBoxFromBelow")
    lid = Composite("Object", {"kind": FiniteSet("Symbol", ["lid"]), "location": FiniteSet("Symbol", ["table"])},
                    name="LidOnTable")
    lidded = Composite("Manipulator", {"holds": ArrayOf(Composite("Object", {"lid": Everything("Symbol")}), 1, 1)},
                       name="ArmHoldingLiddedBox")
    return [Operator(
        "assemble", "L1", [InputRole("arm", holding), InputRole("lid", lid)],
        [OutputRole("arm", lidded)],
        _assemble, precondition=lambda b, s: bool(b["lid"].get("localized")) and b["arm"]["holds"][0].get("lid") is None,
        description="turn the held box onto the lid and lift both; the lid is then attached")]
