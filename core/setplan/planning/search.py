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
membership per instance (`Grounder`, grounding.py).
"""
from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..concepts import Concept
from ..operators import BLACK_BOX, Operator, OperatorFailure, Outcome, Step
from ..state import State
from .frame import Frame
from .grounding import Grounder
from .reduction import Focus, Reduction, ReductionBroken
from .symmetry import SearchSymmetry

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
    # the detail (OperatorFailure.detail, opaque here) of the failure that explains a failed
    # search: the earliest failure that carries one - the first alternative tried (a black
    # box's preferred option), the one the reason's "first:" names where it has a detail;
    # the last one is mostly a far-fetched alternative tried when the good ones had failed
    detail: dict | None = None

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
           allows: Callable[[Step], bool] | None = None, focus: Focus | None = None,
           goal: Sequence[Concept] | None = None) -> SearchResult:
    """Find a step sequence from `start` to a state where `is_goal` holds.

    `forbidden` holds (state hash, step key) pairs that must not be taken again: the
    refinements that already failed in that situation. `preferred` marks steps tried first
    among equals (used to try the detailed twin of an abstract step first). `allows`, where
    given, must accept every step taken (a refinement's frame, `frame.py`). `focus` (see
    `Focus`) expands the steps connected to the first unmet goal concept where the start's
    steps fall apart; a focused search that finds nothing is repeated without it. `reduction`
    (see `Reduction.build`) expands only the steps of one independent group at a time; if a
    step breaks its assumption, or the reduced search finds nothing, the search is repeated
    without it, so the reduction never costs a plan. `goal`, the concepts `is_goal` tests,
    lets a grounder with a `Symmetry` take one of each set of successors that differ only by
    a permutation of interchangeable instances (`symmetry.py`; complete and optimal).
    """
    if algorithm not in ALGORITHMS:
        raise ValueError(f"unknown search algorithm {algorithm!r} ({', '.join(ALGORITHMS)})")
    grounder = grounder or Grounder()
    problem = dict(start=start, operators=operators, is_goal=is_goal, heuristic=heuristic,
                   algorithm=algorithm, forbidden=forbidden, services=services, preferred=preferred,
                   situation=situation, grounder=grounder, allows=allows, goal=goal)

    def unrestricted(first: SearchResult, t0: float) -> SearchResult:
        """The full search in what the restricted first try left of the limits, its counts added."""
        spent = time.perf_counter() - t0
        left = None if limits.max_time_s is None else max(limits.max_time_s - spent, 0.0)
        rest = Limits(max(limits.max_expansions - first.expansions, 1), left, limits.max_depth)
        full = _Search(**problem, limits=rest).run()
        full.expansions += first.expansions
        full.generated += first.generated
        full.time_s += spent
        if not full.found and full.detail is None:
            full.detail = first.detail
        return full

    if focus is not None and reduction is None:
        t0 = time.perf_counter()
        res = _Search(**problem, limits=limits, focus=focus).run()
        return res if res.status != "exhausted" else unrestricted(res, t0)
    if reduction is not None:
        t0 = time.perf_counter()
        try:
            res = _Search(**problem, limits=limits, reduction=reduction).run()
        except ReductionBroken as exc:
            res = SearchResult("broken", [], reason=str(exc))
        return res if res.status in ("found", "limit", "timeout") else unrestricted(res, t0)
    return _Search(**problem, limits=limits).run()


class _Search:
    """One best-first search from `start` to a state where `is_goal` holds.

    `run()` is the loop: take the best queue entry (`_take`), test the goal, stop at a limit,
    expand the node (`_expand`) - until the queue is empty. A queue entry is
    (priority, tie, node, pending, bonus, unchecked): `pending` None is a node evaluated
    already, a `Step` a successor queued unapplied (under A*, and every black box), a
    `_Successors` one operator's steps of a node, grounded as they are taken. `bonus` (-0.5)
    marks preferred steps; `unchecked` a step whose precondition was deferred to its taking.
    """

    def __init__(self, *, start: State, operators: Sequence[Operator], is_goal: GoalCheck,
                 heuristic: Heuristic, algorithm: str, limits: Limits,
                 forbidden: Iterable[tuple[int, tuple]] = (), services: Mapping[str, Any] | None = None,
                 preferred: Callable[[Step], bool] | None = None,
                 situation: Callable[[State], int] = hash, grounder: Grounder,
                 reduction: Reduction | None = None, allows: Callable[[Step], bool] | None = None,
                 focus: Focus | None = None, goal: Sequence[Concept] | None = None) -> None:
        self.t0 = time.perf_counter()
        if algorithm == "ucs":
            heuristic, algorithm = _zero, "astar"
        self.operators, self.is_goal, self.heuristic, self.algorithm = operators, is_goal, heuristic, algorithm
        self.update = getattr(heuristic, "update", None)    # incremental evaluation, where offered
        self.limits, self.banned, self.services = limits, set(forbidden), services
        self.preferred, self.situation, self.grounder = preferred, situation, grounder
        self.reduction, self.allows, self.focus = reduction, allows, focus
        self.twin = getattr(preferred, "operator_name", None)   # the one operator with preferred steps
        self.admit = getattr(allows, "admits", None)            # a frame, tested per bound instance
        self.frame = allows if isinstance(allows, Frame) else None   # its start read from indexes
        # A* evaluates a successor only when it is taken from the queue, queued meanwhile under
        # a lower bound of its priority (exact where h is consistent): of a node's many children
        # only those the search reaches are applied (`_lower_bound`)
        self.lazy = algorithm == "astar"
        self.kept: dict = {}                 # the frame-filtered pools (`Grounder.ground`)
        self.tie = itertools.count()
        self.expansions = self.generated = 0
        self.pruned = False
        self.failures: list[tuple[str, str]] = []
        self.explains = None                 # the detail that explains a failure: SearchResult.detail
        self.sym = self._symmetry(start, goal)
        h0 = heuristic(start)
        group0 = 0 if reduction is None else reduction.active(start, 0)
        root = _Node(start, 0.0, 0, None, None, h0, -1 if group0 is None else group0)
        self.open: list = [(_priority(algorithm, 0.0, h0, 0), next(self.tie), root, None, 0.0, False)]
        self.best_g: dict[State, float] = {start: 0.0}

    def _symmetry(self, start: State, goal: Sequence[Concept] | None) -> SearchSymmetry | None:
        """This search's symmetry reduction, where the grounder has one: every name the
        search's own restrictions spell (banned steps, the frame, the preferred twin) is
        taken out of it, as the goal's and the operators' are."""
        known = self.grounder.symmetry
        if known is None or not goal:
            return None
        restrictions: list = [tuple(self.banned)]
        if self.allows is not None:
            own = getattr(self.allows, "own", None)
            restrictions.append(self.allows if own is None else tuple(own))
        if self.preferred is not None:
            restrictions.append(self.preferred)
        group_of = self.reduction.group_of if self.reduction is not None else None
        return known.for_search(start, self.operators, goal, restrictions, group_of)

    def run(self) -> SearchResult:
        """Best-first: pop, goal test, limits, expand (which pushes), until the queue is empty.

        The queue is emptied on the way out: its lazy entries' generators refer back to this
        search, a cycle that would otherwise keep every queued node and state alive until the
        cyclic collector ran (which planning defers: `plans_collector`)."""
        try:
            return self._loop()
        finally:
            self.open.clear()
            self.best_g.clear()
            self.kept.clear()

    def _loop(self) -> SearchResult:
        while self.open:
            node = self._take(heapq.heappop(self.open))
            if node is None:
                continue
            if self.is_goal(node.state):
                return self._result("found", node)
            stop = self._stopped()
            if stop is not None:
                return stop
            if node.depth >= self.limits.max_depth:
                self.pruned = True
                continue
            self._expand(node)
        if self.pruned:
            return self._result("limit", reason=f"no plan within limits: depth {self.limits.max_depth}")
        return self._result("exhausted", reason="no plan: every reachable state was explored")

    # ------------------------------------------------------------------ taking an entry
    def _take(self, entry: tuple) -> _Node | None:
        """The node a queue entry stands for, evaluated now where it was queued unapplied;
        None where there is none to expand (failed, reached cheaper, or queued again)."""
        prio, t, node, pending, bonus, unchecked = entry
        if type(pending) is _Successors:             # a node's successors, generated on demand
            step = next(pending, None)
            if step is None:
                return None
            self.generated += 1
            # the rest keep their place: the same priority and tie as this entry
            heapq.heappush(self.open, (prio, t, node, pending, bonus, False))
            pending, unchecked = step, False
        if pending is not None:                       # a successor queued unevaluated
            return self._evaluate(prio, node, pending, bonus, unchecked)
        if node.g > self.best_g.get(node.state, float("inf")):
            return None
        return node

    def _evaluate(self, prio: tuple, parent: _Node, step: Step, bonus: float, unchecked: bool) -> _Node | None:
        """`step` applied to `parent` when the queue reached it; the child is queued again
        where its real priority is worse than the bound it waited under."""
        op = step.operator
        if unchecked and not op.precondition(step.binding, parent.state):
            return None                               # its precondition, checked only now
        made = self._advance(parent, step)
        if made is None:
            return None
        node, changed = made
        if op.kind != BLACK_BOX:
            node.h = self._h(parent, node, changed)
            real = _priority(self.algorithm, node.g, node.h + bonus, node.depth)
            if real > prio:                           # not the best any more: back in the queue
                self._push(real, node, None, bonus)
                return None
        return node

    def _advance(self, parent: _Node, step: Step) -> tuple[_Node, list[str]] | None:
        """`step` applied to `parent`: (child node, what changed), or None where the step fails
        (recorded) or reaches a state already reached at no higher cost."""
        try:
            after, outcome = step.operator.apply(step, parent.state, self.services)
        except OperatorFailure as exc:
            self.failures.append((step.label(), exc.reason))
            if self.explains is None and exc.detail is not None:
                self.explains = exc.detail
            return None
        g = parent.g + step.operator.cost
        if self.best_g.get(after, float("inf")) <= g:
            return None
        self.best_g[after] = g
        changed = _changed(step, outcome)
        group = parent.group
        if self.reduction is not None and group >= 0:
            self.reduction.check(step, changed, group)
            nxt = self.reduction.active(after, group)
            group = -1 if nxt is None else nxt
        via = SearchStep(step, outcome, after)
        return _Node(after, g, parent.depth + 1, parent, via, None, group), changed

    def _h(self, parent: _Node, child: _Node, changed: list[str]) -> float:
        if self.update is not None:
            return self.update(parent.state, child.state, changed)
        return self.heuristic(child.state)

    def _stopped(self) -> SearchResult | None:
        """The result where a limit ends the search before the next expansion."""
        limits = self.limits
        if self.expansions >= limits.max_expansions:
            return self._result("limit", reason=f"no plan within limits: {limits.max_expansions} expansions")
        if limits.max_time_s is not None and time.perf_counter() - self.t0 > limits.max_time_s:
            return self._result("timeout", reason=f"stopped by the timeout of {limits.max_time_s:g} s (a "
                                                  f"wall-clock limit the caller set; the search limits "
                                                  f"were not reached)")
        return None

    # ------------------------------------------------------------------ expanding a node
    def _expand(self, node: _Node) -> None:
        """Queue `node`'s successors: per operator (lazy A*), or per step."""
        self.expansions += 1
        if node.h is None:               # a black-box successor, evaluated only now
            node.h = self.heuristic(node.state)
        key = self.situation(node.state) if self.banned else 0
        group = node.group if self.reduction is not None else -1
        if self.lazy and self.focus is None:
            for op in self.operators:
                if op.kind == BLACK_BOX:
                    self._queue_black_box(node, op, key, group)
                else:
                    self._queue_operator(node, op, key, group)
        else:
            self._queue_steps(node, key, group)

    def _queue_operator(self, node: _Node, op: Operator, key: int, group: int) -> None:
        """One queue entry for `op`'s steps, not one per successor: they are grounded when the
        entry is taken, one at a time, so a node with n children costs what the search takes
        of them (all share the entry's priority and keep its tie order); where some steps are
        preferred (their bonus, a better priority), an operator that may have them gets two
        entries, the preferred steps' and the others'."""
        split = self.preferred is not None and (self.twin is None or op.name == self.twin)
        # the precondition is tested on the binding before a Step is made, except where the
        # preferred split filters the steps first (then it is tested on fewer of them)
        defer = split and op.parameters is None and op.precondition is not None
        for choice in ((True, False) if split else (None,)):
            bonus = -0.5 if choice else 0.0
            grounded = self.grounder.ground(op, node.state, defer, self.admit, self.kept, self.sym,
                                            within=None if group < 0 else self.reduction.within(group),
                                            frame=self.frame)
            steps = _Successors(self._admitted(grounded, node.state, key, group,
                                               allows=None if self.admit else self.allows,
                                               precondition=op.precondition if defer else None,
                                               preferred=self.preferred if split else None, choice=choice))
            self._push(_lower_bound(node.g, node.h, op.cost, bonus), node, steps, bonus)

    def _queue_black_box(self, node: _Node, op: Operator, key: int, group: int) -> None:
        """Every step of a black-box operator, each queued unapplied."""
        for step in self._admitted(self.grounder.ground(op, node.state), node.state, key, group,
                                   allows=self.allows):
            self.generated += 1
            self._push_unapplied(node, op, step)

    def _queue_steps(self, node: _Node, key: int, group: int) -> None:
        """Every successor of `node` queued one by one (a focused search, and greedy search);
        under A* unapplied, its precondition deferred where the operator allows."""
        candidates = []
        for op in self.operators:
            # under A*, a formula step without parameter choices is queued before its
            # precondition is checked: most queued steps are never taken
            defer = self.lazy and op.kind != BLACK_BOX and op.parameters is None and op.precondition is not None
            sym = self.sym if op.kind != BLACK_BOX else None
            for step in self._admitted(self.grounder.ground(op, node.state, defer, sym=sym), node.state, key,
                                       group, allows=self.allows):
                candidates.append((op, step, defer))
        if self.focus is not None:
            candidates, parts = self.focus.select(node.state, candidates)
            if node.parent is None and parts < 2:
                self.focus = None         # the start does not fall apart: nothing to focus on
        for op, step, defer in candidates:
            self.generated += 1
            self._queue_step(node, op, step, defer)

    def _queue_step(self, node: _Node, op: Operator, step: Step, defer: bool) -> None:
        if op.kind == BLACK_BOX:
            self._push_unapplied(node, op, step)
            return
        bonus = -0.5 if self.preferred is not None and self.preferred(step) else 0.0
        if self.lazy:
            self._push(_lower_bound(node.g, node.h, op.cost, bonus), node, step, bonus, defer)
            return
        made = self._advance(node, step)
        if made is None:
            return
        child, changed = made
        child.h = self._h(node, child, changed)
        self._push(_priority(self.algorithm, child.g, child.h + bonus, child.depth), child, None, bonus)

    def _push_unapplied(self, node: _Node, op: Operator, step: Step) -> None:
        """A black-box step, queued with its parent's heuristic: applied only when taken."""
        bonus = -0.5 if self.preferred is not None and self.preferred(step) else 0.0
        prio = _priority(self.algorithm, node.g + op.cost, node.h + bonus, node.depth + 1)
        self._push(prio, node, step, bonus)

    def _push(self, prio: tuple, node: _Node, pending, bonus: float, unchecked: bool = False) -> None:
        heapq.heappush(self.open, (prio, next(self.tie), node, pending, bonus, unchecked))

    def _admitted(self, steps: Iterable[Step], state: State, key: int, group: int, *,
                  allows: Callable[[Step], bool] | None, precondition=None,
                  preferred: Callable[[Step], bool] | None = None, choice: bool | None = None) -> Iterator[Step]:
        """The steps a node may take: not banned in its situation, in the reduction's active
        group, within the frame and (where it was deferred) meeting the precondition; with
        `preferred`, only those it marks (`choice` True) or only the others."""
        banned, reduction = self.banned, self.reduction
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

    def _result(self, status: str, node: _Node | None = None, reason: str = "") -> SearchResult:
        failures = self.failures
        if status != "found" and failures:
            reason += f" (black-box failures: {len(failures)}; first: {failures[0][0]}: {failures[0][1]})"
        steps: list[SearchStep] = []
        while node is not None and node.via is not None:
            steps.append(node.via)
            node = node.parent
        return SearchResult(status, steps[::-1], self.expansions, self.generated,
                            time.perf_counter() - self.t0, reason, failures,
                            self.explains if status != "found" else None)


class _Successors:
    """A node's steps of one operator, grounded as the search takes them (a queue entry)."""

    __slots__ = ("_it",)

    def __init__(self, steps: Iterator[Step]) -> None:
        self._it = steps

    def __iter__(self) -> _Successors:
        return self

    def __next__(self) -> Step:
        return next(self._it)


def _lower_bound(g: float, h: float, cost: float, bonus: float) -> tuple:
    """A* priority a child of (g, h) via a step of `cost` cannot beat where h is consistent
    (h(child) >= h - cost and >= 0): f >= max(g + h, g + cost). Exact for the zero heuristic."""
    hc = max(h - cost, 0.0)
    return (max(g + h, g + cost), hc + bonus)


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
