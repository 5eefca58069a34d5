"""Retry budgets of executed steps (DESIGN.md, section 9), counted in attempts, not seconds.

What ran cannot be undone, so after a failed execution the planner re-plans from the observed
state, and the same step may come up again. It may run again only while its budgets last:
at most `per_step` retries of one step in a row, never a third try of a step that already
failed the same way twice, and `per_run` failed executions per run. A step is the operator on
the same identities, whatever its geometric choice (a pose, a grasp, a trajectory): a body
that is gone fails every reach for it, however the reach is drawn. A success ends the step's
row of failures (the step may come up again later in the plan, in a new situation).

Budgets count work, so a run on a busy machine gets as far as one on an idle machine. A
wall-clock `timeout_s` exists only as the user's choice; when it is spent the run ends with
status "timeout" (a spent budget of failures ends it with "limit"). A refused step is a
failed refinement like any other (the level then chooses differently, or hands the failure
up); a spent run budget ends the run, and so does an executor's GoalUnreachable (status
"failed": what it observed cannot reach the goal).
"""
from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?")


def failure_way(reason: str) -> str:
    """How a step failed, without the measured figures (12.3 mm and 4.1 mm fail the same way)."""
    return _NUMBER.sub("#", reason).strip()


def same_step(key: tuple) -> tuple:
    """What a `Step.key()` (operator, bound identities, parameters) is an attempt at: the
    operator on the same identities, without the parameters (the level's choice of pose,
    grasp or trajectory)."""
    return tuple(key[:2]) if isinstance(key, tuple) and len(key) == 3 else key


def most_retries(attempts: Iterable[tuple[Any, bool]]) -> int:
    """The most times one step ran again after failing, before it succeeded, over a run's
    attempts in order ((step, succeeded) pairs): what `max_step_retries` reports."""
    failed: set = set()
    row: Counter = Counter()
    worst = 0
    for step, ok in attempts:
        if step in failed:
            row[step] += 1
            worst = max(worst, row[step])
        if ok:
            failed.discard(step)
            row.pop(step, None)
        else:
            failed.add(step)
    return worst


class RunBudgetSpent(Exception):
    """The run may not execute anything more; `status` is the run's status ("limit" for a
    spent budget of failures, "timeout" for the user's wall-clock timeout)."""

    def __init__(self, message: str, status: str = "limit") -> None:
        super().__init__(message)
        self.status = status


class GoalUnreachable(RunBudgetSpent):
    """The executor observed a world from which the goal cannot be reached (an object gone, out
    of every mechanism's reach): the run ends at once with status "failed" and the executor's reason,
    which names the object and why, instead of spending its retries on it."""

    def __init__(self, message: str) -> None:
        super().__init__(message, status="failed")


@dataclass
class RetryBudget:
    """Budgets of one run; `report()` is what the plan result carries under extras["retries"].

    per_step: retries of one step in a row (after its first failure, before a success).
    per_run: failed executions per run.
    timeout_s: the user's wall-clock limit on the run's execution time (None: none)."""

    per_step: int = 3
    per_run: int = 12
    timeout_s: float | None = None
    failed_total: int = 0
    failures: Counter = field(default_factory=Counter)     # step -> failures in its current row
    ways: Counter = field(default_factory=Counter)         # (step, way) -> failures in its current row
    retries: Counter = field(default_factory=Counter)      # step -> retries in its current row
    worst: Counter = field(default_factory=Counter)        # step -> most retries in one row
    labels: dict = field(default_factory=dict)
    refused: list = field(default_factory=list)
    run_s: float = 0.0

    def check_run(self) -> None:
        """Raise RunBudgetSpent when the run may not execute anything more."""
        if self.failed_total >= self.per_run:
            raise RunBudgetSpent(f"the run's retry budget is spent ({self.failed_total} failed executions, "
                                 f"budget {self.per_run})")
        if self.timeout_s is not None and self.run_s >= self.timeout_s:
            raise RunBudgetSpent(f"the run's execution timeout is reached ({self.run_s:.0f} s, "
                                 f"timeout {self.timeout_s:g} s)", status="timeout")

    def refusal(self, key: tuple, label: str) -> str:
        """Why the step `key` must not run again ('' when it may)."""
        key = same_step(key)
        if not self.failures[key]:
            return ""
        twice = [w for (k, w), n in self.ways.items() if k == key and n >= 2]
        if twice:
            why = f"{self._label(key, label)} failed the same way twice ({twice[0]})"
        elif self.retries[key] >= self.per_step:
            why = f"{self._label(key, label)} was retried {self.retries[key]} times (budget {self.per_step})"
        else:
            return ""
        self.refused.append(why)
        return why

    def started(self, key: tuple, label: str) -> None:
        key = same_step(key)
        self.labels.setdefault(key, without_params(label))
        if self.failures[key]:
            self.retries[key] += 1
            self.worst[key] = max(self.worst[key], self.retries[key])

    def finished(self, key: tuple, seconds: float, failure: str | None = None) -> None:
        key = same_step(key)
        self.run_s += seconds
        if failure is None:                 # it worked: its row of failures ends
            self.failures.pop(key, None)
            self.retries.pop(key, None)
            for k in [k for k in self.ways if k[0] == key]:
                del self.ways[k]
            return
        self.failed_total += 1
        self.failures[key] += 1
        self.ways[(key, failure_way(failure))] += 1

    def _label(self, key: tuple, label: str) -> str:
        return self.labels.get(key) or without_params(label)

    @property
    def max_step_retries(self) -> int:
        return max(self.worst.values(), default=0)

    def report(self) -> dict:
        worst = max(self.worst, key=self.worst.get, default=None)
        return {"max_step_retries": self.max_step_retries,
                "most_retried_step": self.labels.get(worst, "") if worst is not None and self.worst[worst] else "",
                "failed_executions": self.failed_total,
                "refused": list(self.refused),
                "budgets": {"retries_per_step": self.per_step, "failed_executions_per_run": self.per_run,
                            "timeout_s": self.timeout_s},
                "execution_time_s": round(self.run_s, 3)}


def without_params(label: str) -> str:
    """`op(a=x; p=1)` -> `op(a=x)`: a step's label (`Step.label()`) without its parameters, the
    step it is an attempt at (what an executor's own report counts retries of)."""
    head, sep, _ = label.partition("; ")
    return head + ")" if sep else label
