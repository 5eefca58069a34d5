"""The cell's rules on L1, folded into the suppliers' skills by the kernel.

The paper's rules: localize before every pick, screw pickup or assembly (and the estimate is
spent by the interaction); screwing needs the box held by one arm, from below, and the
screwdriver in the other. Optional (cell parameter l1_shortcuts, default off): a box grasped
from below cannot be set down upright by that arm - a geometric fact L2 finds out by itself.
"""
from __future__ import annotations

from setplan_vision.rules import localize_first

from setplan import Composite, FiniteSet, InputRole, Operator, OutputRole


def _holder_grasps_from_below(b, s) -> bool:
    return b["holder"].get("grasp") == "bottom" and b["holder"]["holds"][0].get("lid") is not None


def _grasp_allows_upright_placement(b, s) -> bool:
    """The L1 shortcut (cell parameter l1_shortcuts): only where the arms carry it; otherwise
    L2 finds out from IK and collisions, as in the paper."""
    return b["arm"].get("grasp") == "top" or not b["arm"].get("l1_shortcuts")


def register_rules(register, cell: str) -> None:
    localize_first(register, cell)
    register.rule("screw", _holder_grasps_from_below, None,
                  "screwing needs the lidded box held from below by the other arm", cell=cell)
    register.rule("place", _grasp_allows_upright_placement, None,
                  "a box held from below cannot be set down upright by that arm", level="L1", cell=cell)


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
