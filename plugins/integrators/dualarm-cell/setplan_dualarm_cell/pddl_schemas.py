"""This cell's L1 operators as STRIPS schemas, in the original and in the harmonized domain.

Each schema states the operator's input concepts (every role bound to a top-level instance
of its concept), its precondition, the rules this integrator folds into it (`covers`), and its
effect on every fact the encoding reads, including the facts of an instance that the step
consumes for good (the lid in `assemble`) or that stands for a free arm (the ∅ element in the
harmonized domain). Where the model's effect or precondition depends on the state, the schema
splits into one action per case: `handover` flips the grasp, so it has one action per grasp of
the giver; `place` has one per grasp, the one from below only for an arm without the cell's
`l1_shortcuts` (the rule "a box held from below cannot be set down upright").

The harmonized domain re-expresses an arm by what it holds: a held object carries the arm's
roles as `holder.*`, a free arm is its ∅ element. Its schemas bind roles as the harmonized
operators bind them (`pick(arm=∅.left.holds, object=box)`, `place(arm=box)`).

The generic export (encoding, STRIPS text, plans both ways) is the setplan-pddl
distribution's; the cell hands it these schemas as the service `pddl-schemas/dualarm-cell`
(plugin.py), so this module is imported only where setplan-pddl is installed (the cell's
`pddl` extra) and the exporter never imports the cell.
"""
from __future__ import annotations

from setplan_pddl.encoding import IDENTITY, INSTANCES, INTEGER, INTEGERS, SYMBOL, Encoding
from setplan_pddl.export import CellSchemas
from setplan_pddl.strips import schema

# the rules of rules_l1.register_rules, by description; a rule the schemas do not cover
# makes the export refuse
LOCALIZE_OBJECT = "localize the object before a pick"
LOCALIZE_TOOL = "localize the tool before a pick"
LOCALIZE_FEEDER = "localize the magazine before every screw pickup"
HELD_FROM_BELOW = "screwing needs the lidded box held from below by the other arm"
UPRIGHT = "a box held from below cannot be set down upright by that arm"

_COMMON_ROLES = {"location": SYMBOL, "localized": SYMBOL, "kind": SYMBOL, "lid": IDENTITY,
                 "bit": IDENTITY, "filled": INTEGERS, "hole": INTEGER, "slot": INTEGER,
                 "next_slot": INTEGER}
# the one reformulation the harmonized schemas are written for: arms re-expressed by what
# their gripper holds (rules_l1 and the suppliers' concepts make the harmonizer choose it)
HARMONIZED_AS = {"holder_base": "Manipulator", "role": "holds", "element": "Object"}
# l1_shortcuts: the cell option that makes the upright rule bind (arms carry it, or not)
ORIGINAL = Encoding({**_COMMON_ROLES, "holds": INSTANCES, "tool": INSTANCES, "grasp": SYMBOL,
                     "l1_shortcuts": SYMBOL}, absent_as_none=(("l1_shortcuts", "Manipulator"),))
HARMONIZED = Encoding({**_COMMON_ROLES, "holder.id": IDENTITY, "holder.tool": INSTANCES,
                       "holder.grasp": SYMBOL}, absent_as_none=(("holder.id", None),))
# roles of a holder no operator changes: in the harmonized domain they are facts of the
# holder's identity (read from the original initial state), not of whatever stands for it
HOLDER_STATIC = ("l1_shortcuts",)
# the upright rule binds where the arm carries the shortcut; a box held from below may be set
# down by an arm without it (L2 finds out whether it can)
PLACE_FROM = {"top": "", "bottom": "l1_shortcuts-none ?a"}

GRASPS = ("top", "bottom")
FLIP = {"top": "bottom", "bottom": "top"}


def _localize(name: str, base: str, extra_pre: str = "") -> list:
    return [schema(name, name, f"camera ?c Sensor, target ?x {base}",
                   "top-level ?c, kind-wrist-rgb ?c, top-level ?x, location-table ?x, localized-false ?x"
                   + extra_pre,
                   add="localized-true ?x", delete="localized-false ?x")]


_SCREW_PICK = ("kind-screwdriver ?t, bit-none ?t, top-level ?s, kind-screw ?s, location-magazine ?s, "
               "top-level ?f, kind-screw-feeder ?f, slot ?s ?k, next_slot ?f ?k, succ ?k ?k2, "
               "localized-true ?f")
_SCREW_PICK_ADD = "bit ?t ?s, location-bit ?s, next_slot ?f ?k2, localized-false ?f"
_SCREW_PICK_DEL = "bit-none ?t, location-magazine ?s, next_slot ?f ?k, localized-true ?f"
_SCREW = ("kind-screwdriver ?t, top-level ?s, kind-screw ?s, location-bit ?s, bit ?t ?s, hole ?s ?n, "
          "filled-lacks ?b ?n, lid ?b ?l")
_SCREW_ADD = "bit-none ?t, filled ?b ?n, location-hole ?s"
_SCREW_DEL = "bit ?t ?s, filled-lacks ?b ?n, location-bit ?s"
_LID = "top-level ?l, kind-lid ?l, location-table ?l, localized-true ?l"


def original_schemas() -> list:
    """Arms are instances: `holds` and `tool` arrays, a `grasp`."""
    out = _localize("localize", "Object") + _localize("localize_tool", "Tool") + \
        _localize("localize_fixture", "Fixture")
    free = "top-level ?a, holds-none ?a, tool-none ?a"
    out.append(schema(
        "pick", "pick", "arm ?a Manipulator, object ?o Object",
        f"{free}, top-level ?o, location-table ?o, localized-true ?o",
        add="holds ?a ?o, grasp-top ?a, location-held ?o, localized-false ?o",
        delete="holds-none ?a, grasp-none ?a, grasp-bottom ?a, top-level ?o, location-table ?o, localized-true ?o",
        covers=(LOCALIZE_OBJECT,)))
    for g, allowed in PLACE_FROM.items():
        out.append(schema(
            f"place-from-{g}", "place", "arm ?a Manipulator",
            f"top-level ?a, holds ?a ?o, grasp-{g} ?a, tool-none ?a" + (f", {allowed}" if allowed else ""),
            extra="?o Object",
            add="holds-none ?a, grasp-none ?a, top-level ?o, location-table ?o",
            delete=f"holds ?a ?o, grasp-{g} ?a, location-held ?o", covers=(UPRIGHT,)))
    for g in GRASPS:
        out.append(schema(
            f"handover-from-{g}", "handover", "giver ?g Manipulator, taker ?t Manipulator",
            f"top-level ?g, holds ?g ?o, grasp-{g} ?g, tool-none ?g, top-level ?t, holds-none ?t, tool-none ?t",
            extra="?o Object",
            add=f"holds-none ?g, grasp-none ?g, holds ?t ?o, grasp-{FLIP[g]} ?t",
            delete=f"holds ?g ?o, grasp-{g} ?g, holds-none ?t, grasp-none ?t, grasp-{g} ?t"))
    out.append(schema(
        "pick_tool", "pick_tool", "arm ?a Manipulator, tool ?t Tool",
        f"{free}, top-level ?t, location-table ?t, localized-true ?t",
        add="tool ?a ?t, location-held ?t, localized-false ?t",
        delete="tool-none ?a, top-level ?t, location-table ?t, localized-true ?t", covers=(LOCALIZE_TOOL,)))
    out.append(schema(
        "place_tool", "place_tool", "arm ?a Manipulator", "top-level ?a, holds-none ?a, tool ?a ?t",
        extra="?t Tool",
        add="tool-none ?a, grasp-none ?a, top-level ?t, location-table ?t",
        delete="tool ?a ?t, grasp-top ?a, grasp-bottom ?a, location-held ?t"))
    out.append(schema(
        "pick_screw", "pick_screw", "arm ?a Manipulator, screw ?s Object, feeder ?f Fixture",
        f"top-level ?a, holds-none ?a, tool ?a ?t, {_SCREW_PICK}", extra="?t Tool, ?k Integer, ?k2 Integer",
        add=_SCREW_PICK_ADD, delete=_SCREW_PICK_DEL, covers=(LOCALIZE_FEEDER,)))
    out.append(schema(
        "screw", "screw", "driver ?d Manipulator, holder ?h Manipulator, screw ?s Object",
        f"top-level ?d, holds-none ?d, tool ?d ?t, top-level ?h, holds ?h ?b, grasp-bottom ?h, {_SCREW}",
        extra="?t Tool, ?b Object, ?n Integer, ?l Object",
        add=_SCREW_ADD, delete=_SCREW_DEL, covers=(HELD_FROM_BELOW,)))
    out.append(schema(
        "assemble", "assemble", "arm ?a Manipulator, lid ?l Object",
        f"top-level ?a, holds ?a ?b, kind-box ?b, grasp-bottom ?a, lid-none ?b, {_LID}",
        extra="?b Object",
        add="lid ?b ?l", delete=f"lid-none ?b, {_LID}"))
    return out


def harmonized_schemas() -> list:
    """Arms are gone: a held object carries `holder.id/grasp/tool`, a free arm is its ∅
    element (`empty`), and `empty-of ?e ?a` says which ∅ element stands for which arm."""
    free_obj = ", holder-id-none ?x"
    out = _localize("localize", "Object", free_obj) + _localize("localize_tool", "Tool") + \
        _localize("localize_fixture", "Fixture")
    free = "top-level ?e, empty ?e, holder-tool-none ?e"
    appears = "top-level ?e, empty ?e, holder-id ?e ?a, holder-grasp-none ?e, holder-tool-none ?e"
    out.append(schema(
        "pick", "pick", "arm ?e Object, object ?o Object",
        f"{free}, holder-id ?e ?a, top-level ?o, location-table ?o, localized-true ?o, holder-id-none ?o",
        extra="?a Manipulator",
        add="holder-id ?o ?a, holder-grasp-top ?o, holder-tool-none ?o, location-held ?o, localized-false ?o",
        delete=f"{appears}, holder-id-none ?o, location-table ?o, localized-true ?o",
        covers=(LOCALIZE_OBJECT,)))
    for g, allowed in PLACE_FROM.items():
        out.append(schema(
            f"place-from-{g}", "place", "arm ?o Object",
            f"top-level ?o, holder-id ?o ?a, holder-grasp-{g} ?o, holder-tool-none ?o, empty-of ?e ?a"
            + (f", {allowed}" if allowed else ""),
            extra="?a Manipulator, ?e Object",
            add=f"{appears}, holder-id-none ?o, location-table ?o",
            delete=f"holder-id ?o ?a, holder-grasp-{g} ?o, holder-tool-none ?o, location-held ?o",
            covers=(UPRIGHT,)))
    for g in GRASPS:
        out.append(schema(
            f"handover-from-{g}", "handover", "giver ?o Object, taker ?e Object",
            f"top-level ?o, holder-id ?o ?a, holder-grasp-{g} ?o, holder-tool-none ?o, {free}, "
            f"holder-id ?e ?b, empty-of ?f ?a",
            extra="?a Manipulator, ?b Manipulator, ?f Object",
            add=f"holder-id ?o ?b, holder-grasp-{FLIP[g]} ?o, "
                "top-level ?f, empty ?f, holder-id ?f ?a, holder-grasp-none ?f, holder-tool-none ?f",
            delete=f"holder-id ?o ?a, holder-grasp-{g} ?o, "
                   "top-level ?e, empty ?e, holder-id ?e ?b, holder-grasp-none ?e, holder-tool-none ?e"))
    out.append(schema(
        "pick_tool", "pick_tool", "arm ?e Object, tool ?t Tool",
        f"{free}, top-level ?t, location-table ?t, localized-true ?t",
        add="holder-tool ?e ?t, location-held ?t, localized-false ?t",
        delete="holder-tool-none ?e, top-level ?t, location-table ?t, localized-true ?t",
        covers=(LOCALIZE_TOOL,)))
    out.append(schema(
        "place_tool", "place_tool", "arm ?e Object", "top-level ?e, empty ?e, holder-tool ?e ?t",
        extra="?t Tool",
        add="holder-tool-none ?e, holder-grasp-none ?e, top-level ?t, location-table ?t",
        delete="holder-tool ?e ?t, holder-grasp-top ?e, holder-grasp-bottom ?e, location-held ?t"))
    out.append(schema(
        "pick_screw", "pick_screw", "arm ?e Object, screw ?s Object, feeder ?f Fixture",
        f"top-level ?e, empty ?e, holder-tool ?e ?t, {_SCREW_PICK}", extra="?t Tool, ?k Integer, ?k2 Integer",
        add=_SCREW_PICK_ADD, delete=_SCREW_PICK_DEL, covers=(LOCALIZE_FEEDER,)))
    out.append(schema(
        "screw", "screw", "driver ?e Object, holder ?b Object, screw ?s Object",
        f"top-level ?e, empty ?e, holder-tool ?e ?t, top-level ?b, holder-grasp-bottom ?b, {_SCREW}",
        extra="?t Tool, ?n Integer, ?l Object",
        add=_SCREW_ADD, delete=_SCREW_DEL, covers=(HELD_FROM_BELOW,)))
    out.append(schema(
        "assemble", "assemble", "arm ?b Object, lid ?l Object",
        f"top-level ?b, kind-box ?b, holder-grasp-bottom ?b, lid-none ?b, {_LID}, holder-id-none ?l",
        add="lid ?b ?l", delete=f"lid-none ?b, {_LID}, holder-id-none ?l"))
    return out


def cell_schemas() -> CellSchemas:
    """What the PDDL exporter reads for this cell's domains (the registered service)."""
    return CellSchemas(ORIGINAL, original_schemas(), HARMONIZED, harmonized_schemas(), HARMONIZED_AS,
                       HOLDER_STATIC, level="L1")
