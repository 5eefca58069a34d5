"""Retry and time budgets for executed steps (DESIGN.md, section 9).

What ran cannot be undone, so after a failed execution the planner re-plans from the observed
state, and the same step may come up again. It may run again only while its budgets last: at
most `per_step` retries of one step (operator and identities), never a third try of a step
that already failed the same way twice, a time budget per step and per run, and a budget of
failed executions per run. A refused step is a failed refinement like any other (the level
then chooses differently, or hands the failure up); a spent run budget ends the run.
"""
from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field

_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?")


def failure_way(reason: str) -> str:
    """How a step failed, without the measured figures (12.3 mm and 4.1 mm fail the same way)."""
    return _NUMBER.sub("#", reason).strip()


class RunBudgetSpent(Exception):
    """The run's budget of failed executions or of execution time is spent."""


@dataclass
class RetryBudget:
    """Budgets of one run; `report()` is what the plan result carries under extras["retries"]."""

    per_step: int = 3
    per_run: int = 12
    step_time_s: float = 600.0
    run_time_s: float = 3600.0
    failures: Counter = field(default_factory=Counter)     # step key -> failed executions
    ways: Counter = field(default_factory=Counter)         # (step key, way) -> failed executions
    retries: Counter = field(default_factory=Counter)      # step key -> executions after a failure
    time_s: Counter = field(default_factory=Counter)       # step key -> execution time [s]
    labels: dict = field(default_factory=dict)
    refused: list = field(default_factory=list)
    run_s: float = 0.0

    def check_run(self) -> None:
        """Raise RunBudgetSpent when the run may not execute anything more."""
        failed = sum(self.failures.values())
        if failed >= self.per_run:
            raise RunBudgetSpent(f"the run's retry budget is spent ({failed} failed executions, "
                                 f"budget {self.per_run})")
        if self.run_s >= self.run_time_s:
            raise RunBudgetSpent(f"the run's execution time budget is spent ({self.run_s:.0f} s, "
                                 f"budget {self.run_time_s:.0f} s)")

    def refusal(self, key: tuple, label: str) -> str:
        """Why the step `key` must not run again ('' when it may)."""
        if not self.failures[key]:
            return ""
        twice = [w for (k, w), n in self.ways.items() if k == key and n >= 2]
        if twice:
            why = f"{label} failed the same way twice ({twice[0]})"
        elif self.retries[key] >= self.per_step:
            why = f"{label} was retried {self.retries[key]} times (budget {self.per_step})"
        elif self.time_s[key] >= self.step_time_s:
            why = f"{label} ran {self.time_s[key]:.0f} s (step time budget {self.step_time_s:.0f} s)"
        else:
            return ""
        self.refused.append(why)
        return why

    def started(self, key: tuple, label: str) -> None:
        self.labels[key] = label
        if self.failures[key]:
            self.retries[key] += 1

    def finished(self, key: tuple, seconds: float, failure: str | None = None) -> None:
        self.time_s[key] += seconds
        self.run_s += seconds
        if failure is not None:
            self.failures[key] += 1
            self.ways[(key, failure_way(failure))] += 1

    @property
    def max_step_retries(self) -> int:
        return max(self.retries.values(), default=0)

    def report(self) -> dict:
        worst = max(self.retries, key=self.retries.get, default=None)
        return {"max_step_retries": self.max_step_retries,
                "most_retried_step": self.labels.get(worst, "") if worst is not None and self.retries[worst] else "",
                "failed_executions": sum(self.failures.values()),
                "refused": list(self.refused),
                "budgets": {"retries_per_step": self.per_step, "failed_executions_per_run": self.per_run,
                            "step_time_s": self.step_time_s, "run_time_s": self.run_time_s},
                "execution_time_s": round(self.run_s, 3)}
