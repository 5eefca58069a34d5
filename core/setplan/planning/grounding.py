"""Grounding: an operator's steps in a state, from pools of instances per role concept.

Pools, frame-filtered pools and the symmetry analyses of pools are remembered and derived
from those of an earlier state by the instances that changed in between, so that what a
node costs follows its step's change and what a search's first state costs follows the
steps since the previous search's first state - not the number of instances
(docs/planner.md, "What a node costs").
"""
from __future__ import annotations

import itertools
from bisect import bisect_left, insort
from collections.abc import Callable
from operator import attrgetter

from ..operators import Operator, Step
from ..state import State, nearest_ancestor
from .frame import Frame, ViewIndex
from .symmetry import SearchSymmetry, Symmetry

_by_id = attrgetter("id")      # a bisect key in C: pools and tuples are ordered by id
_INDEXED = 16                  # a larger pool's frame filter is read from an index (`_index`)


class Grounder:
    """`Operator.ground` with membership remembered: whether an instance is in a role's
    concept is decided once per (concept, instance) - instances are immutable and hashed,
    concepts fixed - instead of once per node for every instance of the base. One grounder
    serves every search of a planner (its sub-problems share most instances). With a
    `Symmetry`, searches given their goal ground only canonical bindings (`symmetry.py`)."""

    def __init__(self, symmetry: Symmetry | None = None) -> None:
        self._member: dict[int, tuple[object, dict, dict]] = {}
        self._indexes: dict[tuple[int, str], tuple[Operator, dict]] = {}   # frames' view indexes
        self.symmetry = symmetry

    def pool(self, concept, state: State) -> list:
        """The instances of `state` in `concept`, by id. A state shares its parent's tuple
        of an untouched base, and so the pool computed for that tuple; else the pool is the
        nearest ancestor's, edited where the states between changed it (`_derived`)."""
        entry = self._member.get(id(concept))
        if entry is None or entry[0] is not concept:
            entry = self._member[id(concept)] = (concept, {}, {})
        _, memo, pools = entry
        tup = state.of_base(concept.base)
        hit = pools.get(id(tup))
        if hit is not None and hit[0] is tup:
            return hit[1]
        out = self._derived(concept, memo, pools, state, tup)
        if out is None:
            out = []
            for inst in tup:
                inside = memo.get(inst)
                if inside is None:
                    inside = memo[inst] = concept.contains(inst)
                if inside:
                    out.append(inst)
        if len(pools) > 4096:
            pools.clear()
        pools[id(tup)] = (tup, out)                 # the tuple is kept alive: its id stays its own
        return out

    def _parent_pool(self, concept, state: State) -> list | None:
        """The pool of `concept` in the state `state` was made from, where it is at hand."""
        parent = state.delta()[0]
        entry = self._member.get(id(concept))
        if parent is None or entry is None or entry[0] is not concept:
            return None
        before = parent._by_base.get(concept.base)
        hit = entry[2].get(id(before)) if before is not None else None
        return hit[1] if hit is not None and hit[0] is before else None

    def pool_at(self, concept, state: State) -> list | None:
        """The pool of `concept` in `state` where it was computed, else None."""
        entry = self._member.get(id(concept))
        if entry is None or entry[0] is not concept:
            return None
        before = state._by_base.get(concept.base)
        hit = entry[2].get(id(before)) if before is not None else None
        return hit[1] if hit is not None and hit[0] is before else None

    def _index(self, op: Operator, role, pool: list, state: State) -> ViewIndex:
        """(op, role)'s pool in `state` indexed by its view (`frame.ViewIndex`), kept for the
        planner and derived from the nearest ancestor's by the instances changed between:
        each refinement's first state derives it from the previous one's."""
        entry = self._indexes.get((id(op), role.name))
        if entry is None or entry[0] is not op:
            entry = self._indexes[(id(op), role.name)] = (op, {})
        cache = entry[1]
        hit = cache.get(id(pool))
        if hit is not None and hit[0] is pool:
            return hit[1]

        def indexed(t: State) -> ViewIndex | None:
            before = self.pool_at(role.concept, t)
            h = cache.get(id(before)) if before is not None else None
            return h[1] if h is not None and h[0] is before else None

        found = nearest_ancestor(state, indexed, max(64, len(pool) // 4))
        index = ViewIndex.build(op, role.name, pool) if found is None else \
            found[0].derived(op, role.name, pool, found[1])
        if len(cache) > 4096:
            cache.clear()
        cache[id(pool)] = (pool, index)            # the pool is kept alive: its id stays its own
        return index

    def _admitted_child(self, op: Operator, role, pool: list, state: State, admit,
                        kept: dict | None) -> tuple[list, list] | None:
        """The admitted pool from the parent state's, edited where the step changed it (as
        `_derived` edits the pool itself), and the parent's; None where it is not at hand."""
        changed = state.delta()[1]
        before = self._parent_pool(role.concept, state)
        if before is None or kept is None:
            return None
        was = kept.get((id(op), role.name, id(before)))
        if was is None or was[0] is not before:
            return None
        out = list(was[1])
        for ident, inst in changed.items():
            pos = bisect_left(out, ident, key=_by_id)
            if pos < len(out) and out[pos].id == ident:
                del out[pos]
            if inst is None or inst.base != role.concept.base:
                continue
            at = bisect_left(pool, ident, key=_by_id)
            if at < len(pool) and pool[at] is inst and self._admitted_pool(op, role.name, [inst], admit, kept):
                insort(out, inst, key=_by_id)
        return out, was[1]

    @staticmethod
    def _admitted_pool(op: Operator, role: str, pool: list, admit, kept: dict | None) -> list:
        """The pool's instances `admit` accepts for (op, role), its verdict remembered per
        instance for the search (`kept`): a child's pool differs from its parent's by the
        step's change, so most verdicts are known."""
        if kept is None:
            return [i for i in pool if admit(op, role, i)]
        key = ("admit", id(op), role)
        verdicts = kept.get(key)
        if verdicts is None or verdicts[0] is not op:
            verdicts = kept[key] = (op, {})
        seen = verdicts[1]
        out = []
        for inst in pool:
            ok = seen.get(inst)
            if ok is None:
                ok = seen[inst] = admit(op, role, inst)
            if ok:
                out.append(inst)
        return out

    @staticmethod
    def _derived(concept, memo: dict, pools: dict, state: State, tup: tuple) -> list | None:
        """The pool from the parent state's pool and the instances the step changed, or
        where the parent has none, from the nearest ancestor's that has one and the
        instances changed between; None where there is none at hand."""
        parent, changed = state.delta()
        if parent is None:
            return None
        base = concept.base
        before = parent._by_base.get(base)
        hit = pools.get(id(before)) if before is not None else None
        if hit is not None and hit[0] is before:
            out, edits = list(hit[1]), changed.items()
        else:
            def pooled(t: State) -> list | None:
                tup = t._by_base.get(base)
                hit = pools.get(id(tup)) if tup is not None else None
                return hit[1] if hit is not None and hit[0] is tup else None

            found = nearest_ancestor(state, pooled, max(64, len(tup) // 4))
            if found is None:
                return None
            out, edits = list(found[0]), [(ident, state.get(ident)) for ident in found[1]]
        for ident, inst in edits:                   # the pool, edited where the states changed it
            pos = bisect_left(out, ident, key=_by_id)
            if pos < len(out) and out[pos].id == ident:
                del out[pos]
            if inst is None or inst.base != base:
                continue
            inside = memo.get(inst)
            if inside is None:
                inside = memo[inst] = concept.contains(inst)
            if inside:
                insort(out, inst, key=_by_id)
        return out

    def ground(self, op: Operator, state: State, defer: bool = False, admit=None, kept: dict | None = None,
               sym: SearchSymmetry | None = None, within: Callable[[list], list] | None = None,
               frame: Frame | None = None):
        """The steps `op.ground(state)` yields, in the same order; with `defer`, also those
        its precondition rejects (the caller checks it before taking one). `admit(op, role,
        instance)`, where given, filters each role's pool first (a frame's per-instance
        test); `kept` remembers the filtered pools per (operator, role, pool); `frame`, the
        frame `admit` belongs to, reads them in its start state from an index instead
        (`Frame.at_start`). `sym` keeps only the canonical binding of those that differ by
        interchangeable instances. `within` keeps a pool's instances of one reduction group
        (`Reduction.within`: the group's few members looked up, not the pool walked); it is
        applied last, so the analyses above stay keyed by the pools they derive from."""
        pools, parents, wholes = [], [], []
        for role in op.inputs:
            pool = self.pool(role.concept, state)
            whole = pool
            parent = self._parent_pool(role.concept, state) if sym is not None else None
            if admit is not None and pool:
                key = (id(op), role.name, id(pool))
                hit = kept.get(key) if kept is not None else None
                if hit is None or hit[0] is not pool:
                    derived = self._admitted_child(op, role, pool, state, admit, kept)
                    if derived is not None:
                        out = derived[0]
                    elif frame is not None and state is frame.start and len(pool) > _INDEXED:
                        out = frame.at_start(self._index(op, role, pool, state))
                    else:
                        out = self._admitted_pool(op, role.name, pool, admit, kept)
                    hit = (pool, out)
                    if kept is not None:
                        if len(kept) > 4096:
                            kept.clear()
                        kept[key] = hit           # the pool is kept alive: its id stays its own
                    parent = None if derived is None else derived[1]
                else:                             # the parent's pool too, where it is the same
                    parent = hit[1] if parent is pool else None
                pool = hit[1]
            if not pool:
                return
            pools.append(pool)
            parents.append(parent)
            wholes.append(whole)
        names = [r.name for r in op.inputs]
        check = None
        if sym is not None:
            reduced = sym.canonical(names, pools, state, parents, (wholes, op.inputs, self.pool_at))
            if reduced is not None:
                pools, check = reduced
        if within is not None:
            pools = [within(pool) for pool in pools]
            if not all(pools):
                return
        pre, choose = op.precondition, op.parameters
        if defer and choose is None:
            pre = None
        for binding in _bindings(names, pools):
            if check is not None and not check(binding):
                continue
            if pre is not None and not pre(binding, state):
                continue
            for params in (choose(binding, state) if choose else ({},)):
                yield Step(op, binding, dict(params))


def _bindings(names: list[str], pools: list[list]):
    """Every binding of distinct instances to the roles, in `itertools.product` order (one
    and two roles, the common cases, without building and checking tuples)."""
    if len(names) == 1:
        (name,), (pool,) = names, pools
        for a in pool:
            yield {name: a}
    elif len(names) == 2:
        (n1, n2), (p1, p2) = names, pools
        for a in p1:
            ida = a.id
            for b in p2:
                if b.id != ida:
                    yield {n1: a, n2: b}
    else:
        for combo in itertools.product(*pools):
            if len({i.id for i in combo}) == len(combo):
                yield dict(zip(names, combo))
