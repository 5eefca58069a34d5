"""Wrapping operators: the original operator, seen through the isomorphism (paper, 3.4).

Each wrapper keeps the original's name, level, cost and kind, binds harmonized instances,
and calls the original precondition, parameter choices and implementation on the
back-translated binding and state, so the original's behaviour (and any opaque implementation) is reused
unchanged. A holder binds through its canonical instance only (no duplicate groundings).
On a level that models holders, a role that took a plain top-level element never binds a
held one (the original could not); on a level that does not model them (product-centric),
a held element is an element like any other: that is the relaxation of section 3.4, and the
output of the same identity stays in its holder.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from setplan.concepts import Instance
from setplan.goals import pin
from setplan.operators import (
    ApplyContext,
    InputRole,
    Operator,
    OperatorFailure,
    Outcome,
    OutputRole,
    Step,
)
from setplan.state import State

from .concepts import translate_concept, union_members
from .translation import HOLDER, NotTranslatable, Translator, chain

HOLDER_ROLE, ELEMENT_ROLE, OTHER_ROLE = "holder", "element", "other"
ORIGINAL_BINDING = "harmonizer.original_binding"


def role_kind(concept_base: str, tr: Translator) -> str:
    if concept_base in tr.holder_bases:
        return HOLDER_ROLE
    if concept_base in tr.element_bases:       # a goal base that holders hold
        return ELEMENT_ROLE
    return OTHER_ROLE


def is_affected(op: Operator, tr: Translator) -> bool:
    return (any(role_kind(r.concept.base, tr) != OTHER_ROLE for r in op.inputs)
            or any(role_kind(r.concept.base, tr) == HOLDER_ROLE for r in op.outputs))


class _Wrapper:
    def __init__(self, op: Operator, tr: Translator, holder_aware: bool = True) -> None:
        self.op, self.tr, self.holder_aware = op, tr, holder_aware
        self.kinds = {r.name: role_kind(r.concept.base, tr) for r in op.inputs}
        # the base a holder role binds (binding_view reads it for every step a frame tests)
        self._holder_base = {r.name: r.concept.base for r in op.inputs if self.kinds[r.name] == HOLDER_ROLE}
        self._views: dict[tuple[str | None, Instance], tuple[str, str, tuple]] = {}
        self._elements = [r.name for r in op.inputs if self.kinds[r.name] == ELEMENT_ROLE]
        self._fits: dict[tuple[str, Instance], bool] = {}     # (role, original holder) -> in its concept

    def original_binding(self, binding: Mapping[str, Instance], state: State,
                         back: State) -> dict[str, Instance] | None:
        """The binding in the original domain, or None if it is not a faithful one. A held
        element where the level models holders is told first (cheap: the bindings of an
        element already held, tried against every holder, fail there)."""
        if self.holder_aware and any(self.tr.is_held(binding[name]) for name in self._elements):
            return None
        out: dict[str, Instance] = {}
        for role in self.op.inputs:
            inst = binding[role.name]
            kind = self.kinds[role.name]
            if kind == HOLDER_ROLE:
                hid = self.tr.stands_for(inst, role.concept.base)
                holder = None if hid is None else back.get(hid)
                if holder is None or not self._fits_role(role, holder):
                    return None
                out[role.name] = holder
            elif kind == ELEMENT_ROLE and self.tr.is_held(inst):
                if self.holder_aware:
                    return None
                out[role.name] = self.tr.as_element(inst)
            else:
                out[role.name] = inst
        return out

    def _fits_role(self, role: InputRole, holder: Instance) -> bool:
        """`role.concept.contains(holder)`, remembered per (role, holder): the original
        holders of untouched groups recur in every state's translation."""
        key = (role.name, holder)
        hit = self._fits.get(key)
        if hit is None:
            if len(self._fits) > 50_000:
                self._fits.clear()
            hit = self._fits[key] = role.concept.contains(holder)
        return hit

    def binding_view(self, role: str | None, inst: Instance) -> tuple[str, str, tuple]:
        """What a bound (or produced) instance stands for in the original domain:
        (base, id, the (base, id) of each holder it is nested in, innermost first).
        The validator reads refinements through it (a holder bound through its element
        is the holder, not another element)."""
        key = (role, inst)
        hit = self._views.get(key)
        if hit is None:
            hit = self._binding_view(role, inst)
            if len(self._views) > 50_000:
                self._views.clear()
            self._views[key] = hit
        return hit

    def _binding_view(self, role: str | None, inst: Instance) -> tuple[str, str, tuple]:
        links = tuple((base, hid) for hid, base, _r, _i in chain(inst))
        base = self._holder_base.get(role) if role is not None else None
        if base is not None:
            for k, (b, hid) in enumerate(links):
                if b == base:
                    return (b, hid, links[k + 1:])
        return (inst.base, inst.id, links)

    def precondition(self, binding: Mapping[str, Instance], state: State) -> bool:
        back = self.tr.back_state(state)
        orig = self.original_binding(binding, state, back)
        if orig is None:
            return False
        return self.op.precondition is None or bool(self.op.precondition(orig, back))

    def parameters(self, binding: Mapping[str, Instance], state: State):
        back = self.tr.back_state(state)
        orig = self.original_binding(binding, state, back)
        return [] if orig is None else self.op.parameters(orig, back)

    def implementation(self, binding: Mapping[str, Instance], ctx: ApplyContext):
        back = self.tr.back_state(ctx.state)
        orig = self.original_binding(binding, ctx.state, back)
        if orig is None:
            raise OperatorFailure(f"{self.op.name}: binding is not a faithful harmonized binding")
        result = self.op.implementation(orig, ApplyContext(back, ctx.params, ctx.level, ctx.services))
        if result is None:
            return None
        outcome = result if isinstance(result, Outcome) else Outcome(dict(result))
        forwarded = self.forward_outcome(outcome, binding, ctx.state)
        if self.op.goal is not None:
            forwarded.info[ORIGINAL_BINDING] = orig
        return forwarded

    def forward_outcome(self, outcome: Outcome, binding: Mapping[str, Instance],
                        state: State) -> Outcome:
        tr = self.tr
        removed: list[str] = []
        # a consumed holder takes all of its element instances with it
        for role in self.op.inputs:
            inst = binding[role.name]
            if role.consumed and self.kinds[role.name] == HOLDER_ROLE:
                hid = tr.stands_for(inst, self.op.input(role.name).concept.base)
                removed += [i.id for i in tr.group(state, hid)] if hid is not None else []
        for ident in outcome.removed:
            group = tr.group(state, ident)
            removed += [i.id for i in group] if group else [ident]
        # held elements bound on a holder-unaware level stay in their holders
        reattach = {}
        for role in self.op.inputs:
            inst = binding[role.name]
            if self.kinds[role.name] == ELEMENT_ROLE and tr.is_held(inst):
                reattach[inst.id] = {k: v for k, v in inst.role_items() if k.startswith(HOLDER)}
        outputs: dict[str, Any] = {}
        for name, value in outcome.outputs.items():
            values = value if isinstance(value, tuple) else (value,)
            new: list[Instance] = []
            for v in values:
                try:
                    parts = tr.forward_instance(v)
                except NotTranslatable as exc:
                    raise OperatorFailure(f"{self.op.name}: output {name!r}: {exc}") from exc
                if v.base in tr.holder_bases:       # replaces whatever stood for that holder
                    removed += [i.id for i in tr.group(state, v.id)]
                if v.id in reattach and v.base not in tr.holder_bases:
                    parts = (v.with_roles(**reattach[v.id]),)
                new.extend(parts)
            outputs[name] = new[0] if (len(new) == 1 and not isinstance(value, tuple)) else tuple(new)
        kept = list(dict.fromkeys(removed))
        return Outcome(outputs, tuple(kept), dict(outcome.info))

    def goal(self, step: Step, outcome: Outcome):
        """Pin each produced harmonized instance against the member of its role's concept
        that contains it: one goal concept per element, so a holder's elements are each
        demanded (with the original goal function, its concepts are translated)."""
        op, tr = self.op, self.tr
        if op.goal is not None:
            orig_binding = outcome.info.get(ORIGINAL_BINDING, step.binding)
            orig_outputs = {}
            for name, value in outcome.outputs.items():
                back_vals = tr.back_instances(value if isinstance(value, tuple) else (value,))
                orig_outputs[name] = back_vals[0] if len(back_vals) == 1 else tuple(back_vals)
            concepts = op.goal(Step(op, orig_binding, step.params),
                               Outcome(orig_outputs, outcome.removed, outcome.info))
            return [translate_concept(c, tr) for c in concepts]
        goal = []
        for role in step.operator.outputs:
            value = outcome.outputs[role.name]
            members = union_members(role.concept)
            for inst in value if isinstance(value, tuple) else (value,):
                member = next((m for m in members if m.contains(inst)), role.concept)
                goal.append(pin(inst, member))
        return goal


def holder_aware_levels(operators, tr: Translator) -> set[str]:
    """Levels with an operator that names a holder: there, held and free elements differ."""
    return {op.level for op in operators
            if any(r.concept.base in tr.holder_bases for r in list(op.inputs) + list(op.outputs))}


def wrap(op: Operator, tr: Translator, view_only: bool = False, holder_aware: bool = True) -> Operator:
    """The wrapping operator for `op` (same name, level, cost, kind; `wraps` = op, `wrapping`
    = the wrapper that reads its bindings and outcomes).

    `view_only`: the roles are unaffected; only the state the original sees is translated
    back (its precondition or implementation may read it)."""
    w = _Wrapper(op, tr, holder_aware)
    inputs = tuple(InputRole(r.name, translate_concept(r.concept, tr), r.consumed) for r in op.inputs)
    outputs = tuple(OutputRole(r.name, translate_concept(r.concept, tr)) for r in op.outputs)
    wrapped = Operator(
        name=op.name, level=op.level, inputs=inputs, outputs=outputs,
        implementation=w.implementation, cost=op.cost, kind=op.kind,
        precondition=w.precondition,
        parameters=w.parameters if op.parameters is not None else None,
        goal=op.goal if view_only else w.goal, description=op.description, origin=op.origin,
        wraps=op, binding_view=w.binding_view, wrapping=w)
    return wrapped
