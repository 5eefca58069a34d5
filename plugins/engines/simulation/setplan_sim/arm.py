"""One arm in a SAPIEN scene, from its supplier's ArmSpec: PD drives mapped by joint name.

Gravity is disabled on the arm's links (exact gravity compensation, recipe 09); the arm
joints get stiff PD drives with velocity feed-forward, the fingers a force-limited position
drive so that closing on a part squeezes it with the spec's grip force. The simulator loads
the same URDF (and SRDF) the geometric level plans with.
"""
from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from functools import lru_cache

import numpy as np
from setplan_geometry.arms import ArmMount

from .se3 import from_pose, to_pose

DEFAULT_SIM = {"arm_kp": 4000.0, "arm_kd": 200.0, "arm_effort": None, "finger_kp": 1000.0, "finger_kd": 50.0,
               "grip_force": 20.0, "friction": 1.0}


@lru_cache(maxsize=16)
def resolved_urdf(urdf: str, package_dir: str) -> str:
    """A copy of `urdf` whose package:// URIs are absolute paths under `package_dir`: SAPIEN
    3.0's loader ignores its package_dir and looks for package:// files only in the folders
    above the URDF, which fails for a URDF kept apart from its meshes (a supplier's composed
    one). The copy lives in a temporary folder removed when the process ends."""
    with open(urdf) as f:
        text = f.read()
    if "package://" not in text:
        return urdf
    text = text.replace("package://", os.path.abspath(package_dir) + os.sep)
    fd, path = tempfile.mkstemp(prefix="setplan-arm-", suffix=".urdf", dir=_tmpdir())
    with os.fdopen(fd, "w") as f:
        f.write(text)
    return path


@lru_cache(maxsize=1)
def _tmpdir() -> str:
    path = tempfile.mkdtemp(prefix="setplan-sim-")
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


class SimArm:
    """An arm loaded into a SAPIEN scene. Holds the commanded arm/finger targets."""

    def __init__(self, scene, mount: ArmMount):
        spec = mount.spec
        g = {**DEFAULT_SIM, **dict(spec.sim)}
        self.name, self.spec = mount.name, spec
        self.friction = g["friction"]
        self.q_ready = np.asarray(spec.q_ready, float)
        self.finger_max = spec.finger_open
        loader = scene.create_urdf_loader()
        loader.fix_root_link = True
        for link in spec.finger_links:
            loader.set_link_material(link, g["friction"], g["friction"], 0.0)
        # the SRDF may live elsewhere than the URDF (example-robot-data: ../srdf/): pass it explicitly
        self.robot = loader.load(resolved_urdf(spec.urdf, spec.package_dir), srdf_file=spec.srdf,
                                 package_dir=spec.package_dir)
        self.robot.name = f"{mount.name}_{spec.model}"
        self.robot.set_root_pose(to_pose(mount.T_base))
        self.T_base = np.asarray(mount.T_base, float)
        joints = self.robot.get_active_joints()
        names = [j.name for j in joints]
        self._joints = joints
        self.arm_idx = [names.index(n) for n in spec.arm_joints]
        self.finger_idx = [names.index(n) for n in spec.finger_joints]
        self.dof = len(self.arm_idx)
        effort = g["arm_effort"] or (None,) * self.dof
        for k, i in enumerate(self.arm_idx):
            kw = {"force_limit": effort[k]} if effort[k] is not None else {}
            joints[i].set_drive_property(stiffness=g["arm_kp"], damping=g["arm_kd"], **kw)
        for i in self.finger_idx:
            joints[i].set_drive_property(stiffness=g["finger_kp"], damping=g["finger_kd"], force_limit=g["grip_force"])
        for link in self.robot.get_links():
            link.disable_gravity = True
        self.hand = self.robot.find_link_by_name(spec.hand_frame)
        self.tcp = self.robot.find_link_by_name(spec.tcp_frame)
        self.finger_ids = {self.robot.find_link_by_name(n).entity.per_scene_id for n in spec.finger_links}
        self.link_ids = {l.entity.per_scene_id for l in self.robot.get_links()}
        self.q_cmd = self.q_ready.copy()
        self.f_cmd = self.finger_max
        self.reset()

    def reset(self, q: np.ndarray | None = None, finger: float | None = None) -> None:
        """Teleport to q (default: ready; no dynamics) and hold it."""
        self.q_cmd = np.array(self.q_ready if q is None else q, float)
        self.f_cmd = float(self.finger_max if finger is None else finger)
        qpos = np.zeros(self.robot.dof)
        qpos[self.arm_idx] = self.q_cmd
        qpos[self.finger_idx] = self.f_cmd
        self.robot.set_qpos(qpos)
        self.robot.set_qvel(np.zeros(self.robot.dof))
        self.set_targets(self.q_cmd, np.zeros(self.dof))

    def set_targets(self, q: np.ndarray, dq: np.ndarray) -> None:
        for k, i in enumerate(self.arm_idx):
            self._joints[i].set_drive_target(float(q[k]))
            self._joints[i].set_drive_velocity_target(float(dq[k]))
        for i in self.finger_idx:
            self._joints[i].set_drive_target(self.f_cmd)

    def q(self) -> np.ndarray:
        """Measured arm joints, in the spec's arm_joints order."""
        return np.asarray(self.robot.get_qpos(), float)[self.arm_idx]

    def finger_q(self) -> np.ndarray:
        return np.asarray(self.robot.get_qpos(), float)[self.finger_idx]

    def hand_T(self) -> np.ndarray:
        return from_pose(self.hand.entity_pose)

    def tcp_T(self) -> np.ndarray:
        return from_pose(self.tcp.entity_pose)
