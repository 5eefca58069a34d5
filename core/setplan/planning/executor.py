"""The executor interface: execution is the last refinement (paper, section 3.3).

An executor runs one bottom-level step in the world and returns the observed state. When
the observation does not meet the step's output concepts, the planner treats it as a
failed refinement; what ran cannot be undone, so re-planning starts from the observed state.
"""
from __future__ import annotations

from typing import Protocol

from ..operators import Outcome, Step
from ..state import State


class Executor(Protocol):
    def execute(self, step: Step, state: State, predicted: Outcome) -> State:
        """Run `step` from `state`; return the observed state (raise OperatorFailure with
        `observed` set when the step could not even be carried out)."""
        ...

    # Optional: `observe(state) -> State` senses the world before planning starts (object
    # poses from cameras); the planner calls it when present.
