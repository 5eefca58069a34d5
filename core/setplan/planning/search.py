"""Forward state-space search over one level's operators.

A* (the planner's default), greedy best-first (`gbfs`) or uniform cost (`ucs`: A* with a
zero heuristic, the one that proves plans shortest), with a pluggable heuristic (goal count
by default), duplicate detection on hashable states, partial-order reduction for groups of
instances that no operator binds together (`reduction.py`) and limits on nodes, time and
depth. A heuristic may offer `update(parent, child, changed_ids)` to be evaluated from its
parent's value and the identities a step changed, instead of from the whole state. Black-box
operators (solvers, simulations) are evaluated lazily: a black-box successor is queued with
its parent's heuristic and only run when it is taken from the queue, so expensive calls
happen for the successors the search actually pursues.
"""
from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..operators import BLACK_BOX, Operator, OperatorFailure, Outcome, Step
from ..state import State
from .reduction import Reduction, ReductionBroken

ALGORITHMS = ("astar", "gbfs", "ucs")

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
    parent: _Node | None
    via: SearchStep | None
    h: float | None = None          # computed once, when the node is first evaluated
    group: int = 0                  # the reduction's active group (0 without a reduction)


def search(start: State, operators: Sequence[Operator], is_goal: GoalCheck, heuristic: Heuristic,
           algorithm: str = "astar", limits: Limits = Limits(),
           forbidden: Iterable[tuple[int, tuple]] = (), services: Mapping[str, Any] | None = None,
           preferred: Callable[[Step], bool] | None = None,
           situation: Callable[[State], int] = hash,
           reduction: Reduction | None = None) -> SearchResult:
    """Find a step sequence from `start` to a state where `is_goal` holds.

    `forbidden` holds (state hash, step key) pairs that must not be taken again: the
    refinements that already failed in that situation. `preferred` marks steps tried first
    among equals (used to try the detailed twin of an abstract step first). `reduction`
    (see `Reduction.build`) expands only the steps of one independent group at a time; if a
    step breaks its assumption, or the reduced search finds nothing, the search is repeated
    without it, so the reduction never costs a plan.
    """
    if algorithm not in ALGORITHMS:
        raise ValueError(f"unknown search algorithm {algorithm!r} ({', '.join(ALGORITHMS)})")
    if reduction is not None:
        t0 = time.perf_counter()
        try:
            res = _search(start, operators, is_goal, heuristic, algorithm, limits, forbidden,
                          services, preferred, situation, reduction)
        except ReductionBroken as exc:
            res = SearchResult("broken", [], reason=str(exc))
        if res.status in ("found", "limit"):
            return res
        spent = time.perf_counter() - t0
        rest = Limits(max(limits.max_expansions - res.expansions, 1), max(limits.max_time_s - spent, 0.0),
                      limits.max_depth)
        full = _search(start, operators, is_goal, heuristic, algorithm, rest, forbidden, services,
                       preferred, situation, None)
        full.expansions += res.expansions
        full.generated += res.generated
        full.time_s += spent
        return full
    return _search(start, operators, is_goal, heuristic, algorithm, limits, forbidden, services,
                   preferred, situation, None)


def _search(start, operators, is_goal, heuristic, algorithm, limits, forbidden, services,
            preferred, situation, reduction: Reduction | None) -> SearchResult:
    t0 = time.perf_counter()
    banned = set(forbidden)
    tie = itertools.count()
    if algorithm == "ucs":
        heuristic, algorithm = _zero, "astar"
    update = getattr(heuristic, "update", None)
    h0 = heuristic(start)
    group0 = 0 if reduction is None else reduction.active(start, 0)
    root = _Node(start, 0.0, 0, None, None, h0, -1 if group0 is None else group0)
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

    def child_of(node: _Node, step: Step, after: State, outcome: Outcome, g: float) -> tuple[_Node, list[str]]:
        changed = _changed(step, outcome)
        group = node.group
        if reduction is not None and group >= 0:
            reduction.check(step, changed, group)
            nxt = reduction.active(after, group)
            group = -1 if nxt is None else nxt
        return _Node(after, g, node.depth + 1, node, SearchStep(step, outcome, after), None, group), changed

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
            node, _ = child_of(node, pending, after, outcome, g)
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
        group = node.group if reduction is not None else -1
        for op in operators:
            for step in op.ground(node.state):
                if banned and (key, step.key()) in banned:
                    continue
                if group >= 0 and not reduction.allows(step, group):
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
                child, changed = child_of(node, step, after, outcome, g)
                child.h = update(node.state, after, changed) if update is not None else heuristic(after)
                prio = _priority(algorithm, g, child.h + bonus, child.depth)
                heapq.heappush(open_list, (prio, next(tie), child, None))
    if pruned:
        return result("limit", reason=f"no plan within limits: depth {limits.max_depth}")
    return result("exhausted", reason="no plan: every reachable state was explored")


def _changed(step: Step, outcome: Outcome) -> list[str]:
    """The identities a step may have changed: its consumed inputs, what it removed and what
    it produced."""
    out = [step.binding[r.name].id for r in step.operator.inputs if r.consumed]
    out += outcome.removed
    out += [i.id for i in outcome.instances()]
    return out


def _zero(state: State) -> float:
    return 0.0


def _priority(algorithm: str, g: float, h: float, depth: int) -> tuple:
    if algorithm == "astar":
        return (g + h, h)
    return (h, -depth)
