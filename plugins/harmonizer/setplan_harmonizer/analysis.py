"""Find the holder concepts to re-express in a goal base (paper, 3.4, steps 1-2), at any depth.

Only concepts the planner binds or produces matter: operator role concepts, named domain
concepts, and the top-level instances of the initial state. A holder base is reformulated
when a role of it holds (directly or as an array) elements of a goal base, or of a holder
base that is itself reformulated: chains of holders end in a goal base. Several roles of one
holder base are reformulated together when they end in the same goal base. Every candidate
that is not taken is reported with the reason.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from setplan.concepts import ArrayOf, Composite, Concept, Everything, Instance, Union
from setplan.domain import BUILTIN_BASES, Domain

from .reformulation import Reformulation
from .translation import NotTranslatable, Translator, chain


@dataclass
class Analysis:
    goal_bases: list[str]
    reformulations: list[Reformulation]
    skipped: list[dict] = field(default_factory=list)

    def chains(self) -> list[list[str]]:
        """Every holder chain, outermost first, ending in its goal base."""
        by_holder: dict[str, list[Reformulation]] = {}
        for r in self.reformulations:
            by_holder.setdefault(r.holder_base, []).append(r)
        inner = {r.element_base for r in self.reformulations}
        out: list[list[str]] = []

        def walk(base: str, path: list[str]) -> None:
            refs = by_holder.get(base)
            if not refs:
                out.append(path + [base])
                return
            for r in refs:
                walk(r.element_base, path + [f"{base}.{r.role}"])
        for hb in sorted(set(by_holder) - inner):
            walk(hb, [])
        return out


@dataclass
class _Candidate:
    array: set = field(default_factory=set)
    may_be_empty: bool = False
    sources: list = field(default_factory=list)
    inherits: set = field(default_factory=set)


def _bases_of_goal(goal) -> list[str]:
    return sorted({c.base for c in goal})


def _composites(concept: Concept):
    if isinstance(concept, Union):
        for m in concept.members:
            yield from _composites(m)
    elif isinstance(concept, Composite):
        yield concept


def _sub_base(sub: Concept) -> str | None:
    """The base of what a role holds, when it holds instances (not values)."""
    base = None
    if isinstance(sub, (Composite, Everything)) or (isinstance(sub, Union) and all(isinstance(m, (Composite, Everything)) for m in sub.members)):
        base = sub.base
    if base is None or base in BUILTIN_BASES or base.startswith("Array["):
        return None
    return base


def _visit_concept(concept: Concept, where: str, found: dict) -> None:
    for comp in _composites(concept):
        if comp.empty:
            continue
        for role, sub in comp.roles.items():
            if isinstance(sub, ArrayOf):
                eb = _sub_base(sub.element)
                if eb is None or eb == comp.base:
                    continue
                cand = found.setdefault((comp.base, role, eb), _Candidate())
                cand.array.add(True)
                cand.may_be_empty |= sub.may_be_empty()
                cand.inherits |= set(sub.inherits)
                cand.sources.append(where)
                _visit_concept(sub.element, where, found)
            else:
                eb = _sub_base(sub)
                if eb is None or eb == comp.base:
                    continue
                cand = found.setdefault((comp.base, role, eb), _Candidate())
                cand.array.add(False)
                cand.sources.append(where)
                _visit_concept(sub, where, found)


def _visit_instance(inst: Instance, where: str, found: dict) -> None:
    for role, value in inst.role_items():
        if isinstance(value, Instance) and value.base != inst.base:
            cand = found.setdefault((inst.base, role, value.base), _Candidate())
            cand.array.add(False)
            cand.sources.append(where)
            _visit_instance(value, where, found)
        elif isinstance(value, tuple) and value and all(isinstance(v, Instance) for v in value):
            bases = {v.base for v in value}
            if len(bases) == 1 and inst.base not in bases:
                cand = found.setdefault((inst.base, role, bases.pop()), _Candidate())
                cand.array.add(True)
                cand.sources.append(where)
                for v in value:
                    _visit_instance(v, where, found)


def _empty_arrays(inst: Instance, found: dict) -> None:
    """An empty array in the initial state also makes that array possibly empty."""
    for role, value in inst.role_items():
        if value == ():
            for (hb, r, _eb), cand in found.items():
                if hb == inst.base and r == role and True in cand.array:
                    cand.may_be_empty = True
        elif isinstance(value, Instance):
            _empty_arrays(value, found)
        elif isinstance(value, tuple):
            for v in value:
                if isinstance(v, Instance):
                    _empty_arrays(v, found)


def _skip(skipped: list, hb: str, role: str, eb: str, reason: str) -> None:
    skipped.append({"holder_base": hb, "role": role, "element_base": eb, "reason": reason})


def _reaches(edges: dict, start: str, goal: str) -> bool:
    seen, todo = set(), [start]
    while todo:
        b = todo.pop()
        if b == goal:
            return True
        if b in seen:
            continue
        seen.add(b)
        todo.extend(e for (_r, e) in edges.get(b, ()))
    return False


def _select(found: dict, goal: set, bases: dict, skipped: list, dropped: set) -> list[Reformulation]:
    """Holder roles that reach a goal base, without cycles, one goal base per holder base."""
    usable = {}
    for key, cand in sorted(found.items()):
        hb, role, eb = key
        if hb in goal or hb in dropped:
            continue
        if len(cand.array) > 1:
            _skip(skipped, hb, role, eb, "used both as a direct role and as an array")
            continue
        usable[key] = cand
    # holder bases that reach a goal base, in rounds (round 1: roles straight into a goal base)
    rank: dict[str, int] = {b: 0 for b in goal}
    changed, n = True, 0
    while changed:
        changed, n = False, n + 1
        for (hb, _role, eb) in usable:
            if hb not in rank and eb in rank and rank[eb] < n:
                rank[hb] = n
                changed = True
    edges: dict[str, list[tuple[str, str]]] = {}
    pending = []
    for (hb, role, eb) in usable:
        if hb not in rank:
            continue
        if eb not in rank:
            _skip(skipped, hb, role, eb, f"{eb!r} is neither a goal base nor a reformulated holder base")
        elif rank[eb] < rank[hb]:
            edges.setdefault(hb, []).append((role, eb))
        else:
            pending.append((hb, role, eb))
    for hb, role, eb in pending:                    # roles between holders of the same rank
        if _reaches(edges, eb, hb):
            _skip(skipped, hb, role, eb, f"a cycle of holders: {eb!r} already holds {hb!r}")
        else:
            edges.setdefault(hb, []).append((role, eb))
    # the goal base each holder base ends in, innermost first
    target: dict[str, str] = {b: b for b in goal}
    refs: list[Reformulation] = []
    for hb in sorted(edges, key=lambda b: (rank[b], b)):
        options = sorted(edges[hb])
        ends = {}
        for role, eb in options:
            if eb in target:
                ends.setdefault(target[eb], []).append((role, eb))
        if not ends:
            for role, eb in options:
                _skip(skipped, hb, role, eb, f"{eb!r} was not reformulated")
            continue
        weight = {t: sum(len(usable[(hb, r, e)].sources) for r, e in rs) for t, rs in ends.items()}
        chosen = max(sorted(ends), key=lambda t: weight[t])
        for t, rs in sorted(ends.items()):
            if t != chosen:
                for role, eb in rs:
                    _skip(skipped, hb, role, eb, f"ends in goal base {t!r} while the other roles of "
                                                 f"{hb!r} end in {chosen!r}: a holder is read in one base")
        for role, eb in options:
            if eb not in target:
                _skip(skipped, hb, role, eb, f"{eb!r} was not reformulated")
        target[hb] = chosen
        for role, eb in ends[chosen]:
            cand = usable[(hb, role, eb)]
            declared = set(cand.inherits) | set(getattr(bases.get(eb), "inherits", ()) or ())
            is_array = cand.array == {True}
            refs.append(Reformulation(hb, role, eb, is_array, cand.may_be_empty and is_array,
                                      tuple(sorted(set(cand.sources))), tuple(sorted(declared)),
                                      chosen))
    return refs


def _initial_problems(domain: Domain, refs: list[Reformulation]) -> dict[str, str]:
    """Holder bases whose initial instances cannot be re-expressed, with the reason."""
    tr = Translator(refs)
    bad: dict[str, str] = {}
    images: list[Instance] = []
    for inst in domain.initial:
        try:
            images.extend(tr.forward_instance(inst))
        except NotTranslatable as exc:
            bad.setdefault(inst.base, f"initial instance {inst.id!r} cannot be re-expressed: {exc}")
    if bad:
        return bad
    seen: dict[str, Instance] = {}
    for img in images:
        if img.id in seen:
            culprit = next((c[1] for c in _chain_of(img)), None) or next(
                (c[1] for c in _chain_of(seen[img.id])), img.base)
            bad.setdefault(culprit, f"element ids clash with top-level ids: [{img.id!r}]")
        seen[img.id] = img
    return bad


def _chain_of(inst: Instance):
    return chain(inst)


def analyze(domain: Domain) -> Analysis:
    goal = set(_bases_of_goal(domain.goal))
    found: dict = {}
    for op in domain.operators:
        for role in list(op.inputs) + list(op.outputs):
            _visit_concept(role.concept, f"{op.name}.{role.name}", found)
    for name, concept in domain.concepts.items():
        _visit_concept(concept, f"concept:{name}", found)
    for inst in domain.initial:
        _visit_instance(inst, f"initial:{inst.id}", found)
    for inst in domain.initial:
        _empty_arrays(inst, found)
    dropped: set[str] = set()
    reasons: list[tuple[Reformulation, str]] = []
    while True:
        skipped: list[dict] = []
        refs = _select(found, goal, dict(domain.bases), skipped, dropped)
        problems = _initial_problems(domain, refs)
        if not problems:
            break
        dropped |= set(problems)
        reasons += [(r, problems[r.holder_base]) for r in refs if r.holder_base in problems]
    for ref, reason in reasons:
        _skip(skipped, ref.holder_base, ref.role, ref.element_base, reason)
    return Analysis(sorted(goal), refs, skipped)
