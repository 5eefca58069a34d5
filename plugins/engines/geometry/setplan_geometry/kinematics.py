"""Forward kinematics of one declared arm (pinocchio), mounted at its base pose in the world.

Built from the arm's prefixed URDF (arm_model.prefixed_xml), so that its frame names are those
of the shared collision model; FK is in the world frame. Joint values are always mapped by
joint NAME (never by position in some library's q vector), so any number of joints works.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from .arms import ArmSpec


class ArmKinematics:
    """One arm (names prefixed `<name>_`) at T_base: tcp FK, joint limits, home posture."""

    def __init__(self, spec: ArmSpec, name: str, T_base: np.ndarray, prefix: str = "") -> None:
        self.spec, self.name = spec, name
        self.T_base = np.asarray(T_base, float)
        self.prefix = prefix or f"{name}_"
        urdf, _ = spec.prefixed(self.prefix)
        arm = pin.buildModelFromXML(urdf)
        self.model = pin.appendModel(pin.Model(), arm, 0, pin.SE3(self.T_base[:3, :3], self.T_base[:3, 3]))
        self.data = self.model.createData()
        self.idx_q = self._idx(spec.arm_joints)
        self.idx_f = self._idx(spec.finger_joints)
        self.lower = self.model.lowerPositionLimit[self.idx_q].copy()
        self.upper = self.model.upperPositionLimit[self.idx_q].copy()
        self.tcp_frame = spec.tcp_frame
        self.tcp_id = self.model.getFrameId(self.prefix + spec.tcp_frame)
        self.q_ready = np.asarray(spec.home, float)
        self.finger_open = spec.finger_open

    def _idx(self, names) -> np.ndarray:
        return np.array([self.model.joints[self.model.getJointId(self.prefix + n)].idx_q for n in names], dtype=int)

    @property
    def dof(self) -> int:
        return len(self.idx_q)

    @property
    def joint_names(self) -> list[str]:
        return [self.prefix + n for n in self.spec.arm_joints]

    def full_q(self, q_arm, finger: float | None = None) -> np.ndarray:
        """The pinocchio configuration from the arm joints, the fingers at `finger` (default open)."""
        q = pin.neutral(self.model)
        q[self.idx_q] = np.asarray(q_arm, float)
        q[self.idx_f] = self.finger_open if finger is None else finger
        return q

    def fk(self, q_arm, frame: str | None = None) -> np.ndarray:
        """World pose (4x4) of `frame` (unprefixed name; default the tcp) for the arm joints."""
        pin.framesForwardKinematics(self.model, self.data, self.full_q(q_arm))
        fid = self.tcp_id if frame in (None, self.tcp_frame) else self.model.getFrameId(self.prefix + frame)
        return self.data.oMf[fid].homogeneous.copy()

    def within_limits(self, q_arm, tol: float = 1e-6) -> bool:
        q = np.asarray(q_arm, float)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

