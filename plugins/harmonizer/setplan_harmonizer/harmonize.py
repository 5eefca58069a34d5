"""harmonize(domain): the optimized domain, with the overall goal kept firm (paper, 3.4).

Only intermediate goals get easier: the goal test translates the state back and asks the
original domain, so a plan of the harmonized domain reaches exactly the original goal.
"""
from __future__ import annotations

from dataclasses import replace

from setplan.concepts import Composite, ConceptBase
from setplan.domain import Domain, Translation
from setplan.state import State

from .analysis import analyze
from .concepts import (
    held_depth_goal_count,
    translate_concept,
    translate_goal,
    union_members,
)
from .plan_translation import translate_plan
from .reformulation import HOLDER_PREFIX, Reformulation
from .translation import Translator
from .wrapping import holder_aware_levels, is_affected, role_kind, wrap

REPORT_KEY = "harmonizer"


def _moved_roles(concept, refs) -> dict[str, str]:
    taken = {r.role for r in refs}
    inherits = {i for r in refs for i in r.inherits}
    moved = {}
    for c in union_members(concept):
        if isinstance(c, Composite):
            for r in c.roles:
                if r not in taken:
                    moved[r] = HOLDER_PREFIX + r + (f" (and inherited as {r})" if r in inherits else "")
    return moved


def _promoted(concept_base: str, tr) -> str:
    return ", ".join(r.role for r in tr.roles_of[concept_base])



def inheritance_hints(domain: Domain, refs: list[Reformulation]) -> list[str]:
    """Likely missing role inheritance: the overall goal asks a role r of an element base E,
    E is held in a holder whose base has r, and neither ArrayOf(inherits=) nor E's
    ConceptBase(inherits=) declares it. A held E then never meets the goal through its
    holder (the plan stays long, and nothing else says why); where "held by something at X"
    really is "at X", the declaration is missing (where it is not, the hint can be ignored)."""
    from setplan.concepts import ArrayOf, Union

    def composites(c):
        if isinstance(c, Union):
            for m in c.members:
                yield from composites(m)
        elif isinstance(c, Composite):
            yield c
            for sub in c.roles.values():
                yield from composites(sub.element if isinstance(sub, ArrayOf) else sub)
        elif isinstance(c, ArrayOf):
            yield from composites(c.element)

    roles_of: dict[str, set[str]] = {}
    concepts = list(domain.concepts.values()) + list(domain.goal)
    concepts += [r.concept for op in domain.operators for r in list(op.inputs) + list(op.outputs)]
    for c in concepts:
        for comp in composites(c):
            roles_of.setdefault(comp.base, set()).update(comp.roles)
    for inst in domain.initial:
        roles_of.setdefault(inst.base, set()).update(k for k, _ in inst.role_items())
    wanted: dict[str, set[str]] = {}
    for g in domain.goal:
        for comp in composites(g):
            wanted.setdefault(comp.base, set()).update(comp.roles)
    hints = []
    for ref in refs:
        declared = set(ref.inherits)
        for r in sorted((wanted.get(ref.element_base, set()) & roles_of.get(ref.holder_base, set())) - declared):
            if r == ref.role:
                continue
            hints.append(f"the goal asks {ref.element_base}.{r}, and {ref.element_base} is held in "
                         f"{ref.holder_base}.{ref.role}, whose holder has {r!r}; no inherits declares it, so a "
                         f"held {ref.element_base} never meets the goal through its holder. If a held "
                         f"{ref.element_base} is where its {ref.holder_base} is, declare "
                         f"ArrayOf(..., inherits=({r!r},)) on {ref.holder_base}.{ref.role} or "
                         f"ConceptBase({ref.element_base!r}, inherits=({r!r},))")
    return hints


def harmonize(domain: Domain) -> Domain:
    analysis = analyze(domain)
    if not analysis.reformulations:
        reason = "no composite concept over another base holds a goal-base concept"
        if analysis.skipped:
            reason = "no candidate could be reformulated (see skipped)"
        report = {"changed": False, "goal_bases": analysis.goal_bases, "reformulations": [],
                  "chains": [], "concepts": [], "empty_extensions": [], "wrapped_operators": [],
                  "state_view_operators": [], "skipped": analysis.skipped, "reason": reason}
        return replace(domain, notes=dict(domain.notes, **{REPORT_KEY: report}))

    tr = Translator(analysis.reformulations)
    bases = dict(domain.bases)
    extensions = []
    for ref in analysis.reformulations:
        if ref.may_be_empty:
            base = bases.get(ref.target) or ConceptBase(ref.target)
            bases[ref.target] = base.extended()
            extensions.append({"base": ref.target, "holder_base": ref.holder_base,
                               "role": ref.role,
                               "empty_concept": f"{{∅}} × ∏ {ref.holder_base} roles except "
                                                f"{ref.role!r} (as holder.<r>)",
                               "empty_id": ref.empty_id("<holder id>")})

    operators, wrapped_report, view_report, concept_report, seen = [], [], [], [], set()
    aware = holder_aware_levels(domain.operators, tr)
    for op in domain.operators:
        if not is_affected(op, tr):
            operators.append(wrap(op, tr, view_only=True))
            view_report.append({"name": op.name, "level": op.level})
            continue
        new = wrap(op, tr, holder_aware=op.level in aware)
        operators.append(new)
        roles = {}
        for old_role, new_role in list(zip(op.inputs, new.inputs)) + list(zip(op.outputs, new.outputs)):
            direction = "in" if old_role in op.inputs else "out"
            kind = role_kind(old_role.concept.base, tr)
            roles[f"{direction}:{old_role.name}"] = kind
            if kind == "holder":
                before, after = repr(old_role.concept), repr(new_role.concept)
                refs = tr.roles_of[old_role.concept.base]
                if before not in seen:
                    seen.add(before)
                    concept_report.append({
                        "where": f"{op.name}.{old_role.name}", "before": before, "after": after,
                        "before_base": old_role.concept.base, "after_base": new_role.concept.base,
                        "moved_roles": _moved_roles(old_role.concept, refs),
                        "promoted_from": _promoted(old_role.concept.base, tr),
                        "with_empty": any(getattr(m, "empty", False)
                                          for m in union_members(new_role.concept))})
        wrapped_report.append({"name": op.name, "level": op.level, "cost": op.cost,
                               "kind": op.kind, "wrapped_from": op.name, "roles": roles,
                               "held_elements_bind": op.level not in aware})
    for name, concept in domain.concepts.items():
        if concept.base in tr.holder_bases and repr(concept) not in seen:
            after = translate_concept(concept, tr)
            seen.add(repr(concept))
            concept_report.append({"where": f"concept:{name}", "before": repr(concept),
                                   "after": repr(after), "before_base": concept.base,
                                   "after_base": after.base,
                                   "moved_roles": _moved_roles(concept, tr.roles_of[concept.base]),
                                   "promoted_from": _promoted(concept.base, tr),
                                   "with_empty": any(getattr(m, "empty", False)
                                                     for m in union_members(after))})
    initial = tr.forward_state(domain.initial)
    report = {"changed": True, "goal_bases": analysis.goal_bases,
              "reformulations": [r.to_json() for r in analysis.reformulations],
              "chains": [" -> ".join(c) for c in analysis.chains()],
              "concepts": concept_report, "empty_extensions": extensions,
              "wrapped_operators": wrapped_report, "state_view_operators": view_report,
              "skipped": analysis.skipped, "holder_aware_levels": sorted(aware),
              "initial": {"before": len(domain.initial), "after": len(initial)},
              "inheritance_hints": inheritance_hints(domain, analysis.reformulations)}
    original = domain

    def goal_test(state: State) -> bool:
        return original.goal_holds(tr.back_state(state))

    concepts = {n: translate_concept(c, tr) for n, c in domain.concepts.items()}
    heuristics = dict(domain.heuristics, **{"held-depth": held_depth_goal_count})
    # the roles that hold an original holder's identity (holder.id, holder.holder.id, ...):
    # the planner's symmetry reduction swaps them with the ids (two empty holders' slots are
    # interchangeable though their holder.id differs)
    depth = max((len(c) - 1 for c in analysis.chains()), default=1)
    identity_roles = tuple(HOLDER_PREFIX * k + "id" for k in range(1, max(depth, 1) + 1))
    result = replace(domain, bases=bases, operators=operators, initial=initial, heuristics=heuristics,
                     goal=[translate_goal(c, tr) for c in domain.goal], concepts=concepts, goal_test=goal_test,
                     translation=Translation(state=tr.back_state, plan=translate_plan, report=report), original=domain,
                     notes=dict(domain.notes, **{REPORT_KEY: report, "identity_roles": identity_roles}))
    return result


def translator_of(domain: Domain) -> Translator | None:
    """The translator of a harmonized domain, rebuilt from its (JSON-able) report."""
    report = domain.notes.get(REPORT_KEY) or {}
    if not report.get("changed"):
        return None
    return Translator([Reformulation.from_json(r) for r in report["reformulations"]])
