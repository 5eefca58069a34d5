"""Grasp families of a parallel two-finger gripper, by the shape of what it holds.

Why here: every arm supplier with a parallel gripper needs the same geometry (close across the
part's y side, approach along the tool z axis, yaw symmetry, a few offsets along the part), and
two suppliers had grown near-copies of it. A supplier maps its part kinds to these families
(`side`, `flat`, `upright`) and declares its gripper's numbers; the engine never learns what the
parts are.

Conventions: the tcp z axis points out of the hand (approach), the fingers close along tcp y,
object frames sit at the object's centre. Modes are relative to the OBJECT frame: "top" is tool
z down onto the object's +z side, "bottom" tool z up from below, whatever the object's pose in
the world.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .se3 import make_T, rot_z

R_DOWN = np.array([[-1.0, 0, 0], [0, 1.0, 0], [0, 0, -1.0]])     # tool z down, fingers along object y
R_UP = np.eye(3)
OFFSETS = (0.0, 0.02, -0.02)          # along the object's x axis [m]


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


@dataclass(frozen=True)
class ParallelGripper:
    """The numbers the grasp families need: how far the finger tips reach beyond the tcp and
    how wide one finger opens (the gripper opens twice that)."""

    name: str
    tip_beyond_tcp: float
    finger_open: float

    def side(self, size, mode: str, obj: str, dxs=OFFSETS, dz: float = 0.010) -> list[Grasp]:
        """Across the y side of a box-shaped body: "top" from above (pads on its upper half),
        "bottom" from below (pads on its lower half, its +z face left free)."""
        if mode not in ("top", "bottom"):
            raise ValueError(f"grasp mode must be 'top' or 'bottom', got {mode!r}")
        R0, z = (R_DOWN, dz) if mode == "top" else (R_UP, -dz)
        return [Grasp(obj, mode, make_T(rot_z(yaw) @ R0, (dx, 0.0, z)), size[1] / 2,
                      f"{mode}/dx{dx:+.3f}/yaw{np.degrees(yaw):.0f}") for dx in dxs for yaw in (0.0, np.pi)]

    def flat(self, size, obj: str, label: str = "flat") -> list[Grasp]:
        """A thin body lying flat, from above, the tcp raised so that the tips clear the table."""
        z = max(0.0, self.tip_beyond_tcp - size[2] / 2 + 0.0015)
        return [Grasp(obj, "top", make_T(rot_z(yaw) @ R_DOWN, (dx, 0.0, z)), size[1] / 2,
                      f"{label}/dx{dx:+.3f}/yaw{yaw:.2f}") for dx in OFFSETS for yaw in (0.0, np.pi)]

    def upright(self, size, obj: str, below_top: float = 0.015, label: str = "upright") -> list[Grasp]:
        """An upright bar from above near its top, four yaws (square cross-section)."""
        return [Grasp(obj, "top", make_T(rot_z(yaw) @ R_DOWN, (0.0, 0.0, size[2] / 2 - below_top)), size[1] / 2,
                      f"{label}/yaw{np.degrees(yaw):.0f}") for yaw in (0.0, np.pi / 2, np.pi, -np.pi / 2)]

    def too_wide(self, what: str, size) -> str | None:
        """Why the gripper cannot close across `what`'s y side (None: it fits, 5 mm to spare)."""
        if size[1] >= 2 * self.finger_open - 0.005:
            return (f"{what} is {1000 * size[1]:.0f} mm across its grasped (y) side; the {self.name} opens "
                    f"{2000 * self.finger_open:.0f} mm (at most {2000 * self.finger_open - 5:.0f} mm fit)")
        return None


def retreat_dir(T_obj_tcp: np.ndarray) -> np.ndarray:
    """Direction (object frame) in which the open hand backs off a grasp and approaches it:
    back along the tool axis; a grasp from below with the tool pointing up slides out sideways
    along the body's long axis instead (backing off downwards needs free space under a low wrist)."""
    z, x = T_obj_tcp[:3, 2], T_obj_tcp[0, 3]
    if z[2] > 0.7 and abs(x) > 1e-6:
        return np.array([np.sign(x), 0.0, 0.0])
    return -z
