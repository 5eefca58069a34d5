"""The executor contract: execution is the last refinement (paper, section 3.3).

An executor runs one bottom-level step in the world and returns the observed state. When
the observation does not meet the step's output concepts, the planner treats it as a
failed refinement; what ran cannot be undone, so re-planning starts from the observed state.
Every registered executor is a subclass of `Executor`, so that `--execute NAME` can run any of
them and the planner calls its methods without asking which ones it has.
"""
from __future__ import annotations

from typing import Any

from ..operators import Outcome, Step
from ..state import State


class Executor:
    """Base class of executors (a simulation, real hardware, a dry run). Override `execute`;
    the other methods have defaults for an executor that senses nothing beyond its steps."""

    def start(self) -> None:
        """Called once before planning (connect to the cell, start a recording)."""

    def observe(self, state: State) -> State:
        """The world as sensed before planning starts (object poses from cameras); default:
        the model's initial state as it is."""
        return state

    def execute(self, step: Step, state: State, predicted: Outcome) -> State:
        """Run `step` from `state`; return the observed state (raise OperatorFailure with
        `observed` set when the step could not even be carried out)."""
        raise NotImplementedError(f"{type(self).__name__} does not implement execute()")

    def goal_holds(self) -> bool | None:
        """The goal judged in the world after the last step; None: this executor cannot judge
        it, and the planner's belief stands."""
        return None

    def why_unreachable(self, state: State) -> str:
        """Why the world, as sensed, cannot reach the goal ('' where it shows no reason):
        asked when re-planning from an observed state found no plan; a reason makes the run
        `failed` with it, instead of a bare no-plan."""
        return ""

    def finish(self) -> dict[str, Any]:
        """End the run (write recordings, free the world); the report that lands in the plan
        file's `extras.execution`."""
        return {}
