"""Parallel refinement: the planner's sub-problems as units of work (issue 25).

A black box below the planner (a geometric engine) keeps a history while it answers (recent
IK solutions, via points of earlier motions). Where that history crosses sub-problems, what
a sub-problem finds depends on which sub-problems the process solved before it, and a
worker's answer differs from the planner's. The planner therefore names the sub-problem each
black-box step serves: `services[SUBPROBLEM]` holds a serial that changes whenever a
bottom-level sub-problem starts, and a black box drops its history when it sees a new one.
"""
from __future__ import annotations

SUBPROBLEM = "setplan.subproblem"     # services key: the serial of the sub-problem being solved
