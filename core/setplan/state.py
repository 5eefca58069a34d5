"""World states and goals.

A state is the set of top-level instances (keyed by identity). A goal is a set of concepts;
it holds when each goal concept is matched by a distinct top-level instance of its base that
it contains (DESIGN.md, section 3). Nested instances (an element held in another instance's array) are not top-level
and so cannot meet an Object goal: this is where modeling style matters.
"""
from __future__ import annotations

from bisect import bisect_left, insort
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from operator import attrgetter
from typing import TypeVar

from .concepts import Concept, Instance

_inst_id = attrgetter("id")      # a bisect key in C: pools and tuples are ordered by id
_T = TypeVar("_T")


class State:
    """An immutable, hashable set of top-level instances, indexed by id and by base.

    A search makes one state per generated node from its parent (`replaced`), so what a
    state costs follows the step's change, not the state's size. The instances are kept in
    a fixed number of buckets by id hash (about sqrt(n), chosen when a state is built
    whole and inherited), and a child copies only the buckets its step touched and shares
    the others with its parent: a persistent map, so the states a search keeps alive cost
    O(change) each instead of O(n) (1000 parts: 3000 states of 1000 entries were the bulk
    of the memory). The hash is the XOR of the instances' (precomputed) hashes, updated by
    the instances that left and came; the order by id and the index by base are the
    parent's, with only what the step touched rebuilt, on first use; `cache()` holds what
    others derive from the state (pools of a grounding, a translation), never part of its
    identity.
    """

    __slots__ = ("_buckets", "_by_base", "_cache", "_changed", "_hash", "_len", "_mask", "_order",
                 "_parent")

    def __init__(self, instances: Iterable[Instance] | Mapping[str, Instance]) -> None:
        if isinstance(instances, Mapping):
            by_id = dict(instances)
        else:
            by_id = {}
            for inst in instances:
                if inst.id in by_id:
                    raise ValueError(f"two top-level instances share the id {inst.id!r}")
                by_id[inst.id] = inst
        mask = _bucket_count(len(by_id)) - 1
        buckets: list[dict[str, Instance]] = [{} for _ in range(mask + 1)]
        h = 0
        for ident, inst in by_id.items():
            buckets[hash(ident) & mask][ident] = inst
            h ^= hash(inst)
        self._buckets = tuple(buckets)
        self._mask, self._len, self._hash = mask, len(by_id), h
        self._by_base: dict[str, tuple[Instance, ...]] = {}
        self._order: tuple[str, ...] | None = None
        self._parent: State | None = None       # what the order and index derive from
        self._changed: dict[str, Instance | None] = {}   # id -> new instance (None: removed)
        self._cache: dict | None = None

    def __getitem__(self, ident: str) -> Instance:
        return self._buckets[hash(ident) & self._mask][ident]

    def get(self, ident: str) -> Instance | None:
        return self._buckets[hash(ident) & self._mask].get(ident)

    def __contains__(self, ident: object) -> bool:
        return isinstance(ident, str) and ident in self._buckets[hash(ident) & self._mask]

    def _ids(self) -> tuple[str, ...]:
        order = self._order
        if order is None:
            parent = self._parent
            if parent is not None and parent._order is not None:
                order = parent._order
                gone = [i for i, v in self._changed.items() if v is None and i in parent]
                new = [i for i, v in self._changed.items() if v is not None and i not in parent]
                if gone or new:                   # the parent's order, edited (C-speed copies)
                    ids = list(order)
                    for i in gone:
                        del ids[bisect_left(ids, i)]
                    for i in new:
                        insort(ids, i)
                    order = tuple(ids)
            else:
                order = tuple(sorted(i for b in self._buckets for i in b))
            self._order = order
        return order

    def __iter__(self) -> Iterator[Instance]:
        get = self.get
        return iter([get(i) for i in self._ids()])

    def __len__(self) -> int:
        return self._len

    def ids(self) -> list[str]:
        return list(self._ids())

    def of_base(self, base: str) -> tuple[Instance, ...]:
        """The top-level instances of `base`, ordered by id."""
        found = self._by_base.get(base)
        if found is None:
            found = self._by_base[base] = self._base_tuple(base)
        return found

    def _base_tuple(self, base: str) -> tuple[Instance, ...]:
        """The nearest ancestor's tuple of `base`, edited where the states between changed
        it (C-speed copies; a state whose parent never built the tuple does not walk all of
        itself: a search that starts from a state of another search's plan); built whole
        only at the root or where the states between changed a quarter of the instances."""
        t, before = self, None
        touched: set[str] = set()
        limit = max(64, self._len // 4)
        while t._parent is not None and len(touched) <= limit:
            touched.update(t._changed)
            t = t._parent
            before = t._by_base.get(base)
            if before is not None:
                break
        if before is not None and len(touched) <= limit:
            out: list[Instance] | None = None
            for i in sorted(touched):
                v = self.get(i)
                mine = v is not None and v.base == base
                ref = before if out is None else out
                pos = bisect_left(ref, i, key=_inst_id)
                present = pos < len(ref) and ref[pos].id == i
                if not mine and not present:
                    continue
                if out is None:
                    if present and mine and ref[pos] is v:
                        continue                      # unchanged
                    out = list(before)                # the ancestor's, edited (C-speed copies)
                if mine:
                    if present:
                        out[pos] = v
                    else:
                        out.insert(pos, v)
                else:
                    del out[pos]
            return before if out is None else tuple(out)
        get = self.get
        return tuple(inst for i in self._ids() if (inst := get(i)).base == base)

    def delta(self) -> tuple[State | None, Mapping[str, Instance | None]]:
        """The state this one was made from by `replaced`, and what changed: id -> the new
        instance, or None where it was removed ((None, {}) for a state built whole). What a
        caller derives from a state can so be derived from the parent's by the change."""
        return self._parent, self._changed

    def cache(self) -> dict:
        """A scratch dict for values derived from this (immutable) state."""
        if self._cache is None:
            self._cache = {}
        return self._cache

    def replaced(self, removed: Iterable[str], added: Iterable[Instance]) -> State:
        buckets = list(self._buckets)
        mask = self._mask
        own: set[int] = set()                     # the buckets copied for this child
        h, n = self._hash, self._len
        changed: dict[str, Instance | None] = {}
        for ident in removed:
            k = hash(ident) & mask
            if ident not in buckets[k]:
                continue
            if k not in own:
                buckets[k] = dict(buckets[k])
                own.add(k)
            h ^= hash(buckets[k].pop(ident))
            n -= 1
            changed[ident] = None
        for inst in added:
            ident = inst.id
            k = hash(ident) & mask
            if k not in own:
                buckets[k] = dict(buckets[k])
                own.add(k)
            old = buckets[k].get(ident)
            if old is not None:
                h ^= hash(old)
            else:
                n += 1
            buckets[k][ident] = inst
            h ^= hash(inst)
            changed[ident] = inst
        child = State.__new__(State)
        child._buckets, child._mask, child._len, child._hash = tuple(buckets), mask, n, h
        child._by_base, child._order = {}, None
        child._parent, child._changed, child._cache = self, changed, None
        return child

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, State) or self._hash != other._hash or self._len != other._len:
            return False
        if self._mask == other._mask:             # shared buckets compare by identity (in C)
            return self._buckets == other._buckets
        get = other.get
        return all(get(i) == v for b in self._buckets for i, v in b.items())

    def __repr__(self) -> str:
        return "State(" + ", ".join(repr(i) for i in self) + ")"

    def to_json(self) -> list[dict]:
        return [i.to_json() for i in self]


def nearest_ancestor(state: State, find: Callable[[State], _T | None], max_changed: int,
                     max_depth: int = 64) -> tuple[_T, set[str], list[State]] | None:
    """(find(a), the ids changed between, the states between: `state` first) for the nearest
    proper ancestor a of `state` where `find` gives a value; None where there is none within
    `max_depth` states and `max_changed` changed ids. What is derived from a state can so be
    derived from the last state that has it - a search's first state from the previous
    search's, a few steps of that search's plan before - instead of from the whole state."""
    touched: set[str] = set()
    between: list[State] = []
    t = state
    for _ in range(max_depth):
        parent = t._parent
        if parent is None:
            return None
        touched.update(t._changed)
        if len(touched) > max_changed:
            return None
        between.append(t)
        value = find(parent)
        if value is not None:
            return value, touched, between
        t = parent
    return None


def _bucket_count(n: int) -> int:
    """A power of two near sqrt(n): a child then copies about sqrt(n) bucket references and
    the few buckets of sqrt(n) entries its step touched."""
    return 1 << max(0, (n.bit_length() + 1) // 2 - 1)



def match_goal(state: State, goal: Sequence[Concept]) -> dict[int, str] | None:
    """A matching goal index -> distinct instance id, or None when the goal does not hold."""
    named = _named_unmet(state, goal)
    if named is not None:
        index, unmet = named
        return None if unmet else {k: ident for ident, k in index.items()}
    assignment = _max_matching(state, goal)
    return assignment if len(assignment) == len(goal) else None


def unmatched_count(state: State, goal: Sequence[Concept]) -> int:
    """How many goal concepts no distinct top-level instance can meet (0: goal holds)."""
    named = _named_unmet(state, goal)
    if named is not None:
        return len(named[1])
    return len(goal) - len(_max_matching(state, goal))


def _named_unmet(state: State, goal: Sequence[Concept]) -> tuple[dict[str, int], frozenset[int]] | None:
    """Where each goal concept names one identity and no two the same one (the matching is
    then the identity itself): that id -> goal index, and the indices `state` misses; else
    None. Remembered per state and derived from the parent's by the ids the step changed, so
    a goal test costs what the step changed, not the size of the goal."""
    snapshot = tuple(goal)
    cache = state.cache()
    key = ("setplan.goal-unmet", id(goal))
    entry = cache.get(key)
    if entry is not None and entry[0] == snapshot:
        return None if entry[1] is None else (entry[1], entry[2])
    parent, changed = state.delta()
    before = parent._cache.get(key) if parent is not None and parent._cache is not None else None
    if before is not None and before[0] == snapshot and before[1] is not None:
        index, unmet = before[1], before[2]
        missing: set[int] | None = None
        for ident in changed:
            k = index.get(ident)
            if k is None:
                continue
            if missing is None:
                missing = set(unmet)
            if _meets(state.get(ident), snapshot[k]):
                missing.discard(k)
            else:
                missing.add(k)
        entry = (snapshot, index, unmet if missing is None else frozenset(missing))
    else:
        index = {}
        for k, concept in enumerate(snapshot):
            ids = getattr(concept, "ids", None)
            if ids is None or len(ids) != 1 or next(iter(ids)) in index:
                index = None
                break
            index[next(iter(ids))] = k
        if index is None:
            entry = (snapshot, None, None)
        else:
            entry = (snapshot, index, frozenset(k for ident, k in index.items()
                                                 if not _meets(state.get(ident), snapshot[k])))
    cache[key] = entry
    return None if entry[1] is None else (entry[1], entry[2])


def _meets(inst: Instance | None, concept: Concept) -> bool:
    return inst is not None and inst.base == concept.base and concept.contains(inst)


def _candidates(state: State, concept: Concept) -> list[str]:
    ids = getattr(concept, "ids", None)
    if ids is not None and len(ids) < 8:      # identities named: look them up directly
        found = (state.get(i) for i in sorted(ids))
        return [i.id for i in found if i is not None and i.base == concept.base and concept.contains(i)]
    return [i.id for i in state.of_base(concept.base) if concept.contains(i)]


def _max_matching(state: State, goal: Sequence[Concept]) -> dict[int, str]:
    candidates = [_candidates(state, c) for c in goal]
    owner: dict[str, int] = {}

    def augment(k: int, seen: set[str]) -> bool:
        for ident in candidates[k]:
            if ident in seen:
                continue
            seen.add(ident)
            if ident not in owner or augment(owner[ident], seen):
                owner[ident] = k
                return True
        return False

    for k in sorted(range(len(goal)), key=lambda k: len(candidates[k])):
        augment(k, set())
    return {k: ident for ident, k in owner.items()}
