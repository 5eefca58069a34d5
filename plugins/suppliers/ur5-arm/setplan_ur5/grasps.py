"""Grasps of the UR5's parallel gripper, per part kind: tcp poses in an object's frame.

The gripper (compose.py) closes along the tcp y axis, approaches along tcp z, its finger tips
end TIP_BEYOND_TCP beyond the tcp and it opens 2 x FINGER_OPEN. The geometry is the engine's
`parallel_grasps` families fed with those numbers; which family each part kind takes is this
supplier's choice. The conventions match what the cells ask of any arm's grasps
(`grasps_for`, `ungraspable`, `retreat_dir`).
"""
from __future__ import annotations

from setplan_geometry.parallel_grasps import Grasp, ParallelGripper, retreat_dir

from .compose import FINGER_OPEN, TIP_BEYOND_TCP

__all__ = ["HAND", "Grasp", "grasps_for", "retreat_dir", "ungraspable"]

HAND = ParallelGripper("UR5's gripper", TIP_BEYOND_TCP, FINGER_OPEN)


def grasps_for(kind: str, size, mode: str, obj: str | None = None, dxs=None) -> list[Grasp]:
    """The grasp candidates of a part kind in a mode ([] when the gripper cannot hold it so)."""
    obj = obj or kind
    if kind == "box":
        return HAND.side(size, mode, obj, **({"dxs": dxs} if dxs else {})) if mode in ("top", "bottom") else []
    if kind == "screwdriver":
        return HAND.upright(size, obj) if mode in ("top", "") else []
    if kind == "lid":
        return HAND.flat(size, obj) if mode in ("top", "") else []
    return []


def ungraspable(kind: str, size) -> str | None:
    """Why the gripper cannot hold a part of this kind and size (None: it can)."""
    return HAND.too_wide(kind, size) if kind in ("box", "lid", "screwdriver") else None
