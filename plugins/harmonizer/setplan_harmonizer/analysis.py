"""Find the holder concepts whose sub-concept lies in a goal base (paper, 3.4, step 1-2).

Only concepts the planner binds or produces matter: operator role concepts, named domain
concepts, and the top-level instances of the initial state. One role per holder base is
reformulated, so that every holder maps to one group of element instances.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from setplan.concepts import ArrayOf, Composite, Concept, Everything, Instance, Union
from setplan.domain import Domain

HOLDER_PREFIX = "holder."


@dataclass(frozen=True)
class Reformulation:
    holder_base: str
    role: str
    element_base: str
    array: bool                 # ArrayOf role (else a direct role)
    may_be_empty: bool          # the element base gets extended with ∅
    sources: tuple[str, ...] = ()

    def empty_id(self, holder_id: str) -> str:
        return f"∅.{holder_id}.{self.role}"

    def to_json(self) -> dict:
        return {"holder_base": self.holder_base, "role": self.role,
                "element_base": self.element_base, "array": self.array,
                "may_be_empty": self.may_be_empty, "sources": list(self.sources)}


@dataclass
class Analysis:
    goal_bases: list[str]
    reformulations: list[Reformulation]
    skipped: list[dict] = field(default_factory=list)


@dataclass
class _Candidate:
    array: set = field(default_factory=set)
    may_be_empty: bool = False
    sources: list = field(default_factory=list)


def _bases_of_goal(goal) -> list[str]:
    return sorted({c.base for c in goal})


def _composites(concept: Concept):
    if isinstance(concept, Union):
        for m in concept.members:
            yield from _composites(m)
    elif isinstance(concept, Composite):
        yield concept


def _visit_concept(concept: Concept, where: str, goal: set, found: dict) -> None:
    for comp in _composites(concept):
        if comp.base in goal or comp.empty:
            continue
        for role, sub in comp.roles.items():
            if isinstance(sub, ArrayOf) and sub.element.base in goal:
                cand = found.setdefault((comp.base, role, sub.element.base), _Candidate())
                cand.array.add(True)
                cand.may_be_empty |= sub.may_be_empty()
                cand.sources.append(where)
            elif isinstance(sub, (Composite, Union, Everything)) and sub.base in goal:
                cand = found.setdefault((comp.base, role, sub.base), _Candidate())
                cand.array.add(False)
                cand.sources.append(where)


def _visit_instance(inst: Instance, goal: set, found: dict) -> None:
    if inst.base in goal:
        return
    for role, value in inst.role_items():
        if isinstance(value, Instance) and value.base in goal:
            cand = found.setdefault((inst.base, role, value.base), _Candidate())
            cand.array.add(False)
            cand.sources.append(f"initial:{inst.id}")
        elif isinstance(value, tuple) and value and all(isinstance(v, Instance) for v in value):
            bases = {v.base for v in value}
            if len(bases) == 1 and bases <= goal:
                cand = found.setdefault((inst.base, role, bases.pop()), _Candidate())
                cand.array.add(True)
                cand.sources.append(f"initial:{inst.id}")


def translatable(inst: Instance, ref: Reformulation) -> bool:
    """Can this holder-base instance be re-expressed (and exactly back) under `ref`?"""
    if inst.base != ref.holder_base or inst.empty or not inst.has(ref.role):
        return False
    if any(r.startswith(HOLDER_PREFIX) for r in inst.roles):
        return False
    value = inst[ref.role]
    elems = value if ref.array else (value,)
    if not isinstance(elems, tuple) or (not elems and not ref.may_be_empty):
        return False
    return all(isinstance(e, Instance) and e.base == ref.element_base and not e.empty
               and not any(r.startswith(HOLDER_PREFIX) for r in e.roles) for e in elems)


def analyze(domain: Domain) -> Analysis:
    goal = set(_bases_of_goal(domain.goal))
    found: dict = {}
    for op in domain.operators:
        for role in list(op.inputs) + list(op.outputs):
            _visit_concept(role.concept, f"{op.name}.{role.name}", goal, found)
    for name, concept in domain.concepts.items():
        _visit_concept(concept, f"concept:{name}", goal, found)
    for inst in domain.initial:
        _visit_instance(inst, goal, found)
    # empty arrays in the initial state also make an array possibly empty
    for (hb, role, eb), cand in found.items():
        if True in cand.array:
            for inst in domain.initial.of_base(hb):
                if inst.get(role) == ():
                    cand.may_be_empty = True

    skipped: list[dict] = []
    by_holder: dict[str, list] = {}
    for key, cand in sorted(found.items()):
        hb, role, eb = key
        if len(cand.array) > 1:
            skipped.append({"holder_base": hb, "role": role, "element_base": eb,
                            "reason": "used both as a direct role and as an array"})
            continue
        by_holder.setdefault(hb, []).append(Reformulation(
            hb, role, eb, cand.array == {True}, cand.may_be_empty and cand.array == {True},
            tuple(sorted(set(cand.sources)))))
    refs: list[Reformulation] = []
    taken_ids = set(domain.initial.ids())
    for hb, options in sorted(by_holder.items()):
        options.sort(key=lambda r: (-len(r.sources), r.role))
        chosen = options[0]
        for other in options[1:]:
            skipped.append({"holder_base": hb, "role": other.role, "element_base": other.element_base,
                            "reason": f"one role per holder base; {chosen.role!r} was chosen"})
        bad = [i.id for i in domain.initial.of_base(hb) if not translatable(i, chosen)]
        if bad:
            skipped.append({"holder_base": hb, "role": chosen.role, "element_base": chosen.element_base,
                            "reason": f"initial instances cannot be re-expressed: {bad}"})
            continue
        new_ids = set()
        for h in domain.initial.of_base(hb):
            v = h[chosen.role]
            elems = v if chosen.array else (v,)
            new_ids |= {e.id for e in elems} if elems else {chosen.empty_id(h.id)}
        clash = sorted(new_ids & (taken_ids - {h.id for h in domain.initial.of_base(hb)}))
        if clash:
            skipped.append({"holder_base": hb, "role": chosen.role, "element_base": chosen.element_base,
                            "reason": f"element ids clash with top-level ids: {clash}"})
            continue
        refs.append(chosen)
    return Analysis(sorted(goal), refs, skipped)
