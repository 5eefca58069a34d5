"""The frame of a refinement: what a sub-problem's steps may bind.

The refinement relation (paper, section 3.2; `refinement.check_refinement`) accepts a
network whose every input is more detailed than an abstract input or orthogonal to all of
them. So while refining abstract step s, a detailed step that binds an instance of a class
s reads (a concept base of its inputs) other than s's own instances can only make a
refinement the validator rejects - and it is what multiplies a sub-problem's search: every
other part that could be moved meanwhile. The frame excludes such steps up front. Instances
are seen as the validator sees them: through the operator's `binding_view` where it has one
(a harmonized domain binds a holder through one of its elements), "no object" elements are
no inputs of their class, and instances the sub-problem's start lacks (made by the network)
are free.
"""
from __future__ import annotations

from collections.abc import Callable

from ..operators import Step
from ..state import State


def _view(step: Step, role: str, inst) -> tuple[str, str]:
    view = step.operator.binding_view
    if view is None:
        return inst.base, inst.id
    base, ident, _links = view(role, inst)
    return base, ident


def frame(parent: Step, start: State) -> Callable[[Step], bool] | None:
    """A test of the steps that may refine `parent` from `start` (None: no restriction)."""
    own: set[tuple[str, str]] = set()
    for role, inst in parent.binding.items():
        key = _view(parent, role, inst)
        if inst.empty and key == (inst.base, inst.id):
            continue
        own.add(key)
    classes = {b for b, _ in own}
    if not classes:
        return None

    def allows(step: Step) -> bool:
        for role, inst in step.binding.items():
            key = _view(step, role, inst)
            if key[0] not in classes or key in own:
                continue
            if inst.empty and key == (inst.base, inst.id):
                continue                      # the ∅ extension, not an input of its class
            if inst.id not in start:
                continue                      # made within the refinement
            return False
        return True
    return allows
