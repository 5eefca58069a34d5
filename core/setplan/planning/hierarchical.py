"""The hierarchical planner (paper, section 3.3; DESIGN.md, section 4).

Plan on level k; each step of the found plan becomes a sub-problem on level k+1 whose start
is the current (more detailed) state and whose goal is the step's pinned outputs; recurse to
the bottom level, where an executor (if any) runs each step. A refinement that fails is
banned in its situation (counted as a backtracking step of level k) and, where every level
below is formulas, the plan is repaired from where it failed (the plan so far and its
refinements kept); below a black-box level, or where no repair is as short as the dismissed
plan, level k is re-planned from the sub-problem's start with the bans kept. After every
step of a level-k plan is refined, a goal the detailed state does not yet meet is handed to
level k+1 as a closing sub-problem; if that fails, the last step is banned and backtracked
like any other failed refinement.
"""
from __future__ import annotations

import gc
import itertools
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from ..concepts import Concept
from ..domain import Domain
from ..goals import step_goal
from ..operators import FORMULA, OperatorFailure, Outcome, Step
from ..state import State, match_goal
from .executor import Executor
from .frame import frame
from .heuristics import GoalCount, resolve
from .parallel import ATTEMPTS, SUBPROBLEM, NotAsAssumed, Refinement, deferrals, open_pool
from .reduction import Focus, Reduction
from .results import FailedRefinement, LevelStats, PlanNode, PlanResult
from .retries import RetryBudget, RunBudgetSpent
from .reuse import Experience
from .search import ALGORITHMS, Grounder, Limits, SearchResult, SearchStep, search
from .symmetry import Symmetry

REPLAN_EXPANSIONS = 20_000     # an executed run's re-plan after a failure: a repair, not a new search


@dataclass
class _Solved:
    ok: bool
    state: State
    nodes: list[PlanNode]
    reason: str = ""
    status: str = ""
    detail: dict | None = None      # the black box's detail of the failure that explains it


@dataclass
class _Problem:
    """One problem being solved on level k: a sub-problem's start and goal (paper, section
    3.3), and how far its solution has come."""
    k: int
    level: str
    bottom: bool
    goal: list[Concept] | None
    parent: Step | None                 # the abstract step it refines
    is_goal: Callable[[State], bool]
    h: Callable[[State], float]
    start: State
    state: State                        # the current state: the start, moved on by each refined step
    nodes: list[PlanNode] = field(default_factory=list)    # the plan so far, refinements below
    failures: list[FailedRefinement] = field(default_factory=list)
    trail: list[tuple[State, State]] = field(default_factory=list)   # per kept node: (tried in, as predicted)
    replans: int = 0
    repair: int | None = None           # a repair's bound: the dismissed plan's length

    def restart(self) -> None:
        """Back to the start: the plan so far dismissed (the bans stay with the planner)."""
        self.state, self.nodes, self.trail, self.repair = self.start, [], [], None


@dataclass
class _Failure:
    """A step of a level's plan whose refinement (or execution) failed."""
    step: Step
    why: str
    partial: list[PlanNode]             # what the refinement had found
    pre: State                          # the situation it was tried in
    predicted: State                    # the same, as this level's search predicted it
    detail: dict | None = None


class HierarchicalPlanner:
    def __init__(self, domain: Domain, algorithm: str = "astar", heuristic: str | Callable = "goal-count",
                 limits: Limits = Limits(), executor: Executor | None = None,
                 max_backtracks: int = 2000, max_replans_per_problem: int = 25,
                 progress: Callable[[str], None] | None = None, reduction: bool = True,
                 reuse: bool = True, frame: bool = True,
                 retry_budget: RetryBudget | None = None, learner: Any = None, workers: int = 1,
                 scheduler: str | None = None) -> None:
        # what plans again in one process where a parallel plan's assumption failed (parallel.py)
        self._options = dict(domain=domain, algorithm=algorithm, heuristic=heuristic, limits=limits,
                             max_backtracks=max_backtracks, max_replans_per_problem=max_replans_per_problem,
                             progress=progress, reduction=reduction, reuse=reuse, frame=frame)
        if not domain.levels:
            raise ValueError(f"domain {domain.name!r} has no levels")
        if algorithm not in ALGORITHMS:
            raise ValueError(f"unknown search algorithm {algorithm!r} ({', '.join(ALGORITHMS)})")
        self.domain, self.algorithm = domain, algorithm
        self.reduction = reduction
        self.reuse = reuse                  # replay the last refinement of an operator first
        self.frame = frame                  # refinements bind no other instance of the step's classes
        self._experience = Experience()
        self._refined: dict[tuple, tuple] = {}     # (level index, step key, state hash) -> refinement
        self.executor = executor
        self.max_backtracks = max_backtracks
        self.max_replans = max_replans_per_problem
        self.progress = progress
        self._heuristic = resolve(heuristic, domain.heuristics)
        self.stats = {lvl: LevelStats() for lvl in domain.levels}
        self.forbidden: dict[str, set] = {lvl: set() for lvl in domain.levels}
        self.services = {k: v for k, v in domain.services.items()}
        self.execution_time_s = 0.0
        self.retry = retry_budget or RetryBudget()     # executed steps: retries and time
        self.learner = learner              # learning.Learner: told of failed and refined steps
        self.workers = workers              # > 1, or a scheduler: black-box answers computed by a pool (parallel.py)
        self.scheduler = scheduler
        # membership remembered across sub-problems; interchangeable instances bound once
        self._grounder = Grounder(Symmetry(domain.notes.get("identity_roles", ())) if reduction else None)
        self._ops = {lvl: domain.operators_at(lvl) for lvl in domain.levels}
        self._formula = {lvl: all(op.kind == FORMULA for op in ops) for lvl, ops in self._ops.items()}
        # an executed run is validated on its deepest formula level; a failed execution makes
        # the world deviate from the plan, and that level's next step records where it resumed
        formula = [lvl for lvl in domain.levels if self._formula[lvl]]
        self._skeleton = formula[-1] if formula else domain.levels[-1]
        self._deviated = False
        # a failed refinement is repaired where every level below is formulas (discrete and
        # exact); below a black box it re-plans from the sub-problem's start, as measured
        self._repairs = [all(self._formula[lvl] for lvl in domain.levels[k + 1:])
                         for k in range(len(domain.levels))]
        self._networks: dict[tuple, list] = {}
        self._subproblems = itertools.count(1)     # services[SUBPROBLEM]: parallel.py
        self._limits = {}
        for lvl in domain.levels:
            own = (domain.notes.get("level_limits") or {}).get(lvl) or {}
            # a level's own bounds count work; its max_time_s is not applied (the answer must
            # not depend on the machine's load): only the caller's timeout is a clock
            self._limits[lvl] = Limits(
                max_expansions=min(limits.max_expansions, int(own.get("max_expansions", limits.max_expansions))),
                max_time_s=None,
                max_depth=min(limits.max_depth, int(own.get("max_depth", limits.max_depth))))
        self.timeout_s = limits.max_time_s     # the caller's wall-clock timeout for the whole plan
        self._deadline: float | None = None
        self.execution_cpu_s = 0.0

    # ------------------------------------------------------------------ public
    def plan(self, start: State | None = None) -> PlanResult:
        parallel = (self.workers > 1 or self.scheduler) and self.executor is None and self.learner is None
        with plans_collector(all(op.kind == FORMULA for op in self.domain.operators)):
            return self._plan_parallel(start) if parallel else self._plan(start)

    def _plan_parallel(self, start: State | None) -> PlanResult:
        """The plan with a pool of processes answering the black boxes' deferred queries
        (parallel.py); planned again from the start, with the answers known, where one was
        not as assumed (after ATTEMPTS such attempts, in this process alone)."""
        pool = open_pool(self.workers, self.scheduler)
        parts = deferrals(self.domain.initial if start is None else start, pool) if pool is not None else []
        if not parts:                   # nothing defers here: one process
            if pool is not None:
                pool.close()
            result = self._plan(start)
            result.extras["parallel"] = {"workers": self.workers, "scheduler": self.scheduler, "deferred": 0}
            return result
        c0, w0 = time.process_time(), time.perf_counter()
        planner, settled = self, False
        with Refinement(pool, parts) as par:
            for _ in range(ATTEMPTS):
                par.begin()
                try:
                    result = planner._plan(start)
                    settled = par.settle()
                except NotAsAssumed:     # an answer was not as assumed: again, with it known
                    settled = False
                if settled:
                    break
                par.discard()
                planner = HierarchicalPlanner(**self._options)
            else:
                result = planner._plan(start)       # alone
        # every attempt and the wait for the last answers are planning time
        result.planning_time_s = time.perf_counter() - w0
        result.planning_cpu_s = time.process_time() - c0
        result.extras["parallel"] = {"workers": self.workers, "scheduler": self.scheduler,
                                     **par.report, "planned_again_alone": not settled}
        return result

    def _plan(self, start: State | None) -> PlanResult:
        t0 = time.perf_counter()
        self._cpu0 = time.process_time()
        self._deadline = None if self.timeout_s is None else t0 + self.timeout_s
        start = self.domain.initial if start is None else start
        unreachable = self._unreachable_goal()
        if unreachable:
            return self._result("unreachable", unreachable, [], start, t0)
        observe = getattr(self.executor, "observe", None)
        if observe is not None:          # the world as sensed, before anything runs
            t_obs, c_obs = time.perf_counter(), time.process_time()
            start = observe(start)
            self.execution_time_s += time.perf_counter() - t_obs
            self.execution_cpu_s += time.process_time() - c_obs
        try:
            solved = self._solve(0, start, None, None)
        except RunBudgetSpent as exc:
            solved = _Solved(False, start, [], str(exc), exc.status)   # "limit", or "timeout"
        status = "success" if solved.ok else (solved.status or "no-plan")
        explain = getattr(self.executor, "why_unreachable", None)
        if status == "no-plan" and explain is not None:     # the world as sensed may say why: name it
            why = explain(solved.state)
            if why:
                status, solved.reason = "failed", f"the goal cannot be reached: {why} (the planner: {solved.reason})"
        if solved.ok and not self.domain.goal_holds(solved.state):
            status, solved.reason = "failed", "planner ended in a state where the overall goal does not hold"
        # success is judged in the world where the executor can: its own check of the goal
        judge = getattr(self.executor, "goal_holds", None)
        if status == "success" and judge is not None and judge() is False:
            status, solved.reason = "failed", ("the executor's own check of the world says the goal does not "
                                               "hold (the planner's belief does)")
        result = self._result(status, solved.reason, solved.nodes, solved.state, t0)
        if self.executor is not None:
            result.extras["retries"] = self.retry.report()
        return result

    # ------------------------------------------------------------------ recursion
    def _solve(self, k: int, state: State, goal: list[Concept] | None, parent: Step | None) -> _Solved:
        """Solve one problem on level k (paper, section 3.3): plan the level, refine each step
        of the plan on level k+1 (execute it at the bottom); a failed refinement is banned
        where it failed and the plan repaired or re-planned; until a plan is refined entirely,
        or a limit ends it. `goal` None is the domain's goal; `parent` the abstract step this
        problem refines (None for the overall goal and a closing sub-problem)."""
        p = self._problem(k, state, goal, parent)
        if p.bottom and not self._formula[p.level]:     # a black box's history is per sub-problem
            self.services[SUBPROBLEM] = next(self._subproblems)
        while True:
            if self.stats[p.level].backtracks > self.max_backtracks:
                return _Solved(False, p.state, p.nodes, f"more than {self.max_backtracks} backtracks on {p.level}",
                               "limit")
            res = self._plan_level(p)
            if not self._repair_kept(p, res):
                continue
            if not res.found:
                return self._no_plan(p, res)
            if self.progress:
                self.progress(f"{p.level}: plan of {len(res.steps)} steps")
            dismissed = len(p.nodes) + len(res.steps)     # a repair's bound: this plan's length
            failure = self._refine_plan(p, res)
            if failure is None:
                done = self._close(p)
                if done is None:
                    continue                    # executed, the goal not met: plan again
                if isinstance(done, _Solved):
                    return done
                failure = done
            self._on_failure(p, failure, dismissed)
            if p.replans > self.max_replans:
                return self._give_up(p, f"{p.level}: gave up after {p.replans} failed refinements; "
                                        f"last: {failure.step.label()}: {failure.why}", "no-plan", failure.detail)

    def _problem(self, k: int, state: State, goal: list[Concept] | None, parent: Step | None) -> _Problem:
        is_goal, h = self._goal_functions(goal)
        return _Problem(k, self.domain.levels[k], k == len(self.domain.levels) - 1, goal, parent,
                        is_goal, h, start=state, state=state)

    # ------------------------------------------------------------------ planning a level
    def _plan_level(self, p: _Problem) -> SearchResult:
        """A plan on level k from the problem's state to its goal (the abstract plan whose
        steps become sub-problems); the operator's last refinement replayed first where it
        may be (`reuse`), else searched. Counted in the level's statistics."""
        t_search = time.perf_counter()
        if self.learner is not None:        # where a learned rule prunes (explain shows it)
            self.learner.where = p.parent.label() if p.parent is not None else ""
        ops, algorithm = self._network(p.level, p.parent)
        situation = lambda st, _l=p.level: self._situation(_l, st)
        reusable = (self.reuse and p.parent is not None and ops is self._ops[p.level]
                    and self._formula[p.level] and algorithm != "ucs")
        res = self._experience.replay(p.level, p.parent, p.state, ops, p.is_goal, self.forbidden[p.level],
                                      situation, self.services) if reusable else None
        if res is not None:
            self.stats[p.level].reused += 1
        else:
            res = self._search_level(p, ops, algorithm, situation)
            if res.found and reusable:
                self._experience.remember(p.level, p.parent, res.steps)
        st = self.stats[p.level]
        st.searches += 1
        st.expansions += res.expansions
        st.generated += res.generated
        st.time_s += time.perf_counter() - t_search
        return res

    def _search_level(self, p: _Problem, ops: list, algorithm: str, situation: Callable[[State], int]) -> SearchResult:
        """The level's search, the failed refinements banned: within the refinement's frame,
        and without it where the frame leaves no plan (never a plan lost to it)."""
        goal = self.domain.goal if p.goal is None else p.goal
        reduction = Reduction.build(p.state, ops, goal) if self.reduction and ops is self._ops[p.level] else None
        allows = frame(p.parent, p.state) if self.frame and p.parent is not None and self._formula[p.level] \
            else None
        # several goal concepts met from one state (the overall goal, a closing sub-problem):
        # finish one goal's part of the steps at hand before the next
        focus = Focus.build(goal) if self.reduction and reduction is None and p.parent is None else None

        def run(**restrict: Any) -> SearchResult:
            return search(p.state, ops, p.is_goal, p.h, algorithm, self._replan_limits(p.level, p.failures),
                          self.forbidden[p.level], self.services, _twin_of(p.parent), situation=situation,
                          reduction=reduction, grounder=self._grounder, goal=goal, **restrict)
        res = run(allows=allows, focus=focus)
        if allows is not None and res.status == "exhausted":
            wide = run()
            wide.expansions += res.expansions
            wide.generated += res.generated
            res = wide
        return res

    def _repair_kept(self, p: _Problem, res: SearchResult) -> bool:
        """After a repair's search: False where it is none (no plan, or one longer than the
        dismissed plan) - the problem then starts again from its start, the bans kept."""
        if p.repair is None:
            return True
        if res.status != "timeout" and (not res.found or len(p.nodes) + len(res.steps) > p.repair):
            p.failures[-1].partial[:0] = [n.dismissed() for n in p.nodes]
            p.restart()
            return False
        p.repair = None
        return True

    # ------------------------------------------------------------------ refining its steps
    def _refine_plan(self, p: _Problem, res: SearchResult) -> _Failure | None:
        """Refine the level's plan step by step (paper, section 3.3): each step kept with its
        refinement, the state moved on; the first step that fails ends it."""
        predicted = p.state                     # the situation as this level's search saw it
        for sstep in res.steps:
            failure = self._refine_step(p, sstep, predicted)
            if failure is not None:
                return failure
            predicted = sstep.state
        return None

    def _refine_step(self, p: _Problem, sstep: SearchStep, predicted: State) -> _Failure | None:
        """One abstract step as a sub-problem on level k+1: its start the current state, its
        goal the step's outputs (paper, section 3.3); at the bottom level, its execution."""
        pre = p.state                           # the situation the step is tried in
        step = self._rebind(sstep.step, pre)
        if step is None:
            return _Failure(sstep.step, "inputs changed: the step no longer applies to the refined state", [],
                            pre, predicted)
        try:
            after, outcome = (sstep.state, sstep.outcome) if step is sstep.step \
                else step.operator.apply(step, pre, self.services)
        except OperatorFailure as exc:
            return _Failure(step, exc.reason, [], pre, predicted, exc.detail)
        node = PlanNode(p.level, step, step.label(), dict(step.binding), outcome.instances(),
                        step_goal(step, outcome), info=dict(outcome.info))
        if p.bottom:
            ok, p.state, why = self._execute(step, pre, after, outcome, node)
            if not ok:
                return _Failure(step, why, [], pre, predicted)
        else:
            sub = self._refine(p.k + 1, pre, node.goal, step)
            p.state = sub.state                 # on a failure unchanged, unless execution moved the world
            if not sub.ok and self.learner is not None and not self._formula[self.domain.levels[p.k + 1]] \
                    and sub.status not in ("limit", "timeout"):
                self.learner.failed(step, pre, sub.reason, sub.detail)    # a geometric lesson
            if not sub.ok:
                if self.executor is not None and sub.nodes:
                    # what ran cannot be undone: keep it in the plan, under the step it served
                    p.nodes.append(PlanNode(p.level, None, f"partly executed: {step.label()}",
                                            dict(step.binding), [], node.goal, sub.nodes))
                return _Failure(step, sub.reason, sub.nodes, pre, predicted, sub.detail)
            node.children = sub.nodes
        if self.learner is not None:
            self.learner.refined(step, pre, p.bottom)
        if self._deviated and p.level == self._skeleton:
            node.resumed_from, self._deviated = pre, False
        p.nodes.append(node)
        p.trail.append((pre, predicted))
        return None

    def _close(self, p: _Problem) -> _Solved | _Failure | None:
        """Every step refined: solved where the goal holds. Else, at the bottom, None (plan
        again); above it, the goal the detailed state still misses goes to level k+1 as a
        closing sub-problem, whose failure is the last step's failed refinement."""
        if p.is_goal(p.state):
            return self._succeed(p, p.state)
        if p.bottom:
            p.replans += 1              # executed, yet the goal is still not met: try again
            if p.replans > self.max_replans:
                return self._give_up(p, f"{p.level}: the goal still does not hold after "
                                        f"{p.replans} executed plans", "no-plan")
            return None
        sub = self._solve(p.k + 1, p.state, p.goal, None)
        closing = PlanNode(p.level, None, "close goal", {}, [], list(p.goal or []), sub.nodes)
        if sub.ok:
            p.nodes.append(closing)
            return self._succeed(p, sub.state)
        if self.executor is not None or not p.nodes or sub.status in ("limit", "timeout"):
            return self._give_up(p, f"{p.level}: cannot close the goal: {sub.reason}", sub.status, sub.detail,
                                 state=p.start if self.executor is None else sub.state)
        # the goal-closing step is a failed refinement like any other: the last step is
        # banned where it was taken and the plan repaired from there
        last = p.nodes.pop()
        pre, predicted = p.trail.pop()
        p.state = pre
        return _Failure(last.step, f"cannot close the goal after it: {sub.reason}", [last] + list(sub.nodes),
                        pre, predicted, sub.detail)

    # ------------------------------------------------------------------ backtracking
    def _on_failure(self, p: _Problem, failure: _Failure, dismissed: int) -> None:
        """A failed refinement (paper, section 3.3, backtracking): the step is banned where
        it failed, counted as a backtrack of level k and recorded; then the plan is repaired
        from there or re-planned from the problem's start (`_repairs`)."""
        level = p.level
        # never the same choice in the same situation: as refined, and as this level's
        # search predicted it (where an earlier refinement left more detail behind)
        self.forbidden[level].add((self._situation(level, failure.pre), failure.step.key()))
        self.forbidden[level].add((self._situation(level, failure.predicted), failure.step.key()))
        self.stats[level].backtracks += 1
        p.failures.append(FailedRefinement(failure.step.label(), level, failure.why, failure.partial,
                                           situation=self._situation(level, failure.predicted),
                                           detail=failure.detail))
        p.replans += 1
        if self.executor is None and self._repairs[p.k]:
            # nothing ran: keep the plan so far (and, with reuse, every refinement found)
            # and repair it from the state the step failed in, the step banned there; a
            # repair longer than the dismissed plan, or none, re-plans from the start
            p.failures[-1].partial = [n.dismissed() for n in failure.partial]
            p.repair = dismissed
            p.state = failure.pre
        elif self.executor is None:
            # below a black-box level (geometry): dismiss the whole abstract plan and
            # re-plan from the start of this sub-problem, the failed step banned where it
            # failed - which alternative the black box then sees decides what it finds
            p.failures[-1].partial = [n.dismissed() for n in p.nodes + list(failure.partial)]
            p.restart()

    # ------------------------------------------------------------------ outcomes
    def _succeed(self, p: _Problem, state: State) -> _Solved:
        self._attach_failures(p.nodes, p.failures)
        return _Solved(True, state, p.nodes)

    def _give_up(self, p: _Problem, reason: str, status: str, detail: dict | None = None,
                 state: State | None = None) -> _Solved:
        self._attach_failures(p.nodes, p.failures)
        return _Solved(False, p.state if state is None else state, p.nodes, reason, status, detail)

    def _no_plan(self, p: _Problem, res: SearchResult) -> _Solved:
        """The level's search found no plan: the problem fails, with the last failed refinement."""
        reason = f"{p.level}: {res.reason}"
        if p.failures:
            reason += f"; after failed refinements: {p.failures[-1].step}: {p.failures[-1].reason}"
        detail = res.detail if res.detail is not None or not p.failures else p.failures[-1].detail
        self._attach_failures(p.nodes, p.failures)      # (this empties p.failures)
        return _Solved(False, p.state, p.nodes, reason,
                       res.status if res.status in ("limit", "timeout") else "no-plan", detail)

    def _execute(self, step: Step, state: State, predicted: State, outcome: Outcome,
                 node: PlanNode) -> tuple[bool, State, str]:
        if self.executor is None:
            return True, predicted, ""
        self.retry.check_run()
        key = step.key()
        refused = self.retry.refusal(key, step.label())
        if refused:                     # not again in the same way: choose differently, or above
            return False, state, f"not retried: {refused}"
        self.retry.started(key, step.label())
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            observed = self.executor.execute(step, state, outcome)
        except OperatorFailure as exc:
            self.execution_cpu_s += time.process_time() - c0
            self.execution_time_s += time.perf_counter() - t0
            self.retry.finished(key, time.perf_counter() - t0, exc.reason)
            self._deviated = True
            return False, exc.observed if exc.observed is not None else state, f"execution failed: {exc.reason}"
        ran_s = time.perf_counter() - t0
        self.execution_cpu_s += time.process_time() - c0
        self.execution_time_s += ran_s
        node.executed = True
        if match_goal(observed, node.goal) is None:
            why = "execution: the observed outcome is outside the step's output concepts"
            self.retry.finished(key, ran_s, why)
            self._deviated = True
            return False, observed, why
        self.retry.finished(key, ran_s)          # a success (ends the step's row of failures)
        return True, observed, ""

    def _refine(self, k: int, state: State, goal: list[Concept], step: Step) -> _Solved:
        """The refinement of `step` on level k from `state`: the one found before where this
        very sub-problem (step, state and goal) was solved already, else searched. A re-plan
        after a failed refinement repeats the plan's earlier steps in the same states; without
        this, every failure above the bottom level searches all of them again (at 60 parts
        minutes per failure). Only while planning with reuse: an executed step changes the
        world, and --no-reuse searches every sub-problem, as the paper's experiment counts."""
        if not self.reuse or self.executor is not None:
            return self._solve(k, state, goal, step)
        key = (k, step.key(), hash(state))
        hit = self._refined.get(key)
        if hit is not None and hit[0] == state and hit[1] == goal:
            self.stats[self.domain.levels[k]].reused += 1
            return hit[2]
        sub = self._solve(k, state, goal, step)
        if sub.ok:
            self._refined[key] = (state, goal, sub)
        return sub

    # ------------------------------------------------------------------ helpers
    def _replan_limits(self, level: str, failures: list) -> Limits:
        """A re-plan after a failed refinement of an executed run is a repair from the observed
        state: bounded, so a step without an alternative does not become a search over the
        whole product (the failure goes up instead)."""
        lim = self._limits[level]
        left = None if self._deadline is None else max(self._deadline - time.perf_counter(), 0.0)
        if self.executor is None or not failures:
            return lim if left is None else Limits(lim.max_expansions, left, lim.max_depth)
        return Limits(max_expansions=min(lim.max_expansions, REPLAN_EXPANSIONS), max_time_s=left,
                      max_depth=lim.max_depth)

    def _situation(self, level: str, state: State) -> int:
        """The whole state, also what this level's operators never mention: a step that
        failed in one geometric world is not banned in another that merely looks the same
        to a discrete level (its refinement may succeed there)."""
        return hash(state)

    def _network(self, level: str, parent: Step | None) -> tuple[list, str]:
        """The operators that refine `parent` on `level` and how to search them. Where the
        level has a network for the parent's operator (operators named after it, and
        '<name>.<phase>'), only those, on the parent's identities, searched depth-first (its
        own operator first): another choice of a phase before the failure goes up."""
        if parent is None:
            return self._ops[level], self.algorithm
        name = parent.operator.name
        net = [op for op in self._ops[level] if op.name == name or op.name.startswith(name + ".")]
        if not any(op.name != name for op in net):
            return self._ops[level], self.algorithm
        ids = frozenset(i.id for i in parent.binding.values())
        key = (level, name, ids)
        ops = self._networks.get(key)
        if ops is None:
            ops = self._networks[key] = [_on_ids(op, ids) for op in net]
        return ops, "gbfs"

    def _goal_functions(self, goal: list[Concept] | None):
        if goal is None:
            return self.domain.goal_holds, self._heuristic(self.domain.goal, self.domain.goal_holds)

        def holds(s: State) -> bool:
            return match_goal(s, goal) is not None
        h = self._heuristic(goal, holds)
        if isinstance(h, GoalCount) and h.counts_exactly:
            # each goal concept names its one instance: the goal holds where none is unmet,
            # which the heuristic already counted for this state
            return (lambda s: h.unmet(s) == 0), h
        return holds, h

    def _rebind(self, step: Step, state: State) -> Step | None:
        """The same choice (operator, identities, params) on the current, refined state."""
        binding = {}
        for role in step.operator.inputs:
            inst = state.get(step.binding[role.name].id)
            if inst is None or not role.concept.contains(inst):
                return None
            binding[role.name] = inst
        if all(binding[r] is step.binding[r] for r in binding):
            return step
        op = step.operator
        if op.precondition is not None and not op.precondition(binding, state):
            return None
        return Step(op, binding, dict(step.params))

    def _attach_failures(self, nodes: list[PlanNode], failures: list[FailedRefinement]) -> None:
        if not failures:
            return
        if nodes:
            nodes[-1].failed.extend(failures)
        else:
            nodes.append(PlanNode(failures[0].level, None, "failed refinements", failed=list(failures)))
        failures.clear()

    def _unreachable_goal(self) -> str:
        """Name a goal concept that no operator of any level can produce and the start lacks."""
        # indexed by base: a base some operator produces needs no look at the start at all,
        # so the check costs the goal's size, not goal x start ((N+1)(N+4) tests at N parts)
        produced = {r.concept.base for op in self.domain.operators for r in op.outputs}
        initial = self.domain.initial
        for concept in self.domain.goal:
            if concept.base in produced:
                continue
            ids = getattr(concept, "ids", None)
            pool = [initial.get(i) for i in sorted(ids)] if ids else initial.of_base(concept.base)
            if not any(i is not None and i.base == concept.base and concept.contains(i) for i in pool):
                return (f"unreachable goal: no operator produces instances of {concept.base!r} "
                        f"for goal concept {concept.describe()}")
        return ""

    def _result(self, status: str, reason: str, nodes: list[PlanNode], state: State, t0: float) -> PlanResult:
        bottom = self.domain.levels[-1]
        flat: list[Step] = []
        for lvl in self.domain.levels:
            self.stats[lvl].steps = 0
        # the tree in order, without a recursive closure: one that names itself and the
        # planner is a cycle, and kept the planner with its caches alive until the collector ran
        stack = [iter(nodes)]
        while stack:
            n = next(stack[-1], None)
            if n is None:
                stack.pop()
                continue
            if n.step is not None:
                self.stats[n.level].steps += 1
                if n.level == bottom:
                    flat.append(n.step)
            stack.append(iter(n.children))
        total = time.perf_counter() - t0
        cpu = time.process_time() - getattr(self, "_cpu0", time.process_time())
        return PlanResult(status, reason, nodes, flat, bottom, self.stats,
                          total - self.execution_time_s, self.execution_time_s, state,
                          self.domain.name, bool(self.domain.notes.get("optimized")),
                          planning_cpu_s=max(cpu - self.execution_cpu_s, 0.0))


@contextmanager
def plans_collector(formulas_only: bool = False):
    """Python's cyclic collector with its oldest generation collected rarely while planning;
    with `formulas_only` (no black box on any level), not at all while planning.

    A plan keeps its states, instances and steps alive until it is done: long-lived and
    acyclic, yet every full collection walks all of them, and the default threshold runs one
    whenever the old generation has grown by a quarter - at 1000 parts that was about a fifth
    of the planning CPU, growing faster than the plan (1000 parts: 1.7-2.2 s, 1.3-1.7 s with
    threshold2 1000; 100 parts unchanged). The young generations, where cyclic garbage
    (tracebacks, generators) is found, are collected as before; the caller's thresholds come
    back afterwards. A domain of formulas only makes almost no cyclic garbage (no black box
    raises, no trajectories): there even the young collections are skipped until the plan is
    done (1000 parts, L0-L1: 32k cyclic objects left for the next collection, the same peak
    memory, a sixth less planning CPU), then the collector runs as the caller had it. Black
    boxes (geometry, simulation) do make cyclic garbage: with one, the collector runs while
    planning even where the caller had turned it off (`setplan plan` does, for what follows)."""
    t0, t1, t2 = gc.get_threshold()
    was_enabled = gc.isenabled()
    gc.set_threshold(t0, t1, max(t2, 1000))
    if formulas_only:
        gc.disable()
    else:
        gc.enable()
    try:
        yield
    finally:
        gc.set_threshold(t0, t1, t2)
        if was_enabled:
            gc.enable()
        else:
            gc.disable()


def _on_ids(op, ids: frozenset):
    """`op` restricted to bindings that include every identity in `ids` (its declared
    fields, e.g. what a wrapper wraps and how its bindings read, stay with it)."""
    from dataclasses import replace
    base = op.precondition

    def precondition(binding, state, _base=base, _ids=ids):
        return _ids <= {i.id for i in binding.values()} and (_base is None or _base(binding, state))
    return replace(op, precondition=precondition)


def _twin_of(parent: Step | None):
    """Prefer a detailed step with the abstract step's name on the same identities."""
    if parent is None:
        return None
    name = parent.operator.name
    ids = {i.id for i in parent.binding.values()}

    def preferred(step: Step) -> bool:
        return step.operator.name == name and ids <= {i.id for i in step.binding.values()}
    preferred.operator_name = name        # type: ignore[attr-defined]  # only its steps: the search asks
    return preferred


def plan(domain: Domain, algorithm: str = "astar", heuristic: str | Callable = "goal-count",
         limits: Limits = Limits(), executor: Executor | None = None, **options: Any) -> PlanResult:
    """Plan (and, with an executor, run) `domain` from its initial state to its goal."""
    return HierarchicalPlanner(domain, algorithm, heuristic, limits, executor, **options).plan()
