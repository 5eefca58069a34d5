"""Partial-order reduction for independent parts of a problem.

When no operator can ever bind two instances of different groups (its input roles never mix
the groups' bases), steps of different groups have disjoint bindings: they commute, and one
never enables or disables another. Then every plan can be reordered to finish one group's
goals before the next group's, and a search only needs to expand the steps of the first
group whose goal concepts are not yet met. This removes the n! interleavings (and the
product of the groups' partial states) that independent items otherwise cost: k items of s
steps each take about k*s expansions instead of (s+1)^k.

The groups come from the operators' input concepts (bases that share an operator are
joined) and the goal's identities. The reduction is used only where it applies: every goal
concept names its identities, and there are at least two groups (the steps of groups without
unmet goals are never expanded). It
assumes what disjoint bindings suggest - that an operator's precondition and effect depend
on its bound instances - and checks the part it can: a step that removes or produces an
instance of another group ends the reduction (the search then runs unreduced).
"""
from __future__ import annotations

from bisect import bisect_left, insort
from collections.abc import Callable, Iterable, Sequence
from operator import attrgetter

from ..concepts import Concept
from ..operators import Operator, Step
from ..state import State

_by_id = attrgetter("id")      # a bisect key in C: pools and tuples are ordered by id


class _DisjointSets:
    """Union-find over names (path halving); a set's root is its smallest name."""

    def __init__(self) -> None:
        self.parent: dict[str, str] = {}

    def __contains__(self, x: str) -> bool:
        return x in self.parent

    def find(self, x: str) -> str:
        parent = self.parent
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def union(self, a: str, b: str) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[max(ra, rb)] = min(ra, rb)

class ReductionBroken(Exception):
    """A step touched an instance of another group: the independence assumption failed."""


class Reduction:
    """Groups of instance identities, in a fixed order, with the goal concepts of each."""

    def __init__(self, group_of: dict[str, int], goals: list[list[Concept]]) -> None:
        self.group_of = group_of
        self.goals = goals
        self._ids_of: dict[int, list[str]] | None = None     # group -> its identities, sorted
        self._within: dict[int, Callable[[list], list]] = {}

    @classmethod
    def build(cls, start: State, operators: Sequence[Operator],
              goal: Sequence[Concept] | None) -> Reduction | None:
        """The reduction for this sub-problem, or None where it does not apply."""
        if not goal or not operators:
            return None
        if any(not getattr(c, "ids", None) for c in goal):
            return None                       # a goal without identities couples every group
        if any(not op.inputs for op in operators):
            return None                       # a step binding nothing belongs to no group
        sets = _DisjointSets()
        find, union = sets.find, sets.union

        # bases that one operator binds together form one group with all their instances
        shared = set()
        for op in operators:
            if len(op.inputs) > 1:
                bases = [f"base:{r.concept.base}" for r in op.inputs]
                shared.update(bases)
                for b in bases[1:]:
                    union(bases[0], b)
        bound = {f"base:{r.concept.base}" for op in operators for r in op.inputs}
        if bound == shared and len({find(b) for b in shared}) == 1 and \
                all(f"base:{c.base}" in shared for c in goal):
            return None                       # one group binds everything and holds every goal
        for inst in start:
            key = f"base:{inst.base}"
            if key in shared:
                union(key, f"id:{inst.id}")
            else:
                find(f"id:{inst.id}")         # bound alone by every operator: its own group
        for concept in goal:
            ids = sorted(concept.ids)
            for other in ids[1:]:
                union(f"id:{ids[0]}", f"id:{other}")
        roots: dict[str, int] = {}
        group_of: dict[str, int] = {}
        for inst in start:
            root = find(f"id:{inst.id}")
            group_of[inst.id] = roots.setdefault(root, len(roots))
        goals: list[list[Concept]] = [[] for _ in roots]
        for concept in goal:
            ident = min(concept.ids)
            if ident not in group_of:         # a goal on an instance the start lacks
                return None
            goals[group_of[ident]].append(concept)
        red = cls(group_of, goals)
        if len(goals) < 2 or red.active(start, 0) is None:
            return None                       # one group, or nothing left to do: nothing to reduce
        unmet = {k for k in range(len(goals)) if goals[k] and not red.met(start, k)}
        bound = {r.concept.base for op in operators for r in op.inputs}
        if len(unmet) == 1 and all(group_of[i.id] in unmet for i in start if i.base in bound):
            return None                       # no step could bind another group: nothing to prune
        return red

    def met(self, state: State, group: int) -> bool:
        """Every goal concept of `group` is met by its named instance."""
        for concept in self.goals[group]:
            if not any((inst := state.get(i)) is not None and concept.contains(inst) for i in concept.ids):
                return False
        return True

    def active(self, state: State, previous: int) -> int | None:
        """The group to expand: `previous` while its goals are unmet, else the next unmet
        group in order (the groups after it are untouched); None when all are met."""
        for k in range(max(previous, 0), len(self.goals)):
            if self.goals[k] and not self.met(state, k):
                return k
        return None

    def allows(self, step: Step, group: int) -> bool:
        return all(self.group_of.get(i.id) == group for i in step.binding.values())

    def within(self, group: int) -> Callable[[list], list]:
        """The filter of a pool (instances ordered by id) to `group`'s members, in the same
        order: what `allows` keeps of a step, applied per role before the bindings are
        built. The group's identities are looked up in the pool, so a search that expands
        one item's steps among N costs the item's instances, not N, per node."""
        hit = self._within.get(group)
        if hit is not None:
            return hit
        if self._ids_of is None:
            ids_of: dict[int, list[str]] = {}
            for ident, k in sorted(self.group_of.items()):
                ids_of.setdefault(k, []).append(ident)
            self._ids_of = ids_of
        ids = self._ids_of.setdefault(group, [])
        group_of = self.group_of

        def keep(pool: list) -> list:
            if len(ids) * 4 >= len(pool):
                return [i for i in pool if group_of.get(i.id) == group]
            out = []
            for ident in ids:
                pos = bisect_left(pool, ident, key=_by_id)
                if pos < len(pool) and pool[pos].id == ident:
                    out.append(pool[pos])
            return out
        self._within[group] = keep
        return keep

    def check(self, step: Step, changed: Iterable[str], group: int) -> None:
        """New identities join the active group; touching another group breaks the reduction."""
        for ident in changed:
            if ident not in self.group_of:
                self.group_of[ident] = group
                if self._ids_of is not None:
                    insort(self._ids_of.setdefault(group, []), ident)
            elif self.group_of[ident] != group:
                raise ReductionBroken(f"{step.label()} touched {ident!r} of another group")



class Focus:
    """Partial-order reduction by the steps at hand: expand only the steps connected, through
    shared bound instances, to the first goal concept (in order) not yet met.

    Where the operators let any instance meet any other (so `Reduction` finds one group) the
    steps a state actually offers may still fall apart - each truck with its own crate and
    item. Steps of other components have disjoint bindings from all of the focused ones and
    commute with them; finishing one goal's component first drops their interleavings.
    Unlike `Reduction` this cannot see the future (a step may join two components later),
    so a focused search that finds nothing is repeated without it. Used only where the
    start's steps already fall apart into two or more components.
    """

    def __init__(self, goal: Sequence[Concept]) -> None:
        self.goal = list(goal)

    @classmethod
    def build(cls, goal: Sequence[Concept] | None) -> Focus | None:
        if not goal or any(not getattr(c, "ids", None) for c in goal):
            return None
        return cls(goal)

    def _unmet(self, state: State) -> list[Concept]:
        return [c for c in self.goal
                if not any((inst := state.get(i)) is not None and c.contains(inst) for i in c.ids)]

    def select(self, state: State, candidates: list[tuple]) -> tuple[list[tuple], int]:
        """(the candidates (op, step, unchecked) to expand, how many components the state's
        applicable steps form). Unchecked preconditions are checked here: the components
        are those of the applicable steps."""
        unmet = self._unmet(state)
        if not unmet:
            return candidates, 0
        checked = []
        for op, step, unchecked in candidates:
            if unchecked and op.precondition is not None and not op.precondition(step.binding, state):
                continue
            checked.append((op, step, False))
        sets = _DisjointSets()
        find = sets.find
        for _, step, _ in checked:
            ids = [i.id for i in step.binding.values()]
            if ids:
                find(ids[0])
            for other in ids[1:]:
                sets.union(ids[0], other)
        target: set[str] = set()
        for concept in unmet:
            target = {find(i) for i in concept.ids if i in sets}
            if target:
                break
        if not target:
            return checked, 0
        components = len({find(i.id) for _, st, _ in checked for i in st.binding.values()})
        if components < 2:
            return checked, components
        keep = [c for c in checked if not c[1].binding or find(next(iter(c[1].binding.values())).id) in target]
        return (keep or checked), components
