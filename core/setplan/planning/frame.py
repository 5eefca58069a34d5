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

A refinement's first state is where each of its searches grounds every pool anew; there the
frame is read from an index of each pool by what the frame tests (`ViewIndex`: the pool's
instances by their view's base and key), kept for the planner and derived from the nearest
ancestor state's (the previous refinement's first state, a few steps before) by the
instances that changed: what that costs follows the frame's own instances, not the pool.
"""
from __future__ import annotations

from bisect import bisect_left, insort
from collections.abc import Iterable
from itertools import chain
from operator import attrgetter

from ..operators import Operator, Step
from ..state import State

_by_id = attrgetter("id")      # a bisect key in C: pools are ordered by id


def _view(step: Step, role: str, inst) -> tuple[str, str]:
    return view_key(step.operator, role, inst)


def view_key(operator: Operator, role: str, inst) -> tuple[str, str]:
    """(base, id) of what a bound instance stands for, as the validator reads it."""
    view = operator.binding_view
    if view is None:
        return inst.base, inst.id
    base, ident, _links = view(role, inst)
    return base, ident


class ViewIndex:
    """One (operator, role)'s pool by what a frame reads of its instances: `by_base` view
    base -> the instances (in id order), `by_key` view key -> the instances, `free` view base
    -> the "no object" elements that stand for themselves (never an input of their class)."""

    __slots__ = ("by_base", "by_key", "free", "pool")

    def __init__(self, pool: list, by_base: dict, by_key: dict, free: dict) -> None:
        self.pool, self.by_base, self.by_key, self.free = pool, by_base, by_key, free

    @classmethod
    def build(cls, operator: Operator, role: str, pool: list) -> ViewIndex:
        index = cls(pool, {}, {}, {})
        for inst in pool:
            index._add(operator, role, inst, set())
        return index

    def derived(self, operator: Operator, role: str, pool: list, changed: Iterable[str]) -> ViewIndex:
        """The index of `pool` from this one (of another state's pool of the same concept),
        where the two pools differ only in the instances of `changed` ids."""
        out = ViewIndex(pool, dict(self.by_base), dict(self.by_key), dict(self.free))
        own: set[int] = set()                 # the lists copied for `out`
        before = self.pool
        for ident in changed:
            pos = bisect_left(before, ident, key=_by_id)
            if pos < len(before) and before[pos].id == ident:
                out._drop(operator, role, before[pos], own)
            pos = bisect_left(pool, ident, key=_by_id)
            if pos < len(pool) and pool[pos].id == ident:
                out._add(operator, role, pool[pos], own)
        return out

    def _lists(self, operator: Operator, role: str, inst) -> list[tuple[dict, object]]:
        key = view_key(operator, role, inst)
        where = [(self.by_base, key[0]), (self.by_key, key)]
        if inst.empty and key == (inst.base, inst.id):
            where.append((self.free, key[0]))
        return where

    def _add(self, operator: Operator, role: str, inst, own: set[int]) -> None:
        for table, key in self._lists(operator, role, inst):
            members = table.get(key)
            if members is None:
                members = table[key] = []
                own.add(id(members))
            elif id(members) not in own:
                members = table[key] = list(members)
                own.add(id(members))
            insort(members, inst, key=_by_id)

    def _drop(self, operator: Operator, role: str, inst, own: set[int]) -> None:
        for table, key in self._lists(operator, role, inst):
            members = table[key]
            if id(members) not in own:
                members = table[key] = list(members)
                own.add(id(members))
            del members[bisect_left(members, inst.id, key=_by_id)]
            if not members:
                del table[key]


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

    def at_start(self, index: ViewIndex) -> list:
        """The instances of `index.pool` (a pool of the start state) the frame admits, read
        from the index: all of a view base outside the classes, and of the classes' bases
        the own instances and the free elements (every instance is in the start, so none is
        made within the refinement). The pool itself where that is all of it."""
        classes = self.classes
        outside = [members for base, members in index.by_base.items() if base not in classes]
        if len(outside) == len(index.by_base):
            return index.pool
        inside: dict[str, object] = {}
        for key in self.own:
            for inst in index.by_key.get(key, ()):
                inside[inst.id] = inst
        for base in classes:
            for inst in index.free.get(base, ()):
                inside[inst.id] = inst
        return sorted(chain(inside.values(), *outside), key=_by_id)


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
