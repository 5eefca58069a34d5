"""Heuristics for one level's search: goal count (the default), zero, and registered ones.

A heuristic factory takes `(goal, goal_holds)` - the goal concepts (None for a firm goal test
only) and the test - and returns `h(state) -> float`. Goal count is not admissible: one step
may meet several goal concepts (an insertion fills a hole and places a part), so A* with it
returns short plans but proves nothing; a shortest-plan claim needs `zero` (uniform cost,
`--algorithm ucs`) or an admissible heuristic of one's own.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

from ..concepts import Concept
from ..state import State, unmatched_count


class GoalCount:
    """Number of goal concepts that no distinct top-level instance meets.

    For the overall goal judged by a custom test (an optimized domain keeps its goal firm),
    a state whose concepts are all met but that fails the test still counts one. Where every
    goal concept names one identity, and no two name the same, the count is updated from the
    parent's by the identities a step changed (`update`), so a node costs what its step
    changed, not the size of the state.
    """

    def __init__(self, goal: Sequence[Concept], goal_holds: Callable[[State], bool]) -> None:
        self.goal, self.goal_holds = list(goal), goal_holds
        by_id: dict[str, Concept] = {}
        for c in self.goal:
            ids = getattr(c, "ids", None)
            if not ids or len(ids) != 1 or next(iter(ids)) in by_id:
                by_id = {}
                break
            by_id[next(iter(ids))] = c
        self._by_id = by_id if len(by_id) == len(self.goal) else None
        self._unmet: dict[State, int] = {}

    def _count(self, state: State) -> int:
        if self._by_id is None:
            return unmatched_count(state, self.goal)
        n = 0
        for ident, concept in self._by_id.items():
            inst = state.get(ident)
            if inst is None or not concept.contains(inst):
                n += 1
        return n

    @property
    def counts_exactly(self) -> bool:
        """Whether the count alone decides the goal (every concept names one identity)."""
        return self._by_id is not None

    def unmet(self, state: State) -> int:
        """How many goal concepts `state` misses (remembered per state)."""
        n = self._unmet.get(state)
        if n is None:
            n = self._unmet[state] = self._count(state)
        return n

    def _h(self, state: State, n: int) -> float:
        if n == 0 and not self.goal_holds(state):
            return 1.0
        return float(n)

    def __call__(self, state: State) -> float:
        return self._h(state, self.unmet(state))

    def update(self, parent: State, child: State, changed: Iterable[str]) -> float:
        n = self._unmet.get(parent) if self._by_id is not None else None
        if n is None:
            return self(child)
        for ident in set(changed):
            concept = self._by_id.get(ident)
            if concept is None:
                continue
            before, after = parent.get(ident), child.get(ident)
            n += (after is None or not concept.contains(after)) - (before is None or not concept.contains(before))
        self._unmet[child] = n
        return self._h(child, n)


def goal_count(goal: Sequence[Concept] | None, goal_holds: Callable[[State], bool]) -> GoalCount:
    """The default heuristic (see `GoalCount`)."""
    if goal is None:
        raise ValueError("goal_count needs goal concepts")
    return GoalCount(goal, goal_holds)


def blind(goal, goal_holds) -> Callable[[State], float]:
    """Zero everywhere: uniform-cost search under A* (admissible, so plans are shortest)."""
    return lambda state: 0.0


HEURISTICS = {"goal-count": goal_count, "zero": blind, "blind": blind}


def resolve(heuristic: str | Callable, registered: Mapping[str, Callable] | None = None) -> Callable:
    """A heuristic factory by name: the domain's registered heuristics (`register.heuristic`)
    first, then the built-in ones; a callable is a factory already."""
    if callable(heuristic):
        return heuristic
    registered = dict(registered or {})
    if heuristic in registered:
        return registered[heuristic]
    if heuristic in HEURISTICS:
        return HEURISTICS[heuristic]
    raise ValueError(f"unknown heuristic {heuristic!r}; built in: {sorted(HEURISTICS)}, "
                     f"registered: {sorted(registered) or 'none'}")
