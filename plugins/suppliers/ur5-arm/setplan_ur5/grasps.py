"""Grasps of the UR5's parallel gripper: tcp poses in an object's frame, per part kind and mode.

The gripper (compose.py) closes along the tcp y axis, approaches along tcp z, its finger tips
end TIP_BEYOND_TCP beyond the tcp and it opens 2 x FINGER_OPEN. The conventions match what the
cells ask of any arm's grasps (`grasps_for`, `ungraspable`, `retreat_dir`): modes are
relative to the object frame ("top": tool z down onto the object's +z face side, "bottom":
tool z up from below), several candidates per mode (yaw symmetry, offsets along the object).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .compose import FINGER_OPEN, TIP_BEYOND_TCP

R_DOWN = np.array([[-1.0, 0, 0], [0, 1.0, 0], [0, 0, -1.0]])     # tool z down, fingers along object y
R_UP = np.eye(3)


def _T(R: np.ndarray, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _yawed(R: np.ndarray, yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ R


@dataclass(frozen=True)
class Grasp:
    """A tcp pose in the object frame plus the finger opening once closed (per finger)."""

    obj: str
    mode: str
    T_obj_tcp: np.ndarray
    finger: float
    label: str = ""


def side_grasps(size, mode: str, obj: str, dxs=(0.0, 0.02, -0.02), dz: float = 0.010) -> list[Grasp]:
    """Across the y side of a box-shaped part: "top" from above (pads on its upper half),
    "bottom" from below (pads on its lower half, its +z face left free)."""
    if mode not in ("top", "bottom"):
        raise ValueError(f"grasp mode must be 'top' or 'bottom', got {mode!r}")
    R0, z = (R_DOWN, dz) if mode == "top" else (R_UP, -dz)
    return [Grasp(obj, mode, _T(_yawed(R0, yaw), (dx, 0.0, z)), size[1] / 2, f"{mode}/dx{dx:+.3f}/yaw{np.degrees(yaw):.0f}")
            for dx in dxs for yaw in (0.0, np.pi)]


def flat_grasps(size, obj: str) -> list[Grasp]:
    """A thin part lying flat, from above, the tcp raised so that the tips clear the table."""
    z = max(0.0, TIP_BEYOND_TCP - size[2] / 2 + 0.0015)
    return [Grasp(obj, "top", _T(_yawed(R_DOWN, yaw), (dx, 0.0, z)), size[1] / 2, f"flat/dx{dx:+.3f}/yaw{yaw:.2f}")
            for dx in (0.0, 0.02, -0.02) for yaw in (0.0, np.pi)]


def upright_grasps(size, obj: str, below_top: float = 0.015) -> list[Grasp]:
    """An upright bar from above near its top, four yaws (square cross-section)."""
    return [Grasp(obj, "top", _T(_yawed(R_DOWN, yaw), (0.0, 0.0, size[2] / 2 - below_top)), size[1] / 2,
                  f"upright/yaw{np.degrees(yaw):.0f}") for yaw in (0.0, np.pi / 2, np.pi, -np.pi / 2)]


def grasps_for(kind: str, size, mode: str, obj: str | None = None, dxs=None) -> list[Grasp]:
    """The grasp candidates of a part kind in a mode ([] when the gripper cannot hold it so)."""
    obj = obj or kind
    if kind == "box":
        return side_grasps(size, mode, obj, **({"dxs": dxs} if dxs else {})) if mode in ("top", "bottom") else []
    if kind == "screwdriver":
        return upright_grasps(size, obj) if mode in ("top", "") else []
    if kind == "lid":
        return flat_grasps(size, obj) if mode in ("top", "") else []
    return []


def ungraspable(kind: str, size) -> str | None:
    """Why the gripper cannot hold a part of this kind and size (None: it can)."""
    if kind in ("box", "lid", "screwdriver") and size[1] >= 2 * FINGER_OPEN - 0.005:
        return (f"{kind} is {1000 * size[1]:.0f} mm across its grasped (y) side; the UR5's gripper opens "
                f"{2000 * FINGER_OPEN:.0f} mm (at most {2000 * FINGER_OPEN - 5:.0f} mm fit)")
    return None


def retreat_dir(T_obj_tcp: np.ndarray) -> np.ndarray:
    """Back along the tool axis; a grasp from below slides out sideways along the part's
    long axis instead (backing off downwards needs free space under a low wrist)."""
    z, x = T_obj_tcp[:3, 2], T_obj_tcp[0, 3]
    if z[2] > 0.7 and abs(x) > 1e-6:
        return np.array([np.sign(x), 0.0, 0.0])
    return -z
