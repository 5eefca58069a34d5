"""Forward state-space search over one level's operators.

Greedy best-first (default) or A*, with a pluggable heuristic (goal count by default),
duplicate detection on hashable states and limits on nodes, time and depth. Black-box
operators (solvers, simulations) are evaluated lazily: a black-box successor is queued with
its parent's heuristic and only run when it is taken from the queue, so expensive calls
happen for the successors the search actually pursues.
"""
from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Sequence

from ..operators import BLACK_BOX, Operator, OperatorFailure, Outcome, Step
from ..state import State

Heuristic = Callable[[State], float]
GoalCheck = Callable[[State], bool]


@dataclass(frozen=True)
class Limits:
    """Bounds on one search. A search that reaches one ends with status "limit"."""

    max_expansions: int = 200_000
    max_time_s: float = 120.0
    max_depth: int = 5_000


@dataclass
class SearchStep:
    step: Step
    outcome: Outcome
    state: State            # the state after the step


@dataclass
class SearchResult:
    status: str             # "found", "exhausted" (no plan exists), "limit"
    steps: list[SearchStep]
    expansions: int = 0
    generated: int = 0
    time_s: float = 0.0
    reason: str = ""
    failures: list[tuple[str, str]] = field(default_factory=list)   # black-box failures seen

    @property
    def found(self) -> bool:
        return self.status == "found"


@dataclass
class _Node:
    state: State
    g: float
    depth: int
    parent: "_Node | None"
    via: SearchStep | None
    h: float | None = None          # computed once, when the node is first evaluated


def search(start: State, operators: Sequence[Operator], is_goal: GoalCheck, heuristic: Heuristic,
           algorithm: str = "gbfs", limits: Limits = Limits(),
           forbidden: Iterable[tuple[int, tuple]] = (), services: Mapping[str, Any] | None = None,
           preferred: Callable[[Step], bool] | None = None,
           situation: Callable[[State], int] = hash) -> SearchResult:
    """Find a step sequence from `start` to a state where `is_goal` holds.

    `forbidden` holds (state hash, step key) pairs that must not be taken again: the
    refinements that already failed in that situation. `preferred` marks steps tried first
    among equals (used to try the detailed twin of an abstract step first).
    """
    if algorithm not in ("gbfs", "astar"):
        raise ValueError(f"unknown search algorithm {algorithm!r} (gbfs or astar)")
    t0 = time.perf_counter()
    banned = set(forbidden)
    tie = itertools.count()
    h0 = heuristic(start)
    root = _Node(start, 0.0, 0, None, None, h0)
    open_list: list = [(_priority(algorithm, 0.0, h0, 0), next(tie), root, None)]
    best_g: dict[State, float] = {start: 0.0}
    expansions = generated = 0
    pruned = False
    failures: list[tuple[str, str]] = []

    def result(status: str, node: _Node | None = None, reason: str = "") -> SearchResult:
        if status != "found" and failures:
            reason += f" (black-box failures: {len(failures)}; first: {failures[0][0]}: {failures[0][1]})"
        steps: list[SearchStep] = []
        while node is not None and node.via is not None:
            steps.append(node.via)
            node = node.parent
        return SearchResult(status, steps[::-1], expansions, generated,
                            time.perf_counter() - t0, reason, failures)

    while open_list:
        _, _, node, pending = heapq.heappop(open_list)
        if pending is not None:                       # a lazily evaluated black-box step
            try:
                after, outcome = pending.operator.apply(pending, node.state, services)
            except OperatorFailure as exc:
                failures.append((pending.label(), exc.reason))
                continue
            g = node.g + pending.operator.cost
            if after in best_g and best_g[after] <= g:
                continue
            best_g[after] = g
            node = _Node(after, g, node.depth + 1, node, SearchStep(pending, outcome, after))
        elif node.g > best_g.get(node.state, float("inf")):
            continue
        if is_goal(node.state):
            return result("found", node)
        if expansions >= limits.max_expansions:
            return result("limit", reason=f"no plan within limits: {limits.max_expansions} expansions")
        if time.perf_counter() - t0 > limits.max_time_s:
            return result("limit", reason=f"no plan within limits: {limits.max_time_s:g} s")
        if node.depth >= limits.max_depth:
            pruned = True
            continue
        expansions += 1
        if node.h is None:               # a black-box successor, evaluated only now
            node.h = heuristic(node.state)
        h_parent = node.h
        key = situation(node.state) if banned else 0
        for op in operators:
            for step in op.ground(node.state):
                if banned and (key, step.key()) in banned:
                    continue
                generated += 1
                bonus = -0.5 if preferred is not None and preferred(step) else 0.0
                if op.kind == BLACK_BOX:
                    prio = _priority(algorithm, node.g + op.cost, h_parent + bonus, node.depth + 1)
                    heapq.heappush(open_list, (prio, next(tie), node, step))
                    continue
                try:
                    after, outcome = op.apply(step, node.state, services)
                except OperatorFailure as exc:
                    failures.append((step.label(), exc.reason))
                    continue
                g = node.g + op.cost
                if best_g.get(after, float("inf")) <= g:
                    continue
                best_g[after] = g
                child = _Node(after, g, node.depth + 1, node, SearchStep(step, outcome, after), heuristic(after))
                prio = _priority(algorithm, g, child.h + bonus, child.depth)
                heapq.heappush(open_list, (prio, next(tie), child, None))
    if pruned:
        return result("limit", reason=f"no plan within limits: depth {limits.max_depth}")
    return result("exhausted", reason="no plan: every reachable state was explored")


def _priority(algorithm: str, g: float, h: float, depth: int) -> tuple:
    if algorithm == "astar":
        return (g + h, h)
    return (h, -depth)
