"""World states and goals.

A state is the set of top-level instances (keyed by identity). A goal is a set of concepts;
it holds when each goal concept is matched by a distinct top-level instance of its base that
it contains (DESIGN.md, section 3). Nested instances (an element held in another instance's array) are not top-level
and so cannot meet an Object goal: this is where modeling style matters.
"""
from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence

from .concepts import Concept, Instance


class State:
    """An immutable, hashable set of top-level instances, indexed by id and by base.

    A search makes one state per generated node from its parent (`replaced`), so what a
    state costs follows the step's change, not the state's size: the hash is the XOR of the
    instances' (precomputed) hashes, updated by the instances that left and came; the order
    by id and the index by base are the parent's, with only what the step touched rebuilt,
    on first use; `cache()` holds what others derive from the state (pools of a grounding,
    a translation), never part of its identity.
    """

    __slots__ = ("_by_base", "_by_id", "_cache", "_changed", "_hash", "_order", "_parent")

    def __init__(self, instances: Iterable[Instance] | Mapping[str, Instance]) -> None:
        if isinstance(instances, Mapping):
            by_id = dict(instances)
        else:
            by_id = {}
            for inst in instances:
                if inst.id in by_id:
                    raise ValueError(f"two top-level instances share the id {inst.id!r}")
                by_id[inst.id] = inst
        self._by_id = by_id
        h = 0
        for inst in by_id.values():
            h ^= hash(inst)
        self._hash = h
        self._by_base: dict[str, tuple[Instance, ...]] = {}
        self._order: tuple[str, ...] | None = None
        self._parent: State | None = None       # what the order and index derive from
        self._changed: dict[str, Instance | None] = {}   # id -> new instance (None: removed)
        self._cache: dict | None = None

    def __getitem__(self, ident: str) -> Instance:
        return self._by_id[ident]

    def get(self, ident: str) -> Instance | None:
        return self._by_id.get(ident)

    def __contains__(self, ident: object) -> bool:
        return ident in self._by_id

    def _ids(self) -> tuple[str, ...]:
        order = self._order
        if order is None:
            parent = self._parent
            if parent is not None and parent._order is not None and \
                    all(i in parent._by_id and v is not None for i, v in self._changed.items()):
                order = parent._order             # the same identities: the same order
            else:
                order = tuple(sorted(self._by_id))
            self._order = order
        return order

    def __iter__(self) -> Iterator[Instance]:
        by_id = self._by_id
        return iter([by_id[i] for i in self._ids()])

    def __len__(self) -> int:
        return len(self._by_id)

    def ids(self) -> list[str]:
        return list(self._ids())

    def of_base(self, base: str) -> tuple[Instance, ...]:
        """The top-level instances of `base`, ordered by id."""
        found = self._by_base.get(base)
        if found is None:
            found = self._by_base[base] = self._base_tuple(base)
        return found

    def _base_tuple(self, base: str) -> tuple[Instance, ...]:
        parent = self._parent
        if parent is not None:
            before = parent._by_base.get(base)
            if before is not None:
                mine = {i: v for i, v in self._changed.items()
                        if (v is not None and v.base == base) or ((p := parent._by_id.get(i)) is not None
                        and p.base == base)}
                if not mine:
                    return before                     # untouched: the parent's tuple itself
                if all(v is not None and v.base == base and (p := parent._by_id.get(i)) is not None
                       and p.base == base for i, v in mine.items()):
                    return tuple(mine.get(i.id, i) for i in before)   # same ids, new versions
        by_id = self._by_id
        return tuple(by_id[i] for i in self._ids() if by_id[i].base == base)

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
        by_id = dict(self._by_id)
        h = self._hash
        changed: dict[str, Instance | None] = {}
        for ident in removed:
            old = by_id.pop(ident, None)
            if old is not None:
                h ^= hash(old)
                changed[ident] = None
        for inst in added:
            old = by_id.get(inst.id)
            if old is not None:
                h ^= hash(old)
            by_id[inst.id] = inst
            h ^= hash(inst)
            changed[inst.id] = inst
        child = State.__new__(State)
        child._by_id, child._hash, child._by_base, child._order = by_id, h, {}, None
        child._parent, child._changed, child._cache = self, changed, None
        return child

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return isinstance(other, State) and self._hash == other._hash and self._by_id == other._by_id

    def __repr__(self) -> str:
        return "State(" + ", ".join(repr(i) for i in self) + ")"

    def to_json(self) -> list[dict]:
        return [i.to_json() for i in self]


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
