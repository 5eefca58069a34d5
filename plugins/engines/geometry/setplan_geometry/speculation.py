"""The geometric level's part in speculative refinement (core: setplan.planning.parallel).

The planner refines a later step's sub-problem in a worker from the start state its
predecessors are predicted to leave, and takes the worker's answer only where the start
turns out the same. For that the engine offers three modes, one at a time:
- predicting: a skill's motions that would need a sampling planner (RRTConnect) are assumed
  to succeed as straight lines, unplanned and uncached; everything else (IK, straight and
  tcp lines, collisions) is computed as usual. The end state of a skill does not depend on the
  motion that reaches it, so this predicts where a sub-problem ends at a fraction of its cost
  (not where a via point of a planned motion lies: a step through one is mispredicted).
- recording: every skill run is kept with what it taught the engine (a worker's answer).
- primed: a skill run found in the table is taken from it instead of computed (the planner
  taking a worker's answer); one that is not is computed as usual.
A skill run is a function of its state, skill, binding and choice and of the sub-problem's
history before it (recent IK solutions, via points), which the table carries along: what the
planner takes from a table is what it would have computed.
"""
from __future__ import annotations

from contextlib import contextmanager


class Speculation:
    """The speculation modes of one engine (GeoHandle.speculation)."""

    def __init__(self, engine) -> None:
        self.engine = engine

    @contextmanager
    def predicting(self):
        eng = self.engine
        for arm in eng.mounts:      # every IK solver built here once, not in each worker (seconds each)
            eng.ik[arm]
        before = eng.optimistic
        eng.optimistic = True
        try:
            yield
        finally:
            eng.optimistic = before

    @contextmanager
    def recording(self):
        """Yields the table the skill runs made meanwhile are recorded in ("runs"), with the
        IK and motion answers computed meanwhile ("cache": each a function of its key)."""
        eng = self.engine
        before, runs = eng.recorded, {}
        known = {kind: set(entries) for kind, entries in eng.cache.store.items()}
        table = {"runs": runs, "cache": {}}
        eng.recorded = runs
        try:
            yield table
        finally:
            eng.recorded = before
            table["cache"] = {kind: {k: v for k, v in entries.items() if k not in known[kind]}
                              for kind, entries in eng.cache.store.items()}

    def absorb(self, table: dict | None) -> None:
        """A worker's IK and motion answers into this engine's cache (whatever became of its
        sub-problem: every entry holds for its key), so that no later query computes them again."""
        for kind, entries in (table or {}).get("cache", {}).items():
            store = self.engine.cache.store[kind]
            for k, v in entries.items():
                store.setdefault(k, v)

    @contextmanager
    def primed(self, table: dict | None):
        eng = self.engine
        before = eng.primed
        eng.primed = (table or {}).get("runs") or None
        try:
            yield
        finally:
            eng.primed = before
