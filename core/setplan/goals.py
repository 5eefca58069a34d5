"""Intermediate goals: what an abstract step hands down to the next level.

A step's goal is its output concepts narrowed to what the step produced: the produced
identity and the atomic values of the roles the output concept names. Roles the output
concept leaves open stay open, so a more detailed level is free to choose poses, grasps and
configurations.
"""
from __future__ import annotations

from typing import Any

from .concepts import ArrayOf, Composite, Concept, FiniteSet, Instance, Union

_ATOM_TYPES = frozenset({str, int, bool, type(None)})
# values whose FiniteSet pin() may share: equal values of these exact types are the same value
# (True == 1, but bool is left out; so is any subclass)
_SHARED_TYPES = frozenset({str, int, type(None)})
_PINNED: dict[tuple[str, Any], FiniteSet] = {}
_PINNED_MAX = 4096


def _is_atomic(value: Any) -> bool:
    if isinstance(value, (str, int, bool)) or value is None:
        return True
    if type(value) is tuple and {*map(type, value)} <= _ATOM_TYPES:
        return True                  # a flat tuple of atoms, told at C speed (it may be long)
    return isinstance(value, tuple) and all(_is_atomic(v) for v in value)


def _pinned(base: str, value: Any) -> FiniteSet:
    """FiniteSet(base, [value]), shared between steps that pin the same value: a goal pins
    every role of every output, and a growing role (a holder's filled slots) is walked by
    each construction."""
    kind = type(value)
    if kind not in _SHARED_TYPES and not (kind is tuple and {*map(type, value)} <= _SHARED_TYPES):
        return FiniteSet(base, [value])
    key = (base, value)
    found = _PINNED.get(key)
    if found is None:
        if len(_PINNED) >= _PINNED_MAX:
            _PINNED.clear()
        found = _PINNED[key] = FiniteSet(base, [value])
    return found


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
        return _pinned(concept.base, value)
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
