"""Reformulated concepts: C' = ∏ element roles × ∏ holder's other roles (paper, 3.4).

A holder concept over another base becomes a concept over the element's base: its element
part (the direct role's concept, or the array's element concept) with the holder's other
roles moved to `holder.<r>`; a possibly empty array adds {∅} × ∏ holder roles. Array length
bounds above one are not expressible per instance; wrappers check them on the regrouped
holder, so bindings stay exact.
"""
from __future__ import annotations

from setplan.concepts import (ArrayOf, Composite, Concept, EmptyElement, Everything, FiniteSet,
                              Union)

from .analysis import Reformulation
from .translation import H_BASE, H_ID, H_ROLE, HOLDER, Translator

SYMBOL = "Symbol"


def holder_roles(concept: Composite | None, ref: Reformulation) -> dict[str, Concept]:
    roles: dict[str, Concept] = {}
    if concept is not None:
        roles = {HOLDER + r: c for r, c in concept.roles.items() if r != ref.role}
        if concept.ids is not None:
            roles[H_ID] = FiniteSet(SYMBOL, concept.ids)
    roles[H_BASE] = FiniteSet(SYMBOL, [ref.holder_base])
    roles[H_ROLE] = FiniteSet(SYMBOL, [ref.role])
    return roles


def _label(concept: Composite | None, ref: Reformulation, suffix: str = "") -> str:
    name = (concept.name if concept is not None and concept.name else ref.holder_base)
    return f"{name}{suffix}@{ref.element_base}"


def _element_parts(element: Concept, hroles: dict, label: str, ref: Reformulation) -> list[Concept]:
    if isinstance(element, Union):
        return [p for m in element.members for p in _element_parts(m, hroles, label, ref)]
    if isinstance(element, Composite):
        return [Composite(ref.element_base, {**element.roles, **hroles}, element.ids,
                          element.empty, label)]
    # Everything and kinds without roles: only the holder roles constrain (wrappers recheck)
    return [Composite(ref.element_base, dict(hroles), None, False, label)]


def translate_holder(concept: Composite | None, ref: Reformulation) -> Concept:
    """C' for one holder composite (None: the whole holder base)."""
    hroles = holder_roles(concept, ref)
    sub = None if concept is None else concept.roles.get(ref.role)
    parts: list[Concept] = []
    empty_ok = ref.may_be_empty
    if sub is None:
        parts.append(Composite(ref.element_base, dict(hroles), None, False, _label(concept, ref)))
    elif ref.array and isinstance(sub, ArrayOf):
        if sub.effective_max != 0 and not sub.element.is_empty_set():
            parts += _element_parts(sub.element, hroles, _label(concept, ref), ref)
        empty_ok = empty_ok and sub.min_len == 0
    else:
        parts += _element_parts(sub, hroles, _label(concept, ref), ref)
        empty_ok = False
    if empty_ok:
        parts.append(EmptyElement(ref.element_base, dict(hroles), _label(concept, ref, "∅")))
    if not parts:      # no instance can be in it: keep an empty set over the new base
        return FiniteSet(ref.element_base, [])
    return parts[0] if len(parts) == 1 else Union(parts)


def translate_concept(concept: Concept, translator: Translator) -> Concept:
    """The concept as it reads in the harmonized domain (unchanged if not over a holder base)."""
    ref = translator.by_holder.get(concept.base)
    if ref is None:
        return concept
    if isinstance(concept, Union):
        parts: list[Concept] = []
        for m in concept.members:
            t = translate_concept(m, translator)
            parts.extend(t.members if isinstance(t, Union) else (t,))
        return parts[0] if len(parts) == 1 else Union(parts)
    if isinstance(concept, Composite):
        if concept.empty:
            return FiniteSet(ref.element_base, [])
        return translate_holder(concept, ref)
    if isinstance(concept, Everything):
        return translate_holder(None, ref)
    return translate_holder(None, ref)     # other kinds: widest form, wrappers recheck


def union_members(concept: Concept) -> list[Concept]:
    return list(concept.members) if isinstance(concept, Union) else [concept]
