"""The executor's belief about the cell: the world instance's GeoState as sensing updates it,
and what the hands were commanded to hold.

The planner plans on the belief only (estimated poses); these helpers read and write it and say
which bodies rest free on the table, so perception, checks and faults agree on that.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np
from setplan_geometry.se3 import pose_from_T

from setplan import State


def geo_of(state: State):
    """The GeoState the world instance of `state` carries."""
    return state["world"]["geo"].state


def with_geo(state: State, geo) -> State:
    """`state` with its world instance's GeoState replaced by `geo`."""
    world = state["world"]
    return state.replaced([], [world.with_roles(geo=world["geo"].with_state(geo))])


class Belief:
    """Which bodies the depth camera localizes (`objects`) and which parts stand in a body and
    follow its estimate (`followers`: body -> {part: T_body_part})."""

    def __init__(self, objects: tuple[str, ...], followers: dict[str, dict[str, np.ndarray]]) -> None:
        self.objects = objects
        self.followers = followers

    def poses_with(self, geo, estimates: Mapping[str, np.ndarray]):
        """GeoState with new object poses; the parts standing in a body follow its estimate."""
        poses = dict(geo.object_pose)
        for n, T in estimates.items():
            poses[n] = pose_from_T(T)
        for body, parts in self.followers.items():
            if body not in estimates:
                continue
            for g, T in parts.items():
                if g in poses and g not in geo.attached and not geo.holder_of(g):
                    poses[g] = pose_from_T(estimates[body] @ T)
        return replace(geo, object_pose=poses)

    def free_objects(self, geo) -> list[str]:
        """Objects resting on the table: not held, not attached to anything held or carried."""
        carried = set()
        for h in geo.held.values():
            if h:
                carried.add(h[0])
                carried.update(geo.children(h[0]))
        carried.update(geo.attached)
        carried.update(p for p, _ in geo.attached.values())
        return [n for n in self.objects if n not in carried]

    def simple(self, geo, target: str) -> bool:
        """A loose body as the depth registration knows it (a body with others seated on it is not)."""
        return target in self.objects and not geo.children(target) and target not in geo.attached

    def on_table(self, geo, name: str) -> bool:
        """A loose body that no hand holds."""
        return self.simple(geo, name) and not geo.holder_of(name)


@dataclass
class Holding:
    """What the executor commanded the hands and tools to hold, to check against their sensors:
    grip: arm -> (object, grasp width) at its close; attached_by: part -> (state before it was
    taken, ids the taking step changed); attached_now: parts the current step put on a tool;
    seated_by: (child, parent) -> (state before the step that seated it, ids that step changed
    or consumed); seated_now: the seats the current step made."""

    grip: dict[str, tuple[str, float]] = field(default_factory=dict)
    attached_by: dict[str, tuple[State, list[str]]] = field(default_factory=dict)
    attached_now: list[str] = field(default_factory=list)
    seated_by: dict[tuple[str, str], tuple[State, list[str]]] = field(default_factory=dict)
    seated_now: list[tuple[str, str]] = field(default_factory=list)
