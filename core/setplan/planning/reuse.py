"""Refinement reuse: try the last refinement of the same abstract operator before searching.

An abstract step's refinements repeat: every insertion of a part below the product level is
the same few detailed steps on other identities. The planner remembers, per level and
abstract operator, the detailed plan a search found last, as operator names, bound
identities and parameters. For the next step of that operator it maps the identities the
abstract step bound (old -> new) and replays the plan on the current state: every step must
bind instances in its input concepts, pass its precondition, offer its parameters among the
operator's choices, not be forbidden in its situation, and apply; and the sub-goal must hold
at the end. Anything else and the planner searches as usual, so reuse never costs a plan;
what it returns is a valid refinement checked like any other (and counted as `reused`).
Only on levels of formula operators (a black box may answer differently) and not under
uniform cost, which promises shortest plans.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..operators import Operator, OperatorFailure, Step
from ..state import State
from .search import SearchResult, SearchStep


@dataclass(frozen=True)
class Skeleton:
    """A refinement as names: the abstract binding's ids and each detailed step's choice."""

    abstract_ids: tuple[tuple[str, str], ...]           # (role, id) of the abstract step
    steps: tuple[tuple[str, tuple[tuple[str, str], ...], tuple[tuple[str, Any], ...]], ...]


class Experience:
    """The last refinement found per (level, abstract operator)."""

    def __init__(self) -> None:
        self._last: dict[tuple[str, str], Skeleton] = {}

    def remember(self, level: str, parent: Step, steps: Sequence[SearchStep]) -> None:
        self._last[(level, parent.operator.name)] = Skeleton(
            tuple(sorted((r, i.id) for r, i in parent.binding.items())),
            tuple((s.step.operator.name, tuple((r, i.id) for r, i in s.step.binding.items()),
                   tuple(s.step.params.items())) for s in steps))

    def replay(self, level: str, parent: Step, state: State, operators: Iterable[Operator],
               is_goal: Callable[[State], bool], forbidden: set, situation: Callable[[State], int],
               services: Mapping[str, Any] | None) -> SearchResult | None:
        """The remembered refinement on this step and state, or None where it does not fit."""
        skeleton = self._last.get((level, parent.operator.name))
        if skeleton is None:
            return None
        new = {r: i.id for r, i in parent.binding.items()}
        if set(new) != {r for r, _ in skeleton.abstract_ids}:
            return None
        id_map = {old: new[r] for r, old in skeleton.abstract_ids}
        if len(set(id_map.values())) != len(id_map):
            return None
        # identities swap both ways: the old step's instance may play a part in the new one
        swap = dict(id_map)
        for old, now in id_map.items():
            if now not in swap:
                swap[now] = old
        by_name = {op.name: op for op in operators}
        steps: list[SearchStep] = []
        for name, binding_ids, params in skeleton.steps:
            op = by_name.get(name)
            if op is None:
                return None
            binding = {}
            for role in op.inputs:
                ident = dict(binding_ids).get(role.name)
                inst = state.get(swap.get(ident, ident)) if ident is not None else None
                if inst is None or not role.concept.contains(inst):
                    return None
                binding[role.name] = inst
            if op.precondition is not None and not op.precondition(binding, state):
                return None
            chosen = dict(params)
            if op.parameters is not None and chosen not in [dict(p) for p in op.parameters(binding, state)]:
                return None
            step = Step(op, binding, chosen)
            if forbidden and (situation(state), step.key()) in forbidden:
                return None
            try:
                after, outcome = op.apply(step, state, services)
            except OperatorFailure:
                return None
            steps.append(SearchStep(step, outcome, after))
            state = after
            if is_goal(state) and len(steps) < len(skeleton.steps):
                return None                 # the goal came early: the search may do better
        if not is_goal(state):
            return None
        return SearchResult("found", steps, expansions=len(steps), generated=len(steps))
