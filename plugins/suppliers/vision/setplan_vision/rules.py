"""How a cell uses the vision supplier's estimates, as rules on other parties' skills.

The paper's rules: localize before every pick, tool pick or screw pickup, and the estimate is
spent by the interaction (what the arm then holds, or the feeder it took from, counts as not
localized). A cell that plans with noisy initial positions registers them with
`localize_first(register, cell=NAME)`, scoped to its own domains.
"""
from __future__ import annotations

from setplan import Outcome


def localized(role: str):
    return lambda b, s: bool(b[role].get("localized"))


def spend(role: str, output: str):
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


def localize_first(register, cell: str | None = None) -> None:
    register.rule("pick", localized("object"), spend("object", "arm"), "localize the object before a pick",
                  cell=cell)
    register.rule("pick_tool", localized("tool"), spend("tool", "arm"), "localize the tool before a pick", cell=cell)
    register.rule("pick_screw", localized("feeder"), spend("feeder", "feeder"),
                  "localize the magazine before every screw pickup", cell=cell)
