"""A plan of the harmonized domain, read in the original domain.

Operators keep their names, so only bindings change: a held element (or ∅ element) bound to
a holder role stands for its holder, whose id is the original top-level id.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

from .translation import H_ID

try:  # the planner's own type, when it is installed
    from setplan.planning import StepRef  # type: ignore
except Exception:  # pragma: no cover - fallback with the same fields
    @dataclass(frozen=True)
    class StepRef:  # type: ignore[no-redef]
        operator: str
        bindings: Mapping[str, str]
        params: Mapping[str, Any] = field(default_factory=dict)


def original_id(inst, role_kind: str = "holder") -> str:
    """A held element stands for its holder only where it is bound to a holder role."""
    return inst[H_ID] if role_kind == "holder" and inst.has(H_ID) else inst.id


def translate_step(step) -> "StepRef":
    wrapper = getattr(step.operator, "harmonizer_wrapper", None)
    kinds = wrapper.kinds if wrapper is not None else {}
    return StepRef(operator=step.operator.name,
                   bindings={r: original_id(i, kinds.get(r, "holder")) for r, i in step.binding.items()},
                   params=dict(step.params))


def translate_plan(steps: Iterable) -> list:
    """Steps of the harmonized domain → StepRefs against the original domain's operators."""
    return [translate_step(s) for s in steps]
