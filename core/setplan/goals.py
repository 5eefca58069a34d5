"""Intermediate goals: what an abstract step hands down to the next level.

A step's goal is its output concepts narrowed to what the step produced: the produced
identity and the atomic values of the roles the output concept names. Roles the output
concept leaves open stay open, so a more detailed level is free to choose poses, grasps and
configurations.
"""
from __future__ import annotations

from typing import Any

from .concepts import ArrayOf, Composite, Concept, FiniteSet, Instance, Union


def _is_atomic(value: Any) -> bool:
    if isinstance(value, (str, int, bool)) or value is None:
        return True
    return isinstance(value, tuple) and all(_is_atomic(v) for v in value)


def pin(value: Any, concept: Concept) -> Concept:
    """The part of `concept` that agrees with `value` on everything `concept` names."""
    if isinstance(concept, Composite) and isinstance(value, Instance):
        roles = {r: pin(value.roles[r], c) for r, c in concept.roles.items() if r in value.roles}
        return Composite(value.base, roles, ids={value.id}, empty=value.empty, name=concept.name)
    if isinstance(concept, ArrayOf) and isinstance(value, tuple):
        if not value:
            return ArrayOf(concept.element, 0, 0)
        return ArrayOf(Union([pin(v, concept.element) for v in value]), len(value), len(value))
    if _is_atomic(value):
        return FiniteSet(concept.base, [value])
    return concept


def step_goal(step, outcome) -> list[Concept]:
    """The goal concepts that refining `step` must meet (the operator may override)."""
    op = step.operator
    if op.goal is not None:
        return list(op.goal(step, outcome))
    goal: list[Concept] = []
    for role in op.outputs:
        value = outcome.outputs[role.name]
        for inst in value if isinstance(value, tuple) else (value,):
            goal.append(pin(inst, role.concept))
    return goal
