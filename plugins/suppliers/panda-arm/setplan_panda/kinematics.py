"""Franka Panda kinematics from example-robot-data (pinocchio), one name-prefixed model per arm.

Why prefixed: two Pandas share one collision world, and pinocchio refuses to append two models
with the same frame names. Every arm is mounted at its base pose, so FK is in the world frame.
Joint values are always mapped by joint NAME (never by position in some library's q vector).
"""
from __future__ import annotations

import glob
import os
import site
import sys
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pinocchio as pin

ARM_JOINTS: tuple[str, ...] = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS: tuple[str, ...] = ("panda_finger_joint1", "panda_finger_joint2")
TCP_FRAME = "panda_hand_tcp"
HAND_FRAME = "panda_hand"
FINGER_OPEN = 0.04            # each finger: 0 .. 0.04 m (distance pad face -> centre)
# Franka "ready": tcp about 0.49 m high in front of the base, pointing down.
Q_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@dataclass(frozen=True)
class PandaAsset:
    """Where example-robot-data keeps the Panda. share = the dir for package:// mesh URIs."""

    share: str
    urdf: str
    srdf: str


@lru_cache(maxsize=1)
def find_panda() -> PandaAsset:
    """Locate example-robot-data in the running interpreter's site-packages (cmeel layout)."""
    roots = [os.environ.get("PANDA_SHARE", "")]
    sp = []
    try:
        sp += site.getsitepackages()
    except AttributeError:
        pass
    sp += [p for p in sys.path if p.endswith("site-packages")]
    sp += glob.glob(os.path.join(sys.prefix, "lib", "python3*", "site-packages"))
    roots += [os.path.join(r, "cmeel.prefix", "share") for r in sp]
    for r in roots:
        d = os.path.join(r, "example-robot-data", "robots", "panda_description")
        if r and os.path.isdir(d):
            return PandaAsset(r, os.path.join(d, "urdf", "panda.urdf"), os.path.join(d, "srdf", "panda.srdf"))
    raise FileNotFoundError("example-robot-data (Panda) not found; pip install example-robot-data")


@lru_cache(maxsize=8)
def prefixed_xml(prefix: str) -> tuple[str, str]:
    """URDF and SRDF text with every panda_* link/joint name prefixed (mesh URIs untouched)."""
    a = find_panda()
    with open(a.urdf) as f:
        u = f.read()
    with open(a.srdf) as f:
        s = f.read()
    for key in ('name="panda_', 'link="panda_', 'joint="panda_'):
        u = u.replace(key, key.replace('"panda_', f'"{prefix}panda_'))
    for key in ('name="panda_', 'link1="panda_', 'link2="panda_', 'parent_link="panda_'):
        s = s.replace(key, key.replace('"panda_', f'"{prefix}panda_'))
    u = u.replace('<robot name="panda"', f'<robot name="{prefix}panda"')
    return u, s


def make_T(R: np.ndarray | None = None, p=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 homogeneous transform."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def pose_error(Ta: np.ndarray, Tb: np.ndarray) -> tuple[float, float]:
    """(position error [m], rotation angle [rad]); atan2 form, accurate for small angles."""
    R = Ta[:3, :3].T @ Tb[:3, :3]
    s = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    c = 0.5 * (np.trace(R) - 1.0)
    return float(np.linalg.norm(Ta[:3, 3] - Tb[:3, 3])), float(np.arctan2(s, c))


@dataclass
class ArmKinematics:
    """One Panda (prefixed names) mounted at T_base in the world. FK of the tcp, limits, ready."""

    name: str
    T_base: np.ndarray
    prefix: str = ""
    model: pin.Model = field(init=False, repr=False)
    data: pin.Data = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.prefix = self.prefix or f"{self.name}_"
        urdf, _ = prefixed_xml(self.prefix)
        arm = pin.buildModelFromXML(urdf)
        self.model = pin.appendModel(pin.Model(), arm, 0, pin.SE3(self.T_base[:3, :3], self.T_base[:3, 3]))
        self.data = self.model.createData()
        self.idx_q = np.array([self.model.joints[self.model.getJointId(self.prefix + n)].idx_q for n in ARM_JOINTS])
        self.idx_f = np.array([self.model.joints[self.model.getJointId(self.prefix + n)].idx_q
                               for n in FINGER_JOINTS])
        self.lower = self.model.lowerPositionLimit[self.idx_q].copy()
        self.upper = self.model.upperPositionLimit[self.idx_q].copy()
        self.tcp_id = self.model.getFrameId(self.prefix + TCP_FRAME)
        self.q_ready = Q_READY.copy()

    @property
    def joint_names(self) -> list[str]:
        return [self.prefix + n for n in ARM_JOINTS]

    def full_q(self, q7, finger: float = FINGER_OPEN) -> np.ndarray:
        """Pinocchio configuration (9 entries) from 7 arm joints, fingers at `finger`."""
        q = pin.neutral(self.model)
        q[self.idx_q] = np.asarray(q7, float)
        q[self.idx_f] = finger
        return q

    def fk(self, q7, frame: str = TCP_FRAME) -> np.ndarray:
        """World pose (4x4) of `frame` (unprefixed name) for the 7 arm joints."""
        pin.framesForwardKinematics(self.model, self.data, self.full_q(q7))
        fid = self.tcp_id if frame == TCP_FRAME else self.model.getFrameId(self.prefix + frame)
        return self.data.oMf[fid].homogeneous.copy()

    def within_limits(self, q7, tol: float = 1e-6) -> bool:
        q = np.asarray(q7, float)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))


def base_transform(xyz, yaw: float = 0.0) -> np.ndarray:
    """Base pose of an arm standing on the floor, rotated about z by yaw."""
    return make_T(rot_z(yaw), xyz)
