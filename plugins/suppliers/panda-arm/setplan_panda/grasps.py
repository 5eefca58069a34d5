"""Grasps of the Panda's parallel gripper, per part kind: tcp poses in an object's frame.

The geometry (side, flat, upright families, the retreat direction) is the engine's
`parallel_grasps`, fed with the Panda hand's numbers: the pads span tcp z -9.5..+9.5 mm, the
finger tips end 9.5 mm beyond the tcp, each finger opens 40 mm, the palm's collision mesh ends
37 mm behind the tcp. What is the Panda's own: which family each part kind takes, the
screwdriver bit's tip, the poses that put it onto a screw, and the handover pairs.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from setplan_geometry.parallel_grasps import R_DOWN, R_UP, Grasp, ParallelGripper, make_T, retreat_dir, rot_z

__all__ = ["HAND", "R_DOWN", "R_UP", "Grasp", "box_grasps", "grasps_for", "handover_pairs", "lid_grasps",
           "retreat_dir", "screw_tcp_targets", "screwdriver_grasps", "screwdriver_tip", "ungraspable"]

PAD_HALF = 0.0095        # pads span tcp z +-9.5 mm
TIP_BEYOND_TCP = 0.0095  # finger tips end 9.5 mm beyond the tcp
FINGER_MAX = 0.04
HAND = ParallelGripper("Panda gripper", TIP_BEYOND_TCP, FINGER_MAX)


def box_grasps(size, mode: str, obj: str = "box", dxs=(0.0, 0.02, -0.02), dz: float = 0.010) -> list[Grasp]:
    """Box grasps across its y side. "top": tcp z = -box z, pads on the upper half;
    "bottom": tcp z = +box z, pads on the lower half (lid face left free)."""
    return HAND.side(size, mode, obj, dxs, dz)


def lid_grasps(size, obj: str = "lid") -> list[Grasp]:
    """A thin lid lying flat: from above, tcp slightly above its centre so the finger tips
    stay clear of the table."""
    return HAND.flat(size, obj, label="lid")


def box_with_lid_grasps(box_size, lid_size, mode: str, obj: str = "box") -> list[Grasp]:
    """The box with its lid on (+z face): the same side grasps. The lid adds 12 mm on top; a
    "top" grasp's palm still clears it (palm ends 37 mm behind the tcp, tcp 10 mm above centre)."""
    return box_grasps(box_size, mode, obj)


def screwdriver_grasps(size, obj: str = "screwdriver", below_top: float = 0.015) -> list[Grasp]:
    """Upright bar grasped from above near its top, four yaws (square cross-section)."""
    return HAND.upright(size, obj, below_top, label="screwdriver")


def screwdriver_tip(size, grasp: Grasp) -> np.ndarray:
    """Bit tip (the bar's bottom-end centre, axes of the bar frame) in the tcp frame."""
    T_obj_tip = make_T(None, (0.0, 0.0, -size[2] / 2))
    return np.linalg.inv(grasp.T_obj_tcp) @ T_obj_tip


def screw_tcp_targets(T_world_screw_top: np.ndarray, T_tcp_tip: np.ndarray, n_yaw: int = 8) -> list[np.ndarray]:
    """tcp poses that put the bit tip onto a screw head (tip frame = screw head frame up to a
    yaw about the vertical, which the round bit does not care about)."""
    out = []
    for k in range(n_yaw):
        T_tip = T_world_screw_top @ make_T(rot_z(2 * np.pi * k / n_yaw))
        out.append(T_tip @ np.linalg.inv(T_tcp_tip))
    return out


@dataclass(frozen=True)
class HandoverPair:
    """Object pose in the world and the two tcp grasps (giver's, taker's) at the handover."""

    T_world_obj: np.ndarray
    giver: Grasp
    taker: Grasp


def handover_pairs(size, giver_mode: str, xyz, yaws=(0.0, np.pi / 2, -np.pi / 2, np.pi), obj: str = "box") \
        -> list[HandoverPair]:
    """Complementary box grasps ("top" <-> "bottom") with the box upright in the air at xyz.
    The two hands take opposite ends of the box (dx of opposite sign) so that the fingers
    of one hand never overlap the other's."""
    taker_mode = "bottom" if giver_mode == "top" else "top"
    out = []
    for yaw in yaws:
        T = make_T(rot_z(yaw), xyz)
        for g in box_grasps(size, giver_mode, obj, dxs=(0.025, -0.025)):
            for t in box_grasps(size, taker_mode, obj, dxs=(0.025, -0.025)):
                if np.sign(g.T_obj_tcp[0, 3]) != np.sign(t.T_obj_tcp[0, 3]):
                    out.append(HandoverPair(T, g, t))
    return out


def grasps_for(kind: str, size, mode: str, obj: str | None = None, dxs=None) -> list[Grasp]:
    """The grasp candidates of a part kind in a mode ([] when the gripper cannot hold it so)."""
    obj = obj or kind
    if kind == "box":
        return box_grasps(size, mode, obj, **({"dxs": dxs} if dxs else {})) if mode in ("top", "bottom") else []
    if kind == "screwdriver":
        return screwdriver_grasps(size, obj) if mode in ("top", "") else []
    if kind == "lid":
        return lid_grasps(size, obj) if mode in ("top", "") else []
    return []


def ungraspable(kind: str, size) -> str | None:
    """Why the gripper cannot hold a part of this kind and size with grasps_for (None: it can):
    every grasp closes across the part's y side, which must be under the full opening."""
    return HAND.too_wide(kind, size) if kind in ("box", "lid", "screwdriver") else None
