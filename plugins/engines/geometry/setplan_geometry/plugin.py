"""Entry point of the geometry engine: the level ladder its twins refine, and its base.

The kernel refuses a level registered by two plugins, so the levels every cell plans on are
registered here, once, and not by each cell: L0 (product-centric, the designer's steps), L1
(robot-centric skills of suppliers and cells) and L2 (this engine's geometric twins). The
simulation engine adds L3.
"""
from __future__ import annotations

import setplan

from .twin import GEOMETRY, describe

LEVELS = (("L0", "product-centric steps (designer)", {}),
          ("L1", "robot-centric skills: who holds what, grasps, localization", {}),
          # an L1 skill refines into its network of geometric steps (network.py: a reach for a
          # choice of grasp, pose or view, then the contact phases); a short search over the
          # choices bounds how long the planner looks before it backtracks on L1
          ("L2", "geometry: joint configurations, grasps, collision-free motions",
           {"max_expansions": 40, "max_depth": 6, "max_time_s": 120.0}))


@setplan.hookimpl
def setplan_integrator_register(register) -> None:
    for order, (name, text, limits) in enumerate(LEVELS):
        register.level(name, order, text, **limits)
    register.base(GEOMETRY, "a cell's geometric world state (joint configurations, poses)")
    register.exporter("scene", scene_of)


def scene_of(domain) -> dict | None:
    """The 3D scene a plan ran in (arms with their URDFs, objects, what is held), for
    `setplan view`: the initial geometric world of any cell, or None without one (L0-L1)."""
    world = domain.initial.get("world")
    if world is None or world.base != GEOMETRY:
        return None
    return describe(world)
