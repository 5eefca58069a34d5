"""Heuristics for one level's search. Goal count is the default (paper's planner family)."""
from __future__ import annotations

from typing import Callable, Sequence

from ..concepts import Concept
from ..state import State, unmatched_count


def goal_count(goal: Sequence[Concept] | None, goal_holds: Callable[[State], bool]) -> Callable[[State], float]:
    """Number of goal concepts that no distinct top-level instance meets.

    For the overall goal judged by a custom test (an optimized domain keeps its goal firm),
    a state whose concepts are all met but that fails the test still counts one.
    """
    if goal is None:
        raise ValueError("goal_count needs goal concepts")

    def h(state: State) -> float:
        n = unmatched_count(state, goal)
        if n == 0 and not goal_holds(state):
            return 1.0
        return float(n)

    return h


def blind(goal, goal_holds) -> Callable[[State], float]:
    """Zero everywhere: uniform-cost search under A*."""
    return lambda state: 0.0


HEURISTICS = {"goal-count": goal_count, "blind": blind}
