"""World states and goals.

A state is the set of top-level instances (keyed by identity). A goal is a set of concepts;
it holds when each goal concept is matched by a distinct top-level instance of its base that
it contains (DESIGN.md, section 3). Nested instances (an element held in another instance's array) are not top-level
and so cannot meet an Object goal: this is where modeling style matters.
"""
from __future__ import annotations

from typing import Iterable, Iterator, Mapping, Sequence

from .concepts import Concept, Instance


class State:
    """An immutable, hashable set of top-level instances, indexed by id and by base."""

    __slots__ = ("_by_id", "_hash", "_by_base")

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
        self._hash = hash(frozenset(by_id.values()))
        self._by_base: dict[str, tuple[Instance, ...]] | None = None

    def __getitem__(self, ident: str) -> Instance:
        return self._by_id[ident]

    def get(self, ident: str) -> Instance | None:
        return self._by_id.get(ident)

    def __contains__(self, ident: object) -> bool:
        return ident in self._by_id

    def __iter__(self) -> Iterator[Instance]:
        return iter(sorted(self._by_id.values(), key=lambda i: i.id))

    def __len__(self) -> int:
        return len(self._by_id)

    def ids(self) -> list[str]:
        return sorted(self._by_id)

    def of_base(self, base: str) -> tuple[Instance, ...]:
        index = self._by_base
        if index is None:
            index = {}
            for inst in sorted(self._by_id.values(), key=lambda i: i.id):
                index.setdefault(inst.base, []).append(inst)
            index = {k: tuple(v) for k, v in index.items()}
            self._by_base = index
        return index.get(base, ())

    def replaced(self, removed: Iterable[str], added: Iterable[Instance]) -> "State":
        by_id = dict(self._by_id)
        for ident in removed:
            by_id.pop(ident, None)
        for inst in added:
            by_id[inst.id] = inst
        return State(by_id)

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
    assignment = _max_matching(state, goal)
    return assignment if len(assignment) == len(goal) else None


def unmatched_count(state: State, goal: Sequence[Concept]) -> int:
    """How many goal concepts no distinct top-level instance can meet (0: goal holds)."""
    return len(goal) - len(_max_matching(state, goal))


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
