"""Reformulated concepts: C' = ∏ element roles × ∏ holder's other roles (paper, 3.4).

A holder concept over another base becomes a concept over the element's base: its element
part (the direct role's concept, or the array's element concept) with the holder's other
roles moved to `holder.<r>`; a possibly empty array adds {∅} × ∏ holder roles. A role the
element inherits from its holder reads the holder's concept for that role. Where the
element base is itself a reformulated holder base, the element part is reformulated again,
down the chain to the goal base. Several reformulated roles give a union of their parts.
Array length bounds above one, and constraints on the value an element keeps while it
inherits, are not expressible per instance; wrappers check them on the regrouped holder, so
bindings stay exact.
"""
from __future__ import annotations

from setplan.concepts import (
    ArrayOf,
    Composite,
    Concept,
    EmptyElement,
    Everything,
    FiniteSet,
    Instance,
    Union,
    more_detailed,
)

from .reformulation import Reformulation
from .translation import H_BASE, H_ID, H_ROLE, HOLDER, Translator, depth

SYMBOL = "Symbol"


def holder_roles(concept: Composite | None, ref: Reformulation, taken: set[str] | None = None) -> dict[str, Concept]:
    taken = {ref.role} if taken is None else taken
    roles: dict[str, Concept] = {}
    if concept is not None:
        roles = {HOLDER + r: c for r, c in concept.roles.items() if r not in taken}
        if concept.ids is not None:
            roles[H_ID] = FiniteSet(SYMBOL, concept.ids)
    roles[H_BASE] = FiniteSet(SYMBOL, [ref.holder_base])
    roles[H_ROLE] = FiniteSet(SYMBOL, [ref.role])
    return roles


def _label(concept: Composite | None, ref: Reformulation, suffix: str = "") -> str:
    name = (concept.name if concept is not None and concept.name else ref.holder_base)
    return f"{name}{suffix}@{ref.element_base}"


def _inherited(concept: Composite | None, ref: Reformulation) -> dict[str, Concept]:
    if concept is None:
        return {}
    return {r: concept.roles[r] for r in ref.inherits if r in concept.roles}


def _element_parts(element: Concept, hroles: dict, inherited: dict, label: str,
                   ref: Reformulation) -> list[Concept]:
    if isinstance(element, Union):
        return [p for m in element.members for p in _element_parts(m, hroles, inherited, label, ref)]
    if isinstance(element, Composite):
        own = {r: c for r, c in element.roles.items() if r not in ref.inherits}
        return [Composite(ref.element_base, {**own, **inherited, **hroles}, element.ids,
                          element.empty, label)]
    # Everything and kinds without roles: only the holder roles constrain (wrappers recheck)
    return [Composite(ref.element_base, {**inherited, **hroles}, None, False, label)]


def _parts_of_role(concept: Composite | None, ref: Reformulation, taken: set[str]) -> list[Concept]:
    hroles = holder_roles(concept, ref, taken)
    inherited = _inherited(concept, ref)
    sub = None if concept is None else concept.roles.get(ref.role)
    parts: list[Concept] = []
    empty_ok = ref.may_be_empty
    label = _label(concept, ref)
    if sub is None:
        parts.append(Composite(ref.element_base, {**inherited, **hroles}, None, False, label))
    elif ref.array and isinstance(sub, ArrayOf):
        if sub.effective_max != 0 and not sub.element.is_empty_set():
            parts += _element_parts(sub.element, hroles, inherited, label, ref)
        empty_ok = empty_ok and sub.min_len == 0
    else:
        parts += _element_parts(sub, hroles, inherited, label, ref)
        empty_ok = False
    out: list[Concept] = []
    for p in parts:
        out.extend(_members(p))
    if empty_ok:
        out.append(EmptyElement(ref.target, dict(hroles), _label(concept, ref, "∅")))
    return out


def _members(concept: Concept) -> list[Concept]:
    return list(concept.members) if isinstance(concept, Union) else [concept]


def translate_holder(concept: Composite | None, ref: Reformulation | list[Reformulation],
                     translator: Translator | None = None) -> Concept:
    """C' for one holder composite (None: the whole holder base), over its goal base."""
    refs = ref if isinstance(ref, list) else [ref]
    taken = {r.role for r in refs}
    parts: list[Concept] = []
    for r in refs:
        for p in _parts_of_role(concept, r, taken):
            if translator is not None and p.base in translator.holder_bases:
                parts.extend(_members(translate_concept(p, translator)))
            else:
                parts.append(p)
    if not parts:      # no instance can be in it: keep an empty set over the new base
        return FiniteSet(refs[0].target, [])
    return parts[0] if len(parts) == 1 else Union(parts)


def translate_concept(concept: Concept, translator: Translator) -> Concept:
    """The concept as it reads in the harmonized domain (unchanged if not over a holder base)."""
    refs = translator.roles_of.get(concept.base)
    if refs is None:
        return concept
    if isinstance(concept, Union):
        parts: list[Concept] = []
        for m in concept.members:
            parts.extend(_members(translate_concept(m, translator)))
        return parts[0] if len(parts) == 1 else Union(parts)
    if isinstance(concept, Composite):
        if concept.empty:
            # the ∅ element of a holder nested in another: the same ∅ element, read in the
            # goal base (as the translator makes it); an original ∅ holder has no image
            if any(r.startswith(HOLDER) for r in concept.roles):
                return EmptyElement(refs[0].target, dict(concept.roles), concept.name)
            return FiniteSet(refs[0].target, [])
        return translate_holder(concept, list(refs), translator)
    if isinstance(concept, Everything):
        return translate_holder(None, list(refs), translator)
    return translate_holder(None, list(refs), translator)     # other kinds: widest form, wrappers recheck


def union_members(concept: Concept) -> list[Concept]:
    return list(concept.members) if isinstance(concept, Union) else [concept]


class Unheld(Composite):
    """The members of a goal concept that no holder holds: the overall goal as it reads in
    the harmonized domain. The original goal is met by top-level instances only; a held
    element of the harmonized domain stands for an instance nested in its holder, so it
    meets no goal concept, however its (inherited) roles read. Goal counting then stays
    informative where inherited roles already agree with the goal."""

    def __init__(self, concept: Composite) -> None:
        super().__init__(concept.base, concept.roles, concept.ids, concept.empty, concept.name)
        self.concept = concept

    def contains(self, value) -> bool:
        return not (isinstance(value, Instance) and H_ID in value.roles) and super().contains(value)

    def _included_in(self, other: Concept) -> bool | None:
        if more_detailed(self.concept, other):
            return True               # a subset of the goal concept, so of anything above it
        return None

    def _includes(self, other: Concept) -> bool | None:
        if other.is_empty_set():
            return True
        if isinstance(other, Unheld) and more_detailed(other.concept, self.concept):
            return True
        return None

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Unheld) and self.concept == other.concept

    def __hash__(self) -> int:
        return hash(("Unheld", self.concept))

    def __repr__(self) -> str:
        return f"unheld {self.concept!r}"


def translate_goal(concept: Concept, translator: Translator) -> Concept:
    """A goal concept over a base that holders hold, restricted to unheld elements."""
    if isinstance(concept, Composite) and concept.base in translator.element_bases:
        return Unheld(concept)
    return concept


def held_depth_goal_count(goal, goal_holds):
    """A heuristic for harmonized domains (registered as "held-depth"): goal count plus, for
    each overall goal concept (`Unheld`) whose element is still held, the depth it is held
    at - each holder level has to be left by some step. Not admissible (one step may free
    several elements); it keeps A* from expanding every order of the releases."""
    from setplan.planning.heuristics import GoalCount

    base = GoalCount(goal, goal_holds)
    firm = [c for c in goal or () if isinstance(c, Unheld) and c.ids and len(c.ids) == 1]

    def h(state) -> float:
        extra = 0
        for c in firm:
            inst = state.get(next(iter(c.ids)))
            if inst is not None:
                extra += depth(inst)
        return base(state) + extra
    return h
