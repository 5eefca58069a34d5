"""Plans across the export: PDDL actions as model steps, and model steps as PDDL actions.

PDDL to the model needs only names.json (the first parameters of an action are the
operator's roles). The model to PDDL replays the plan on the facts: each step becomes the one
action of its operator whose role parameters are the step's bindings and whose precondition
holds; the further parameters come from the facts. A step no action matches is an error that
names it (the plan is not a plan of the export).
"""
from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

from setplan.planning import StepRef

from .encoding import ExportError, pddl_name
from .export import Export
from .strips import apply, ground

PddlAction = tuple[str, tuple[str, ...]]


def load_names(out: Path) -> dict:
    return json.loads((Path(out) / "names.json").read_text())


def steps_from_pddl(actions: Iterable[tuple[str, Sequence[str]]], names: Mapping) -> list[StepRef]:
    steps = []
    for k, (action, args) in enumerate(actions):
        entry = names["actions"].get(action.lower())
        if entry is None:
            raise ExportError(f"PDDL step {k}: unknown action {action!r}")
        roles = entry["roles"]
        try:
            bindings = {r: names["objects"][a.lower()] for r, a in zip(roles, args)}
        except KeyError as exc:
            raise ExportError(f"PDDL step {k} {action}: unknown object {exc}") from exc
        steps.append(StepRef(entry["operator"], bindings))
    return steps


def pddl_from_steps(export: Export, steps: Iterable[StepRef]) -> list[PddlAction]:
    facts = set(export.init)
    out: list[PddlAction] = []
    for k, step in enumerate(steps):
        found = []
        for s in export.schemas:
            if s.operator != step.operator:
                continue
            fixed = {var: pddl_name(step.bindings[role]) for role, var, _ in s.roles if role in step.bindings}
            if len(fixed) != len(s.roles):
                continue
            for b in ground(s, facts, fixed, export.base_of):
                found.append((s, b))
                break
        if not found:
            raise ExportError(f"step {k} {step.operator}({dict(step.bindings)}): no PDDL action applies")
        if len(found) > 1:
            raise ExportError(f"step {k} {step.operator}: cases {[s.name for s, _ in found]} all apply")
        s, b = found[0]
        facts = apply(s, facts, b)
        out.append((s.name, tuple(b[v] for v, _ in s.params)))
    return out
