"""The Panda as the engines see it: one ArmSpec (URDF, frames, link groups, kinematics, IK).

The plugin registers `arm_model` through the kernel as the service `arm_service(MODEL)`; a
cell mounts it with `ArmMount(name, arm_from(services, "franka-panda"), T_base)`.
"""
from __future__ import annotations

from functools import cache

from setplan_geometry.arms import ArmSpec

from .grasps import retreat_dir
from .ik import PandaIK, ik_seeds
from .kinematics import (
    ARM_JOINTS,
    FINGER_JOINTS,
    FINGER_OPEN,
    HAND_FRAME,
    Q_READY,
    TCP_FRAME,
    ArmKinematics,
    find_panda,
    prefixed_xml,
)
from .skills_l1 import MODEL

# link groups; pairs inside a group are adjacent or SRDF-disabled, "grip" is the hand
LINK_GROUPS = {"prox": ("panda_link1", "panda_link2"), "mid": ("panda_link3", "panda_link4"),
               "dist": ("panda_link5", "panda_link6", "panda_link7"),
               "grip": ("panda_hand", "panda_leftfinger", "panda_rightfinger")}
# simulation: stiff PD drives with velocity feed-forward, force-limited fingers (recipe 09)
SIM = {"arm_kp": 4000.0, "arm_kd": 200.0, "arm_effort": (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0),
       "finger_kp": 1000.0, "finger_kd": 50.0, "grip_force": 20.0, "friction": 1.0}


def _kinematics(name, T_base) -> ArmKinematics:
    return ArmKinematics(name, T_base)


def _ik(kin: ArmKinematics, restarts: int = 6, seed: int = 0) -> PandaIK:
    return PandaIK(kin, restarts=restarts, seed=seed)


@cache
def arm_model() -> ArmSpec:
    """The Panda's spec, made once: a spec is compared by identity (cells cache by it)."""
    a = find_panda()
    return ArmSpec(MODEL, a.urdf, a.srdf, a.share, prefixed_xml, ARM_JOINTS, FINGER_JOINTS, FINGER_OPEN,
                   TCP_FRAME, HAND_FRAME, ("panda_leftfinger", "panda_rightfinger"), tuple(float(v) for v in Q_READY),
                   LINK_GROUPS, _kinematics, _ik, ik_seeds, SIM, retreat_dir)
