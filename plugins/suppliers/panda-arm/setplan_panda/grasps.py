"""Grasp generators for the Panda's parallel gripper: tcp poses relative to an object's frame.

Conventions (Panda): the tcp z axis points out of the hand (approach direction), the fingers
close along the tcp y axis, the pads span tcp z -9.5..+9.5 mm, finger tips end 9.5 mm beyond
the tcp, the palm's collision mesh ends 37 mm behind it. Object frames sit at the object's
centre (box-shaped objects). Modes are relative to the OBJECT frame, so a box held "bottom"
(tcp z along +box z, hand under the box's bottom face) stays "bottom" whatever the box's
orientation in the world. Several candidates per mode (yaw symmetry, offsets along the box)
give IK and collision checking room to choose.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import make_T, rot_z

PAD_HALF = 0.0095        # pads span tcp z +-9.5 mm
TIP_BEYOND_TCP = 0.0095  # finger tips end 9.5 mm beyond the tcp
FINGER_MAX = 0.04

# tool z down / up in the object frame, fingers closing along object y
R_DOWN = np.array([[-1.0, 0, 0], [0, 1.0, 0], [0, 0, -1.0]])
R_UP = np.eye(3)


@dataclass(frozen=True)
class Grasp:
    """A tcp pose in the object frame plus the finger opening once closed (per finger)."""

    obj: str
    mode: str
    T_obj_tcp: np.ndarray
    finger: float
    label: str = ""

    def tcp_in_world(self, T_world_obj: np.ndarray) -> np.ndarray:
        return T_world_obj @ self.T_obj_tcp


def _yawed(R: np.ndarray, yaw: float) -> np.ndarray:
    return rot_z(yaw) @ R


def box_grasps(size, mode: str, obj: str = "box", dxs=(0.0, 0.02, -0.02), dz: float = 0.010) -> list[Grasp]:
    """Box grasps across its y side. "top": tcp z = -box z, pads on the upper half;
    "bottom": tcp z = +box z, pads on the lower half (lid face left free)."""
    if mode not in ("top", "bottom"):
        raise ValueError(f"box grasp mode must be 'top' or 'bottom', got {mode!r}")
    sx, sy, sz = size
    R0, z = (R_DOWN, dz) if mode == "top" else (R_UP, -dz)
    out = []
    for dx in dxs:
        for yaw in (0.0, np.pi):
            out.append(Grasp(obj, mode, make_T(_yawed(R0, yaw), (dx, 0.0, z)), sy / 2,
                             f"{mode}/dx{dx:+.3f}/yaw{np.degrees(yaw):.0f}"))
    return out


def lid_grasps(size, obj: str = "lid") -> list[Grasp]:
    """A thin lid lying flat: from above, tcp slightly above its centre so the finger tips
    stay clear of the table (tips end 9.5 mm beyond the tcp)."""
    sx, sy, sz = size
    z = max(0.0, TIP_BEYOND_TCP - sz / 2 + 0.0015)
    return [Grasp(obj, "top", make_T(_yawed(R_DOWN, yaw), (dx, 0.0, z)), sy / 2, f"lid/dx{dx:+.3f}/yaw{yaw:.2f}")
            for dx in (0.0, 0.02, -0.02) for yaw in (0.0, np.pi)]


def box_with_lid_grasps(box_size, lid_size, mode: str, obj: str = "box") -> list[Grasp]:
    """The box with its lid on (+z face): the same side grasps. The lid adds 12 mm on top; a
    "top" grasp's palm still clears it (palm ends 37 mm behind the tcp, tcp 10 mm above centre)."""
    return box_grasps(box_size, mode, obj)


def screwdriver_grasps(size, obj: str = "screwdriver", below_top: float = 0.015) -> list[Grasp]:
    """Upright bar grasped from above near its top, four yaws (square cross-section)."""
    sx, sy, sz = size
    return [Grasp(obj, "top", make_T(_yawed(R_DOWN, yaw), (0.0, 0.0, sz / 2 - below_top)), sy / 2,
                  f"screwdriver/yaw{np.degrees(yaw):.0f}") for yaw in (0.0, np.pi / 2, np.pi, -np.pi / 2)]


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


def retreat_dir(T_obj_tcp: np.ndarray) -> np.ndarray:
    """Direction (object frame) in which the open hand backs off a grasp and approaches it.

    Normally straight back along the tool axis. A grasp from below with the tool pointing
    up the box ("bottom") slides out sideways along the box's long axis instead: backing
    off downwards would need 8 cm more free space under an already low wrist.
    """
    z = T_obj_tcp[:3, 2]
    x = T_obj_tcp[0, 3]
    if z[2] > 0.7 and abs(x) > 1e-6:
        return np.array([np.sign(x), 0.0, 0.0])
    return -z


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
    if kind in ("box", "lid", "screwdriver") and size[1] >= 2 * FINGER_MAX - 0.005:
        return (f"{kind} is {1000 * size[1]:.0f} mm across its grasped (y) side; the Panda gripper opens "
                f"{2000 * FINGER_MAX:.0f} mm (at most {2000 * FINGER_MAX - 5:.0f} mm fit)")
    return None
