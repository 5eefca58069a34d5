"""The goal judged in the cell, on the simulator's own state (never the planner's belief).

The planner's success follows this verdict (`SimExecutor.goal_holds`), so an executed run
succeeds only where the simulated parts really are assembled.
"""
from __future__ import annotations

from collections.abc import Callable


def check_goal(cell, goal: Callable | None) -> dict:
    """Every seat, what each part is on, and the cell's own check (`goal(cell)`, its SimSetup's)."""
    out = {"seated": {f"{k[0]}@{k[1]}": cell.seated(*k) for k in cell.seats},
           "parts_on": {p: cell.part_on(p) for p in cell.part_names}}
    if goal is not None:
        out.update(goal(cell))
    return out


def goal_in_sim(cell, check: dict) -> bool:
    """The cell's verdict ("holds" in its goal check), else: every seat made and every part
    inserted."""
    if "holds" in check:
        return bool(check["holds"])
    return all(check["seated"].values()) and len(cell.inserted) == len(cell.part_names)
