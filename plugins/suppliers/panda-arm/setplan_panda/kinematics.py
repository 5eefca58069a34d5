"""The Franka Panda's names, home posture and files (example-robot-data), as its declaration uses them.

No kinematics is coded here any more: the geometry engine builds FK (pinocchio) and IK (placo)
from the declaration in model.py. What stays are the names the declaration and the grasps
refer to and where the installed example-robot-data keeps the URDF, SRDF and meshes.
"""
from __future__ import annotations

import glob
import os
import site
import sys
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from setplan_geometry.se3 import make_T, rot_z

ARM_JOINTS: tuple[str, ...] = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS: tuple[str, ...] = ("panda_finger_joint1", "panda_finger_joint2")
TCP_FRAME = "panda_hand_tcp"
HAND_FRAME = "panda_hand"
BASE_FRAME = "panda_link0"
FINGER_OPEN = 0.04            # each finger: 0 .. 0.04 m (distance pad face -> centre)
# Franka "ready": tcp about 0.49 m high in front of the base, pointing down.
Q_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@dataclass(frozen=True)
class PandaAsset:
    """Where example-robot-data keeps the Panda. share = the dir for package:// mesh URIs."""

    share: str
    urdf: str
    srdf: str


def share_dirs() -> list[str]:
    """Candidate cmeel share/ directories of the running interpreter's site-packages."""
    sp = []
    try:
        sp += site.getsitepackages()
    except AttributeError:
        pass
    sp += [p for p in sys.path if p.endswith("site-packages")]
    sp += glob.glob(os.path.join(sys.prefix, "lib", "python3*", "site-packages"))
    return [os.path.join(r, "cmeel.prefix", "share") for r in sp]


@lru_cache(maxsize=1)
def find_panda() -> PandaAsset:
    """Locate example-robot-data in the running interpreter's site-packages (cmeel layout)."""
    for r in [os.environ.get("PANDA_SHARE", ""), *share_dirs()]:
        d = os.path.join(r, "example-robot-data", "robots", "panda_description")
        if r and os.path.isdir(d):
            return PandaAsset(r, os.path.join(d, "urdf", "panda.urdf"), os.path.join(d, "srdf", "panda.srdf"))
    raise FileNotFoundError("example-robot-data (Panda) not found; pip install example-robot-data")


def base_transform(xyz, yaw: float = 0.0) -> np.ndarray:
    """Base pose of an arm standing on the floor, rotated about z by yaw."""
    return make_T(rot_z(yaw), xyz)
