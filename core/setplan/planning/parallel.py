"""Parallel refinement: the coming steps of a plan refined in worker processes (issue 25).

The bottom level's sub-problems form a chain: each L1 step's sub-problem starts in the state
its predecessor's refinement ends in, so they cannot simply be refined side by side. So K
worker processes, forked where the planner starts on a level's plan, each walk the whole
chain from the actual start: worker c refines the steps c, c+K, c+2K, ... for real, recording
every black-box answer, and only predicts the others (it solves them with the black box in a
cheap predicting mode, which a black box offers where the end of a sub-problem hardly depends
on its expensive part: the geometric engine assumes planned motions instead of planning
them), to know where its next step starts. The planner takes the steps in order; for each it
takes the responsible worker's answers only where the worker refined it from the planner's
actual start (the same state, the black box's bookkeeping aside), and otherwise, or where
the worker died, refines the step itself and forks the workers again from there. A
refinement whose start turns out different is redone; nothing the planner computed is lost,
and the plan is the plan of one process, answer for answer.

That needs every sub-problem's answer to be a function of its start, goal and the run's seed,
not of what a process solved before: the planner names the sub-problem each black-box step
serves (`services[SUBPROBLEM]`, a serial that changes where a bottom-level sub-problem
starts) and a black box drops its history there.

A black box takes part through a value in the state (an instance's role) that offers
`speculation()` (an object with the context managers `predicting()`, `recording()` (yields
the table), `primed(table)`, and `absorb(table)`: a table's reusable answers kept) and
`speculation_key()` (its part of the state without bookkeeping that differs between
processes). Nothing here knows what the black box is.
"""
from __future__ import annotations

import gc
import os
import signal
from collections.abc import Callable
from contextlib import ExitStack, contextmanager
from typing import Any

SUBPROBLEM = "setplan.subproblem"     # services key: the serial of the sub-problem being solved
after_table: Callable[[int], None] | None = None    # tests: called in a worker after each answer sent
COUNTS = ("workers_started", "taken", "refined_here", "lost", "restarts")
AHEAD = 2                             # steps per worker a worker may run ahead of the planner


def settled(state) -> frozenset:
    """The state without black-box bookkeeping: a worker's start and the actual one compare so."""
    def value(v: Any) -> Any:
        key = getattr(v, "speculation_key", None)
        return key() if key is not None else v
    return frozenset((i.base, i.id, tuple((k, value(v)) for k, v in i.role_items())) for i in state)


def speculations(state) -> list:
    """The speculation modes offered by the black boxes whose values are in `state`."""
    out = []
    for inst in state:
        for _, v in inst.role_items():
            make = getattr(v, "speculation", None)
            if make is not None:
                out.append(make())
    return out


@contextmanager
def _all(specs: list, mode: str, tables: list | None = None):
    """Every black box in `mode`; `tables`: one argument each (primed)."""
    with ExitStack() as stack:
        args = [() if tables is None else (t,) for t in (tables or [None] * len(specs))]
        yield [stack.enter_context(getattr(s, mode)(*a)) for s, a in zip(specs, args)]


class Lookahead:
    """The steps of one level's plan, refined ahead in forked workers (see the module)."""

    def __init__(self, planner, k: int, steps: list, specs: list, workers: int) -> None:
        self.planner, self.k, self.steps, self.specs, self.workers = planner, k, steps, specs, workers
        self.children: list[tuple[Any, Any]] = []      # (process, connection), worker c at index c
        self.base = -1                  # the step the workers started from
        self.answers: dict[int, tuple] = {}             # step -> (start key, tables or None)
        self.ended: dict[int, int] = {}                 # worker -> the step where it stopped
        self.counts = planner.__dict__.setdefault("lookahead_counts", dict.fromkeys(COUNTS, 0))

    @classmethod
    def open(cls, planner, p, steps: list) -> Lookahead | None:
        """A lookahead for problem `p`'s plan where its steps' sub-problems are the bottom
        level's and a black box there offers speculation; None otherwise."""
        workers = getattr(planner, "workers", 1)
        k = p.k + 1
        if workers < 2 or k != len(planner.domain.levels) - 1 or planner._formula[planner.domain.levels[k]] \
                or planner.executor is not None or planner.learner is not None or len(steps) < 2:
            return None
        import multiprocessing as mp
        if "fork" not in mp.get_all_start_methods():
            return None                 # the workers are forked: elsewhere one process plans alone
        specs = speculations(p.state)
        return cls(planner, k, steps, specs, workers) if specs else None

    # ------------------------------------------------------------------ the planner's side
    @contextmanager
    def step(self, i: int, actual):
        """Around the planner's refinement of step `i` from `actual`: the responsible
        worker's answers primed where it refined the step from `actual`."""
        table = self._take(i, actual)
        self.counts["taken" if table is not None else "refined_here"] += 1
        with _all(self.specs, "primed", table or [None] * len(self.specs)):
            yield

    def close(self) -> None:
        self._abandon()

    def _take(self, i: int, actual) -> list | None:
        if not self.children:
            if len(self.steps) - i < 2:
                return None             # the last step: nothing to overlap it with
            self._start(i, actual)
        c = (i - self.base) % self.workers
        self.progress.value = i
        while i not in self.answers and self.ended.get(c, len(self.steps)) > i:
            self._receive(c)
        key, table = self.answers.pop(i, (None, None))
        if key == hash(settled(actual)):
            return table
        # not refined from where the planner is: its own, and the workers start again after it
        self.counts["restarts"] += 1
        self._abandon()
        return None

    # ------------------------------------------------------------------ workers
    def _start(self, i: int, start) -> None:
        import multiprocessing as mp
        ctx = mp.get_context("fork")
        self.base, self.answers, self.ended = i, {}, {}
        self.progress = ctx.Value("i", i, lock=False)      # the step the planner takes next
        gc.freeze()             # the workers' collections do not walk (and copy) the planner's objects
        try:
            for c in range(self.workers):
                recv, send = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_work, args=(self, i, start, c, send), daemon=True)
                proc.start()
                send.close()
                self.children.append((proc, recv))
                self.counts["workers_started"] += 1
        finally:
            gc.unfreeze()

    def _receive(self, c: int) -> None:
        """One message of worker c: a step's answers, or where it stopped; its end (EOF,
        a dead worker) is where it stopped."""
        proc, conn = self.children[c]
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            self.ended.setdefault(c, -1)
            proc.join(5)
            self.counts["lost"] += proc.exitcode not in (0, None)
            return
        if msg[0] == "end":
            self.ended[c] = msg[1]
            for name, v in msg[2].items():
                self.counts[name] = self.counts.get(name, 0.0) + v
            return
        j, key, tables = msg
        if tables is not None:
            for spec, t in zip(self.specs, tables):
                spec.absorb(t)
        self.answers[j] = (key, tables)

    def _abandon(self) -> None:
        for proc, conn in self.children:
            if proc.is_alive():
                os.kill(proc.pid, signal.SIGKILL)
            proc.join(5)
            conn.close()
        self.children = []

    # ------------------------------------------------------------------ a worker's chain
    def _refined(self, start, step, goal):
        """The planner's own refinement of this sub-problem, where it has one (reuse)."""
        if not self.planner.reuse:
            return None
        hit = self.planner._refined.get((self.k, step.key(), hash(start)))
        return hit[2] if hit is not None and hit[0] == start and hit[1] == goal else None

    def _problem(self, j: int, start) -> tuple | None:
        """(step, goal) of step j's sub-problem from `start`, as the planner makes it."""
        from ..goals import step_goal
        from ..operators import OperatorFailure
        sstep = self.steps[j]
        step = self.planner._rebind(sstep.step, start)
        if step is None:
            return None
        try:
            outcome = sstep.outcome if step is sstep.step else step.operator.apply(step, start,
                                                                                   self.planner.services)[1]
        except OperatorFailure:
            return None
        return step, step_goal(step, outcome)


def _work(look: Lookahead, i: int, state, c: int, conn) -> None:
    """Worker c: walk the plan's steps from step i's actual start; refine its own steps (i+c,
    i+c+K, ...) recording the black boxes' answers, sent as each is complete, and predict
    the others; stop where a step cannot be made or fails."""
    gc.disable()                # short-lived: its garbage goes with it
    planner = look.planner
    planner.progress = None
    import time
    cpu = {"cpu_refining": 0.0, "cpu_predicting": 0.0}
    j = i
    while j < len(look.steps):
        while j - look.progress.value > AHEAD * look.workers:
            time.sleep(0.005)           # far enough ahead: a failure of the planner's step would waste it
        problem = look._problem(j, state)
        if problem is None:
            break
        step, goal = problem
        mine = (j - i) % look.workers == c
        sub = look._refined(state, step, goal)
        if sub is not None:             # the planner has it already
            if mine:
                conn.send((j, hash(settled(state)), None))
        elif mine:
            c0 = time.process_time()
            with _all(look.specs, "recording") as tables:
                sub = planner._solve(look.k, state, goal, step)
            cpu["cpu_refining"] += time.process_time() - c0
            conn.send((j, hash(settled(state)), tables))
            if after_table is not None:
                after_table(j)
        else:
            c0 = time.process_time()
            with _all(look.specs, "predicting"):
                sub = planner._solve(look.k, state, goal, step)
            cpu["cpu_predicting"] += time.process_time() - c0
        if not sub.ok:
            break
        state, j = sub.state, j + 1
    conn.send(("end", j + 1, cpu))
    conn.close()
