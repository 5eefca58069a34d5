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

from ..operators import Step
from ..state import State


def _view(step: Step, role: str, inst) -> tuple[str, str]:
    view = step.operator.binding_view
    if view is None:
        return inst.base, inst.id
    base, ident, _links = view(role, inst)
    return base, ident


class Frame:
    """The test of one refinement's steps. It is a conjunction over the bound instances, so
    `admits` tells it per (operator, role, instance): grounding filters each role's pool
    with it instead of building every binding the frame then refuses (a sub-problem of one
    parcel among N: N^2 packings of other parcels into other crates, each refused)."""

    def __init__(self, own: set[tuple[str, str]], classes: set[str], start: State) -> None:
        self.own, self.classes, self.start = own, classes, start

    def admits(self, operator, role: str, inst) -> bool:
        view = operator.binding_view
        if view is None:
            key = (inst.base, inst.id)
        else:
            base, ident, _links = view(role, inst)
            key = (base, ident)
        if key[0] not in self.classes or key in self.own:
            return True
        if inst.empty and key == (inst.base, inst.id):
            return True                       # the ∅ extension, not an input of its class
        return inst.id not in self.start      # made within the refinement

    def __call__(self, step: Step) -> bool:
        admits, op = self.admits, step.operator
        return all(admits(op, role, inst) for role, inst in step.binding.items())


def frame(parent: Step, start: State) -> Frame | None:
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
    return Frame(own, classes, start)
