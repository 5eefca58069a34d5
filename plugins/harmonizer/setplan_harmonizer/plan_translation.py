"""A plan of the harmonized domain, read in the original domain.

Operators keep their names, so only bindings change: a held element (or ∅ element) bound to
a holder role stands for its holder, whose id is the original top-level id.
"""
from __future__ import annotations

from collections.abc import Iterable

from setplan.planning import StepRef

from .translation import H_ID, chain
from .wrapping import _Wrapper


def original_id(inst, role_kind: str = "holder", holder_base: str | None = None) -> str:
    """A held element stands for its holder only where it is bound to a holder role (for a
    chain, the holder of the role's base)."""
    if role_kind != "holder" or not inst.has(H_ID):
        return inst.id
    if holder_base is not None:
        for hid, base, _role, _index in chain(inst):
            if base == holder_base:
                return hid
    return inst[H_ID]


def translate_step(step) -> StepRef:
    wrapper = step.operator.wrapping if isinstance(step.operator.wrapping, _Wrapper) else None
    kinds = wrapper.kinds if wrapper is not None else {}
    bases = {r.name: r.concept.base for r in wrapper.op.inputs} if wrapper is not None else {}
    return StepRef(operator=step.operator.name,
                   bindings={r: original_id(i, kinds.get(r, "holder"), bases.get(r))
                             for r, i in step.binding.items()},
                   params=dict(step.params))


def translate_plan(steps: Iterable) -> list:
    """Steps of the harmonized domain → StepRefs against the original domain's operators."""
    return [translate_step(s) for s in steps]
