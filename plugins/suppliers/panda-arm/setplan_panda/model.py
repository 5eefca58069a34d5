"""The Panda as the engines see it: one declaration (URDF, frames, gripper, home, limits) plus grasps.

The plugin registers `arm_model` through the kernel as the service `arm_service(MODEL)`; a
cell mounts it with `ArmMount(name, arm_from(services, "franka-panda"), T_base)`. Kinematics,
IK, collision, motion planning and simulation come from this declaration in the engines.
"""
from __future__ import annotations

from functools import cache

from setplan_geometry.arms import ArmSpec, Gripper

from . import grasps
from .kinematics import ARM_JOINTS, BASE_FRAME, FINGER_JOINTS, FINGER_OPEN, HAND_FRAME, Q_READY, TCP_FRAME, find_panda
from .skills_l1 import MODEL

# link groups; pairs inside a group are adjacent or SRDF-disabled, "grip" is the hand
LINK_GROUPS = {"prox": ("panda_link1", "panda_link2"), "mid": ("panda_link3", "panda_link4"),
               "dist": ("panda_link5", "panda_link6", "panda_link7"),
               "grip": ("panda_hand", "panda_leftfinger", "panda_rightfinger")}
# Franka's published joint acceleration limits [rad/s^2] (the URDF has none)
ACCELERATIONS = dict(zip(ARM_JOINTS, (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)))
# simulation: stiff PD drives with velocity feed-forward, force-limited fingers (recipe 09)
SIM = {"arm_kp": 4000.0, "arm_kd": 200.0, "arm_effort": (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0),
       "finger_kp": 1000.0, "finger_kd": 50.0, "grip_force": 20.0, "friction": 1.0}
GRIPPER = Gripper(FINGER_JOINTS, open=FINGER_OPEN, closed=0.0, hand_frame=HAND_FRAME,
                  links=LINK_GROUPS["grip"], finger_links=("panda_leftfinger", "panda_rightfinger"))


@cache
def arm_model() -> ArmSpec:
    """The Panda's declaration, made once: a spec is compared by identity (cells cache by it)."""
    a = find_panda()
    return ArmSpec(MODEL, a.urdf, a.share, a.srdf, BASE_FRAME, TCP_FRAME, ARM_JOINTS, GRIPPER,
                   tuple(float(v) for v in Q_READY), ACCELERATIONS, LINK_GROUPS, SIM, grasps, grasps.retreat_dir,
                   description="Franka Emika Panda, 7 DoF, two-finger hand (example-robot-data)")
