"""Forward state-space search over one level's operators.

A* (the planner's default), greedy best-first (`gbfs`) or uniform cost (`ucs`: A* with a
zero heuristic, the one that proves plans shortest), with a pluggable heuristic (goal count
by default), duplicate detection on hashable states, partial-order reduction for groups of
instances that no operator binds together (`reduction.py`) and limits on expansions and
depth (a wall-clock timeout only where the caller sets one). A heuristic may offer `update(parent, child, changed_ids)` to be evaluated from its
parent's value and the identities a step changed, instead of from the whole state.
Successors are evaluated lazily where the order allows it: under A* every successor is queued
unapplied under a lower bound of its priority (the parent's f, exact for consistent
heuristics and for ucs) and applied when taken from the queue - of the n children of a node
on a plateau, A* then applies the one it follows, not all n. They are also generated lazily:
outside a focused search, a node queues one entry per operator (two where some of its steps
are preferred: those and the others), and
taking it grounds that operator's next step (`_Successors`); the pop order is the one that
queueing every step would give (same priority, same tie), but a node with n children costs
what the search takes of them, not n - with 1000 parts the L0 search went from 10^6
generated steps to 2000. Black-box operators (solvers,
simulations) are queued with their parent's heuristic under every algorithm, so expensive
calls happen for the successors the search actually pursues. Grounding remembers concept
membership per instance (`Grounder`).
"""
from __future__ import annotations

import heapq
import itertools
import time
from bisect import bisect_left, insort
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..operators import BLACK_BOX, Operator, OperatorFailure, Outcome, Step
from ..state import State
from .reduction import Focus, Reduction, ReductionBroken

ALGORITHMS = ("astar", "gbfs", "ucs")

Heuristic = Callable[[State], float]
GoalCheck = Callable[[State], bool]


@dataclass(frozen=True)
class Limits:
    """Bounds on one search. A search that reaches one ends with status "limit".

    The bounds that decide success count work (expansions, depth), so the same input gives
    the same answer on any machine and under any load. `max_time_s` is only a caller's
    wall-clock timeout (None: none); a search it stops ends with its own status, "timeout".
    """

    max_expansions: int = 200_000
    max_time_s: float | None = None
    max_depth: int = 5_000


@dataclass
class SearchStep:
    step: Step
    outcome: Outcome
    state: State            # the state after the step


@dataclass
class SearchResult:
    status: str             # "found", "exhausted" (no plan exists), "limit", "timeout" (the caller's clock)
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
           reduction: Reduction | None = None, grounder: Grounder | None = None,
           allows: Callable[[Step], bool] | None = None, focus: Focus | None = None) -> SearchResult:
    """Find a step sequence from `start` to a state where `is_goal` holds.

    `forbidden` holds (state hash, step key) pairs that must not be taken again: the
    refinements that already failed in that situation. `preferred` marks steps tried first
    among equals (used to try the detailed twin of an abstract step first). `allows`, where
    given, must accept every step taken (a refinement's frame, `frame.py`). `focus` (see
    `Focus`) expands the steps connected to the first unmet goal concept where the start's
    steps fall apart; a focused search that finds nothing is repeated without it. `reduction`
    (see `Reduction.build`) expands only the steps of one independent group at a time; if a
    step breaks its assumption, or the reduced search finds nothing, the search is repeated
    without it, so the reduction never costs a plan.
    """
    if algorithm not in ALGORITHMS:
        raise ValueError(f"unknown search algorithm {algorithm!r} ({', '.join(ALGORITHMS)})")
    grounder = grounder or Grounder()
    def unrestricted(first: SearchResult, t0: float) -> SearchResult:
        """The full search in what the restricted first try left of the limits, its counts added."""
        spent = time.perf_counter() - t0
        left = None if limits.max_time_s is None else max(limits.max_time_s - spent, 0.0)
        rest = Limits(max(limits.max_expansions - first.expansions, 1), left, limits.max_depth)
        full = _search(start, operators, is_goal, heuristic, algorithm, rest, forbidden, services,
                       preferred, situation, None, grounder, allows)
        full.expansions += first.expansions
        full.generated += first.generated
        full.time_s += spent
        return full

    if focus is not None and reduction is None:
        t0 = time.perf_counter()
        res = _search(start, operators, is_goal, heuristic, algorithm, limits, forbidden, services,
                      preferred, situation, None, grounder, allows, focus)
        return res if res.status != "exhausted" else unrestricted(res, t0)
    if reduction is not None:
        t0 = time.perf_counter()
        try:
            res = _search(start, operators, is_goal, heuristic, algorithm, limits, forbidden,
                          services, preferred, situation, reduction, grounder, allows)
        except ReductionBroken as exc:
            res = SearchResult("broken", [], reason=str(exc))
        return res if res.status in ("found", "limit", "timeout") else unrestricted(res, t0)
    return _search(start, operators, is_goal, heuristic, algorithm, limits, forbidden, services,
                   preferred, situation, None, grounder, allows)


def _search(start, operators, is_goal, heuristic, algorithm, limits, forbidden, services,
            preferred, situation, reduction: Reduction | None, grounder: Grounder,
            allows: Callable[[Step], bool] | None = None, focus: Focus | None = None) -> SearchResult:
    t0 = time.perf_counter()
    banned = set(forbidden)
    tie = itertools.count()
    if algorithm == "ucs":
        heuristic, algorithm = _zero, "astar"
    update = getattr(heuristic, "update", None)
    h0 = heuristic(start)
    group0 = 0 if reduction is None else reduction.active(start, 0)
    root = _Node(start, 0.0, 0, None, None, h0, -1 if group0 is None else group0)
    open_list: list = [(_priority(algorithm, 0.0, h0, 0), next(tie), root, None, 0.0, False)]
    best_g: dict[State, float] = {start: 0.0}
    expansions = generated = 0
    pruned = False
    failures: list[tuple[str, str]] = []
    # A* evaluates a successor only when it is taken from the queue, queued meanwhile under
    # a lower bound of its priority (exact where h is consistent): of a node's many children
    # only those the search reaches are applied (`_lower_bound`)
    lazy = algorithm == "astar"
    kept: dict = {}                     # the frame-filtered pools (`Grounder.ground`)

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

    def advance(parent, step):
        """`step` applied to `parent`: (child node, what changed), or None where the step fails
        (recorded) or reaches a state already reached at no higher cost."""
        try:
            after, outcome = step.operator.apply(step, parent.state, services)
        except OperatorFailure as exc:
            failures.append((step.label(), exc.reason))
            return None
        g = parent.g + step.operator.cost
        if best_g.get(after, float("inf")) <= g:
            return None
        best_g[after] = g
        return child_of(parent, step, after, outcome, g)

    while open_list:
        prio, t, node, pending, bonus, unchecked = heapq.heappop(open_list)
        if type(pending) is _Successors:             # a node's successors, generated on demand
            step = next(pending, None)
            if step is None:
                continue
            generated += 1
            # the rest keep their place: the same priority and tie as this entry
            heapq.heappush(open_list, (prio, t, node, pending, bonus, False))
            pending, unchecked = step, False
        if pending is not None:                       # a successor queued unevaluated
            op = pending.operator
            if unchecked and not op.precondition(pending.binding, node.state):
                continue                              # its precondition, checked only now
            made = advance(node, pending)
            if made is None:
                continue
            parent = node
            node, changed = made
            if op.kind != BLACK_BOX:
                node.h = update(parent.state, node.state, changed) if update is not None else heuristic(node.state)
                real = _priority(algorithm, node.g, node.h + bonus, node.depth)
                if real > prio:                       # not the best any more: back in the queue
                    heapq.heappush(open_list, (real, next(tie), node, None, bonus, False))
                    continue
        elif node.g > best_g.get(node.state, float("inf")):
            continue
        if is_goal(node.state):
            return result("found", node)
        if expansions >= limits.max_expansions:
            return result("limit", reason=f"no plan within limits: {limits.max_expansions} expansions")
        if limits.max_time_s is not None and time.perf_counter() - t0 > limits.max_time_s:
            return result("timeout", reason=f"stopped by the timeout of {limits.max_time_s:g} s (a wall-clock "
                                            f"limit the caller set; the search limits were not reached)")
        if node.depth >= limits.max_depth:
            pruned = True
            continue
        expansions += 1
        if node.h is None:               # a black-box successor, evaluated only now
            node.h = heuristic(node.state)
        h_parent = node.h
        key = situation(node.state) if banned else 0
        group = node.group if reduction is not None else -1
        twin = getattr(preferred, "operator_name", None)     # the one operator with preferred steps
        admit = getattr(allows, "admits", None)             # a frame, tested per bound instance
        if lazy and focus is None:
            # one queue entry per operator, not per successor: its steps are grounded when
            # the entry is taken, one at a time, so a node with n children costs what the
            # search takes of them (all share the entry's priority and keep its tie order);
            # where some steps are preferred (their bonus, a better priority), an operator
            # that may have them gets two entries, the preferred steps' and the others'
            for op in operators:
                if op.kind == BLACK_BOX:
                    for step in _filtered(grounder.ground(op, node.state), banned, key, group, reduction,
                                          allows, None, node.state):
                        generated += 1
                        bonus = -0.5 if preferred is not None and preferred(step) else 0.0
                        prio = _priority(algorithm, node.g + op.cost, h_parent + bonus, node.depth + 1)
                        heapq.heappush(open_list, (prio, next(tie), node, step, bonus, False))
                    continue
                defer = op.parameters is None and op.precondition is not None
                split = preferred is not None and (twin is None or op.name == twin)
                for choice in ((True, False) if split else (None,)):
                    bonus = -0.5 if choice else 0.0
                    steps = _Successors(_filtered(grounder.ground(op, node.state, defer, admit, kept), banned,
                                                  key, group, reduction, None if admit else allows,
                                                  op.precondition if defer else None, node.state,
                                                  preferred if split else None, choice))
                    heapq.heappush(open_list, (_lower_bound(node.g, h_parent, op.cost, bonus), next(tie), node,
                                               steps, bonus, False))
            continue
        candidates = []
        for op in operators:
            # under A*, a formula step without parameter choices is queued before its
            # precondition is checked: most queued steps are never taken
            defer = lazy and op.kind != BLACK_BOX and op.parameters is None and op.precondition is not None
            for step in grounder.ground(op, node.state, defer):
                if banned and (key, step.key()) in banned:
                    continue
                if group >= 0 and not reduction.allows(step, group):
                    continue
                if allows is not None and not allows(step):
                    continue
                candidates.append((op, step, defer))
        if focus is not None:
            candidates, parts = focus.select(node.state, candidates)
            if node.parent is None and parts < 2:
                focus = None              # the start does not fall apart: nothing to focus on
        for op, step, defer in candidates:
            generated += 1
            bonus = -0.5 if preferred is not None and preferred(step) else 0.0
            if op.kind == BLACK_BOX:
                prio = _priority(algorithm, node.g + op.cost, h_parent + bonus, node.depth + 1)
                heapq.heappush(open_list, (prio, next(tie), node, step, bonus, False))
                continue
            if lazy:
                heapq.heappush(open_list, (_lower_bound(node.g, h_parent, op.cost, bonus),
                                           next(tie), node, step, bonus, defer))
                continue
            made = advance(node, step)
            if made is None:
                continue
            child, changed = made
            child.h = update(node.state, child.state, changed) if update is not None else heuristic(child.state)
            prio = _priority(algorithm, child.g, child.h + bonus, child.depth)
            heapq.heappush(open_list, (prio, next(tie), child, None, bonus, False))
    if pruned:
        return result("limit", reason=f"no plan within limits: depth {limits.max_depth}")
    return result("exhausted", reason="no plan: every reachable state was explored")


class _Successors:
    """A node's steps of one operator, grounded as the search takes them (a queue entry)."""

    __slots__ = ("_it",)

    def __init__(self, steps: Iterator[Step]) -> None:
        self._it = steps

    def __iter__(self) -> _Successors:
        return self

    def __next__(self) -> Step:
        return next(self._it)


def _filtered(steps: Iterable[Step], banned: set, key: int, group: int, reduction: Reduction | None,
              allows: Callable[[Step], bool] | None, precondition, state: State,
              preferred: Callable[[Step], bool] | None = None, choice: bool | None = None) -> Iterator[Step]:
    """The steps a node may take: not banned in its situation, in the reduction's active
    group, within the frame and (where it was deferred) meeting the precondition; with
    `preferred`, only those it marks (`choice` True) or only the others."""
    for step in steps:
        if preferred is not None and bool(preferred(step)) is not choice:
            continue
        if banned and (key, step.key()) in banned:
            continue
        if group >= 0 and not reduction.allows(step, group):
            continue
        if allows is not None and not allows(step):
            continue
        if precondition is not None and not precondition(step.binding, state):
            continue
        yield step


def _lower_bound(g: float, h: float, cost: float, bonus: float) -> tuple:
    """A* priority a child of (g, h) via a step of `cost` cannot beat where h is consistent
    (h(child) >= h - cost and >= 0): f >= max(g + h, g + cost). Exact for the zero heuristic."""
    hc = max(h - cost, 0.0)
    return (max(g + h, g + cost), hc + bonus)


class Grounder:
    """`Operator.ground` with membership remembered: whether an instance is in a role's
    concept is decided once per (concept, instance) - instances are immutable and hashed,
    concepts fixed - instead of once per node for every instance of the base. One grounder
    serves every search of a planner (its sub-problems share most instances)."""

    def __init__(self) -> None:
        self._member: dict[int, tuple[object, dict, dict]] = {}

    def pool(self, concept, state: State) -> list:
        """The instances of `state` in `concept`, by id. A state shares its parent's tuple
        of an untouched base, and so the pool computed for that tuple."""
        entry = self._member.get(id(concept))
        if entry is None or entry[0] is not concept:
            entry = self._member[id(concept)] = (concept, {}, {})
        _, memo, pools = entry
        tup = state.of_base(concept.base)
        hit = pools.get(id(tup))
        if hit is not None and hit[0] is tup:
            return hit[1]
        out = self._derived(concept, memo, pools, state, tup)
        if out is None:
            out = []
            for inst in tup:
                inside = memo.get(inst)
                if inside is None:
                    inside = memo[inst] = concept.contains(inst)
                if inside:
                    out.append(inst)
        if len(pools) > 4096:
            pools.clear()
        pools[id(tup)] = (tup, out)                 # the tuple is kept alive: its id stays its own
        return out

    @staticmethod
    def _derived(concept, memo: dict, pools: dict, state: State, tup: tuple) -> list | None:
        """The pool from the parent state's pool and the instances that changed, or None."""
        parent, changed = state.delta()
        if parent is None:
            return None
        before = parent._by_base.get(concept.base)
        hit = pools.get(id(before)) if before is not None else None
        if hit is None or hit[0] is not before:
            return None
        out = list(hit[1])                          # the parent's pool, edited where the step changed it
        for ident, inst in changed.items():
            pos = bisect_left(out, ident, key=_by_id)
            if pos < len(out) and out[pos].id == ident:
                del out[pos]
            if inst is None or inst.base != concept.base:
                continue
            inside = memo.get(inst)
            if inside is None:
                inside = memo[inst] = concept.contains(inst)
            if inside:
                insort(out, inst, key=_by_id)
        return out

    def ground(self, op: Operator, state: State, defer: bool = False, admit=None, kept: dict | None = None):
        """The steps `op.ground(state)` yields, in the same order; with `defer`, also those
        its precondition rejects (the caller checks it before taking one). `admit(op, role,
        instance)`, where given, filters each role's pool first (a frame's per-instance
        test); `kept` remembers the filtered pools per (operator, role, pool)."""
        pools = []
        for role in op.inputs:
            pool = self.pool(role.concept, state)
            if admit is not None and pool:
                key = (id(op), role.name, id(pool))
                hit = kept.get(key) if kept is not None else None
                if hit is None or hit[0] is not pool:
                    hit = (pool, [i for i in pool if admit(op, role.name, i)])
                    if kept is not None:
                        if len(kept) > 4096:
                            kept.clear()
                        kept[key] = hit           # the pool is kept alive: its id stays its own
                pool = hit[1]
            if not pool:
                return
            pools.append(pool)
        names = [r.name for r in op.inputs]
        pre, choose = op.precondition, op.parameters
        if defer and choose is None:
            pre = None
        for binding in _bindings(names, pools):
            if pre is not None and not pre(binding, state):
                continue
            for params in (choose(binding, state) if choose else ({},)):
                yield Step(op, binding, dict(params))


def _bindings(names: list[str], pools: list[list]):
    """Every binding of distinct instances to the roles, in `itertools.product` order (one
    and two roles, the common cases, without building and checking tuples)."""
    if len(names) == 1:
        (name,), (pool,) = names, pools
        for a in pool:
            yield {name: a}
    elif len(names) == 2:
        (n1, n2), (p1, p2) = names, pools
        for a in p1:
            ida = a.id
            for b in p2:
                if b.id != ida:
                    yield {n1: a, n2: b}
    else:
        for combo in itertools.product(*pools):
            if len({i.id for i in combo}) == len(combo):
                yield dict(zip(names, combo))


def _by_id(inst) -> str:
    return inst.id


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
