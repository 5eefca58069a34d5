"""One Franka Panda in SAPIEN: asset lookup, PD drives mapped by joint name, finger state.

Gravity is disabled on the arm's links (exact gravity compensation, recipe 09); the arm
joints get stiff PD drives with velocity feed-forward, the fingers a force-limited position
drive so that closing on a part squeezes it with GRIP_FORCE.
"""
from __future__ import annotations


import numpy as np
from setplan_panda.kinematics import PandaAsset, find_panda

ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
FINGER_LINKS = ("panda_leftfinger", "panda_rightfinger")
Q_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
TCP_LINK = "panda_hand_tcp"
HAND_LINK = "panda_hand"
FINGER_MAX = 0.04                     # per finger [m]; opening = sum of both finger joints
ARM_KP, ARM_KD = 4000.0, 200.0
ARM_EFFORT = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
FINGER_KP, FINGER_KD = 1000.0, 50.0
GRIP_FORCE = 20.0                     # [N] per finger
FRICTION = 1.0


def find_panda_asset() -> PandaAsset:
    """The arm supplier's model: the simulation loads the same URDF that L2 plans with."""
    return find_panda()


class PandaArm:
    """A Panda loaded into a SAPIEN scene. Holds the commanded arm/finger targets."""

    def __init__(self, scene, asset: PandaAsset, T_base: np.ndarray, name: str):
        import sapien
        from .se3 import to_pose
        self.name = name
        loader = scene.create_urdf_loader()
        loader.fix_root_link = True
        for link in FINGER_LINKS:
            loader.set_link_material(link, FRICTION, FRICTION, 0.0)
        # example-robot-data keeps the SRDF in ../srdf/: pass it explicitly (recipe 09 pitfall)
        self.robot = loader.load(asset.urdf, srdf_file=asset.srdf, package_dir=asset.share)
        self.robot.name = f"{name}_panda"
        self.robot.set_root_pose(to_pose(T_base))
        self.T_base = np.asarray(T_base, float)
        joints = self.robot.get_active_joints()
        names = [j.name for j in joints]
        self._joints = joints
        self.arm_idx = [names.index(n) for n in ARM_JOINTS]
        self.finger_idx = [names.index(n) for n in FINGER_JOINTS]
        for k, i in enumerate(self.arm_idx):
            joints[i].set_drive_property(stiffness=ARM_KP, damping=ARM_KD, force_limit=ARM_EFFORT[k])
        for i in self.finger_idx:
            joints[i].set_drive_property(stiffness=FINGER_KP, damping=FINGER_KD, force_limit=GRIP_FORCE)
        for link in self.robot.get_links():
            link.disable_gravity = True
        self.hand = self.robot.find_link_by_name(HAND_LINK)
        self.tcp = self.robot.find_link_by_name(TCP_LINK)
        self.finger_ids = {self.robot.find_link_by_name(n).entity.per_scene_id for n in FINGER_LINKS}
        self.link_ids = {l.entity.per_scene_id for l in self.robot.get_links()}
        self.q_cmd = Q_READY.copy()
        self.f_cmd = FINGER_MAX
        self._sapien = sapien
        self.reset()

    def reset(self, q: np.ndarray = Q_READY, finger: float = FINGER_MAX) -> None:
        """Teleport to q (no dynamics) and hold it."""
        self.q_cmd = np.array(q, float)
        self.f_cmd = float(finger)
        qpos = np.zeros(self.robot.dof)
        qpos[self.arm_idx] = self.q_cmd
        qpos[self.finger_idx] = self.f_cmd
        self.robot.set_qpos(qpos)
        self.robot.set_qvel(np.zeros(self.robot.dof))
        self.set_targets(self.q_cmd, np.zeros(7))

    def set_targets(self, q: np.ndarray, dq: np.ndarray) -> None:
        for k, i in enumerate(self.arm_idx):
            self._joints[i].set_drive_target(float(q[k]))
            self._joints[i].set_drive_velocity_target(float(dq[k]))
        for i in self.finger_idx:
            self._joints[i].set_drive_target(self.f_cmd)

    def q(self) -> np.ndarray:
        """Measured arm joints, in panda_joint1..7 order."""
        return np.asarray(self.robot.get_qpos(), float)[self.arm_idx]

    def finger_q(self) -> np.ndarray:
        return np.asarray(self.robot.get_qpos(), float)[self.finger_idx]

    def hand_T(self) -> np.ndarray:
        from .se3 import from_pose
        return from_pose(self.hand.entity_pose)

    def tcp_T(self) -> np.ndarray:
        from .se3 import from_pose
        return from_pose(self.tcp.entity_pose)
