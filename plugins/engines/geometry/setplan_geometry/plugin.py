"""Entry point of the geometry engine: the geometric level L2 its twins refine, and its base.

The discrete levels L0 and L1 are the cells' (the dual-arm cell registers them: its
composition and rules are what they plan on, and they must exist where this engine is not
installed); this engine adds only L2, the level its geometric twins live on, so a level
exists exactly where the code that refines it is installed. The simulation engine adds L3.
A level, a base and an exporter of its world are an engine's to register (its hook is the
engine role's).
"""
from __future__ import annotations

import setplan

from .twin import GEOMETRY, LEVEL, describe

# an L1 skill refines into its network of geometric steps (network.py: a reach for a choice
# of grasp, pose or view, then the contact phases); a short search over the choices bounds
# how long the planner looks before it backtracks on L1
ORDER = 2
DESCRIPTION = "geometry: joint configurations, grasps, collision-free motions"
LIMITS = {"max_expansions": 40, "max_depth": 6, "max_time_s": 120.0}


@setplan.hookimpl
def setplan_engine_register(register) -> None:
    register.level(LEVEL, ORDER, DESCRIPTION, **LIMITS)
    register.base(GEOMETRY, "a cell's geometric world state (joint configurations, poses)")
    register.exporter("scene", scene_of)


def scene_of(domain) -> dict | None:
    """The 3D scene a plan ran in (arms with their URDFs, objects, what is held), for
    `setplan view`: the initial geometric world of any cell, or None without one (L0-L1)."""
    world = domain.initial.get("world")
    if world is None or world.base != GEOMETRY:
        return None
    return describe(world)
