"""Symmetry reduction over interchangeable instances.

Two top-level instances a and b are interchangeable in a state s when they have the same
base and the same roles except their identities (the id, and the roles a domain declares to
hold identities: a harmonized domain's `holder.id`), and none of those names occurs anywhere
else in s, in the goal, in the operators (role concepts, and the literals of preconditions,
parameter choices, implementations and rules) or in the planner's own restrictions (the
frame, the banned steps, the preferred twin). Swapping a's names with b's then maps s onto
itself, and, operators treating identities as labels (they compare, copy and look up ids;
they never test for one spelled in their code - that is the assumption, and the literals
are checked), it maps every step, successor and plan from s onto one of equal cost: the
successors via a step on a and via the same step on b reach states from which the same
plans exist, up to the renaming. So of the bindings of a state that differ only by a
permutation of interchangeable instances, one is enough: the canonical one, which binds the
members of each class of interchangeable instances in role order as the class's first ones
by id (`SearchSymmetry.canonical`). The reduced search keeps, from every state, successors
with the same optimal cost to a goal as the full one (by induction on the plan's length),
so it finds a plan iff the full search does, of the same length and cost
(tests/planning/test_search_symmetry.py checks it against the unreduced search,
exhaustively on small domains). N interchangeable crates: one `pack` successor per
refinement instead of N.

What it costs: the names worth tracking (those of instances with a twin whose names nothing
else mentions) are found once, in the first state a planner searches from. Each state counts
their occurrences (`counts`), derived from its parent's by the instances the step changed,
never by walking the state; an instance is interchangeable where each of its names occurs
once (a crate emptied again at the shop is as good as any other empty one). A domain where no
instance has a twin, or with a role value the reduction cannot see into (an opaque object
may name anything), pays one walk of its first state and nothing after it. A pool's classes
(`pool_classes.py`) are derived from its parent state's pool's; a search's first pools, from
the planner's analysis of the whole pool in the nearest earlier state that has one (the
previous refinement's first state), less this search's own named instances: what a search's
first state costs follows the steps since the previous one, not the number of instances.
Black-box operators (solvers, simulations) are not assumed to treat names as labels: a
search with one is not reduced.
"""
from __future__ import annotations

from bisect import bisect_left, insort
from collections.abc import Callable, Iterable, Sequence
from operator import attrgetter

from ..concepts import Concept, Instance
from ..operators import FORMULA, Operator
from ..state import State, nearest_ancestor
from . import pool_classes
from .candidates import Candidates, signature
from .literals import literals

_by_id = attrgetter("id")      # a bisect key in C: pools and tuples are ordered by id

_COUNTS_KEY = "setplan.symmetry-counts"
_SMALL = 16                    # a pool this small is analysed whole: cheaper than a derivation


class Symmetry:
    """A planner's symmetry knowledge: the candidates of its first state, the literals of its
    operators (remembered per operator) and the signature of each instance seen."""

    def __init__(self, identity_roles: Iterable[str] = ()) -> None:
        self.identity_roles = frozenset(identity_roles)
        self._candidates: Candidates | bool | None = False     # False: not looked at yet
        self._literals: dict[int, tuple[object, frozenset[str] | None]] = {}
        self._members: dict[Instance, tuple | None] = {}
        self._occurrences: dict[Instance, tuple | None] = {}
        self._class_numbers: dict[tuple, int] = {}
        self.holders: dict[str, set[str]] = {}          # name -> identities holding it (`member`)
        self._wholes: dict[int, tuple] = {}             # id(pool) -> its analysis, no names excluded

    def for_search(self, start: State, operators: Sequence[Operator], goal: Sequence[Concept],
                   restrictions: Iterable[object] = (), group_of: dict | None = None) -> SearchSymmetry | None:
        """The reduction of one search, or None where it has nothing to reduce or cannot
        tell what names are used (a black box, a literal walk out of budget)."""
        if self._candidates is False:
            root = start
            while root.delta()[0] is not None:
                root = root.delta()[0]
            self._candidates = Candidates.build(root, self.identity_roles)
        cand = self._candidates
        if cand is None or any(op.kind != FORMULA for op in operators):
            return None
        named: set[str] = set()
        for op in operators:
            lit = self._operator_literals(op)
            if lit is None:
                return None
            named |= lit
        extra = literals((tuple(goal), *restrictions))
        if extra is None:
            return None
        named |= extra
        if cand.atoms <= named:
            return None
        return SearchSymmetry(self, cand, frozenset(named & cand.atoms), group_of)

    def class_number(self, key: tuple) -> int:
        """A small int for a class key: signatures are nested tuples, hashed anew at every
        dict lookup, and a pool's analysis looks its members' classes up many times."""
        number = self._class_numbers.get(key)
        if number is None:
            number = self._class_numbers[key] = len(self._class_numbers)
        return number

    def _operator_literals(self, op: Operator) -> frozenset[str] | None:
        hit = self._literals.get(id(op))
        if hit is None or hit[0] is not op:
            hit = self._literals[id(op)] = (op, literals(op))
        return hit[1]

    def member(self, inst: Instance, cand: Candidates) -> tuple | None:
        """(its names, its class number) where `inst` is a candidate holding only its own
        candidate names, else None; remembered per instance for the planner (instances are
        immutable, the candidates fixed), so a search judges an instance by a look-up and
        its own named names. Each name remembers the identities that hold it (`holders`)."""
        try:
            return self._members[inst]
        except KeyError:
            pass
        names = cand.names(inst) if inst.id in cand.ids else None
        out = None
        if names is not None:
            out = (frozenset(names), self.class_number(signature(inst, self.identity_roles)))
            for a in out[0]:
                self.holders.setdefault(a, set()).add(inst.id)
        if len(self._members) > 100_000:
            self._members.clear()
        self._members[inst] = out
        return out

    def whole_analysis(self, search: SearchSymmetry, pool: list, concept: object, counts: dict[str, int],
                       state: State, pool_at: Callable[[object, State], list | None]) -> tuple | None:
        """The analysis of a whole (unfiltered) pool of `state` that names nothing out - a
        search excludes its own named instances from it (`SearchSymmetry._analysis`) - kept
        for the planner, so that each search's first state derives it from the nearest
        ancestor that has one (the previous search's first state, a few steps of its plan
        before: `nearest_ancestor`) instead of judging every instance. `pool_at(concept, t)`
        is the grounder's pool of `concept` in state t where it has one. None where `state`'s
        counts are unknown."""
        hit = self._wholes.get(id(pool))
        if hit is not None and hit[0] is pool and hit[1] is counts:
            return hit
        cand = search.cand
        members = self.member

        def eligible(inst: Instance, counts: dict[str, int]) -> int | None:
            m = members(inst, cand)
            if m is None:
                return None
            for a in m[0]:
                if counts.get(a) != 1:
                    return None
            return m[1]

        def analysed(t: State) -> tuple | None:
            p = pool_at(concept, t)
            h = self._wholes.get(id(p)) if p is not None else None
            if h is None or h[0] is not p:
                return None
            return h if h[1] is search.counts(t) else None

        out = None
        found = nearest_ancestor(state, analysed, max(64, len(pool) // 4))
        if found is not None:
            before, affected, between = found
            for t in between:                   # the names whose count changed on the way
                moved = search.moved(t)
                if moved is None:
                    break
                for a in moved:
                    affected.update(self.holders.get(a, ()))
            else:
                out = pool_classes.derived(before, pool, counts, affected, eligible)
        if out is None:
            out = pool_classes.whole(pool, counts, eligible)
        if len(self._wholes) > 4096:
            self._wholes.clear()
        self._wholes[id(pool)] = out
        return out

    def occurrences(self, inst: Instance, cand: Candidates) -> tuple[str, ...] | None:
        """`cand.occurrences(inst)`, remembered per instance."""
        try:
            return self._occurrences[inst]
        except KeyError:
            pass
        if len(self._occurrences) > 100_000:
            self._occurrences.clear()
        out = self._occurrences[inst] = cand.occurrences(inst)
        return out


class SearchSymmetry:
    """One search's symmetry reduction: which members of a pool are interchangeable in a
    state, and the canonical bindings (`canonical`)."""

    def __init__(self, owner: Symmetry, cand: Candidates, named: frozenset[str], group_of: dict | None) -> None:
        self.owner, self.cand, self.named, self.group_of = owner, cand, named, group_of
        self._classes: dict[tuple, tuple] = {}

    def counts(self, state: State) -> dict[str, int] | None:
        """How often each tracked name occurs in `state` (None: an instance holds a value
        the reduction cannot see into). Remembered on the state and derived from its
        parent's by the instances the step changed; a state whose step touched no tracked
        name shares its parent's (the same object: pool analyses keyed by it stay valid)."""
        key = (_COUNTS_KEY, id(self.cand))
        chain = []
        t = state
        while True:
            cache = t._cache
            hit = cache.get(key) if cache is not None else None
            if hit is not None:
                counts = hit[0]
                break
            parent, _ = t.delta()
            if parent is None:
                counts = self._whole(t)
                t.cache()[key] = (counts, None)
                break
            chain.append(t)
            t = parent
        occ = self.owner.occurrences
        for t in reversed(chain):
            parent, changed = t.delta()
            moved: tuple[str, ...] | None = ()           # the names whose count changed
            if counts is not None:
                edits: list[tuple[str, int]] = []
                for ident, new in changed.items():
                    old = parent.get(ident)
                    if old is not None:
                        o = occ(old, self.cand)
                        if o is None:                 # an opaque instance left: count anew
                            edits = None
                            break
                        edits += [(a, -1) for a in o]
                    if new is not None:
                        o = occ(new, self.cand)
                        if o is None:
                            counts, edits = None, []
                            break
                        edits += [(a, 1) for a in o]
                if edits is None:
                    counts, moved = self._whole(t), None
                elif edits:
                    net: dict[str, int] = {}
                    for a, d in edits:
                        net[a] = net.get(a, 0) + d
                    net = {a: d for a, d in net.items() if d}
                    if net:                           # else the parent's counts, the same object
                        counts = dict(counts)
                        for a, d in net.items():
                            counts[a] = counts.get(a, 0) + d
                        moved = tuple(net)
            else:
                counts, moved = self._whole(t), None
            t.cache()[key] = (counts, moved)
        return counts

    def moved(self, state: State) -> tuple[str, ...] | None:
        """The tracked names whose count differs from the parent state's (None: not known,
        the counts were taken anew)."""
        self.counts(state)
        return state._cache[(_COUNTS_KEY, id(self.cand))][1]

    def _whole(self, state: State) -> dict[str, int] | None:
        counts: dict[str, int] = {}
        occ = self.owner.occurrences
        for inst in state:
            o = occ(inst, self.cand)
            if o is None:
                return None
            for a in o:
                counts[a] = counts.get(a, 0) + 1
        return counts

    def _analysis(self, pool: list, counts: dict[str, int], parent: list | None = None,
                  state: State | None = None, whole: tuple | None = None) -> tuple:
        """The analysis (`pool_classes.py`) of the pool's instances that may be
        interchangeable in a state of `counts` - names each occurring once there, as this
        instance's identity, none named. Remembered per pool and counts; where the parent
        state's pool (`parent`) was analysed, derived from it: only the instances the step
        changed, and those holding a name whose count it changed, are judged again (no other
        verdict can change), so a node's analysis costs its step's change. A search's first
        pool is derived from the planner's analysis of the whole pool it was filtered from
        (`whole`: that pool, its concept and the grounder's look-up of it in other states;
        `Symmetry.whole_analysis`) where the filter kept most of it: what differs is the
        instances it left out and those holding a name this search names."""
        key = (id(pool), id(counts))
        hit = self._classes.get(key)
        if hit is not None and hit[0] is pool and hit[1] is counts:
            return hit
        before = None
        if parent is not None and state is not None and state.delta()[0] is not None:
            up = state.delta()[0]
            up_counts = self.counts(up)
            before = self._classes.get((id(parent), id(up_counts)))
            if before is None or before[0] is not parent or before[1] is not up_counts:
                before = None
        moved = () if before is None or before[1] is counts else self.moved(state)
        out = None
        if before is not None and moved is not None:
            affected = set(state.delta()[1])
            holders = self.owner.holders
            for a in moved:
                affected.update(holders.get(a, ()))
            out = pool_classes.derived(before, pool, counts, affected, self._eligible)
        elif whole is not None and state is not None and self.group_of is None and len(pool) > _SMALL \
                and (pool is whole[0] or 2 * len(pool) > len(whole[0])):
            base = self.owner.whole_analysis(self, whole[0], whole[1], counts, state, whole[2])
            if base is not None:
                affected = set() if pool is whole[0] else \
                    set(map(_by_id, whole[0])).difference(map(_by_id, pool))
                holders = self.owner.holders
                for a in self.named:
                    affected.update(holders.get(a, ()))
                out = pool_classes.derived(base, pool, counts, affected, self._eligible)
        if out is None:
            out = pool_classes.whole(pool, counts, self._eligible)
        if len(self._classes) > 4096:
            self._classes.clear()
        self._classes[key] = out
        return out

    def _eligible(self, inst: Instance, counts: dict[str, int]) -> int | None:
        """The class of `inst` where it may be interchangeable in a state of `counts`: a
        candidate (`Symmetry.member`) none of whose names this search names, each occurring
        once; with a reduction, its group is part of the class."""
        m = self.owner.member(inst, self.cand)
        if m is None:
            return None
        names, k = m
        if not names.isdisjoint(self.named):
            return None
        for a in names:
            if counts.get(a) != 1:
                return None
        if self.group_of is not None:
            k = self.owner.class_number((k, self.group_of.get(inst.id)))
        return k

    def canonical(self, names: list[str], pools: list[list], state: State, parents: list | None = None,
                  wholes: tuple | None = None):
        """(pools, check): the pools without members no canonical binding uses, and a test
        of whole bindings where one class reaches several roles (else None); None where
        nothing in these pools is interchangeable. `parents`: each pool's counterpart in the
        parent state, where known (the analysis is then derived from its); `wholes`: (each
        pool unfiltered, the roles, the grounder's look-up of a role concept's pool in
        another state), where the grounder has them (a search's first pools are then derived
        from the planner's: `_analysis`)."""
        counts = self.counts(state)
        if counts is None:
            return None
        parents = parents or [None] * len(pools)
        if wholes is None:
            found = [self._analysis(pool, counts, parent, state) for pool, parent in zip(pools, parents)]
        else:
            whole, roles, pool_at = wholes
            found = [self._analysis(pool, counts, parent, state, (w, role.concept, pool_at))
                     for pool, parent, w, role in zip(pools, parents, whole, roles)]
        if not any(a[4] for a in found):
            return None
        reach: dict[int, int] = {}
        for a in found:
            for k in a[4]:
                reach[k] = reach.get(k, 0) + 1
        shared = any(n > 1 for n in reach.values())
        out, seen = [], {}
        for pool, (_, _, _, classes, multi, loose) in zip(pools, found):
            if multi:
                # a member of rank r needs r earlier roles holding its class's first members:
                # the loose instances with those heads, in pool order (not a pass over the pool)
                kept = list(loose)
                for k in multi:
                    for ident in classes[k][:seen.get(k, 0) + 1]:
                        insort(kept, pool[bisect_left(pool, ident, key=_by_id)], key=_by_id)
                    seen[k] = seen.get(k, 0) + 1
                pool = kept
            out.append(pool)
        if not shared:
            return out, None

        def rank(ident: str) -> tuple[int, int] | None:
            for _, _, klass, classes, multi, _ in reversed(found):    # the last role's pool decides
                k = klass.get(ident)
                if k is not None and k in multi:
                    return k, bisect_left(classes[k], ident)
            return None

        def check(binding) -> bool:
            used: dict[int, int] = {}
            for name in names:
                m = rank(binding[name].id)
                if m is not None:
                    k, r = m
                    if r != used.get(k, 0):
                        return False
                    used[k] = r + 1
            return True
        return out, check

