"""The UR5 as the engines see it: one declaration from its composed URDF, plus its grasps.

Kinematics, IK, collision groups, motion planning and the SAPIEN articulation all come from
this declaration in the engines; what is the UR5's own here is which frames and joints mean
what, its home posture, the acceleration limits a URDF cannot carry and its drive gains.
"""
from __future__ import annotations

from functools import cache

from setplan_geometry.arms import ArmSpec, Gripper

from . import grasps
from .compose import FINGER_OPEN, SRDF, URDF, share_dir

MODEL = "ur5"
ARM_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
              "wrist_3_joint")
# elbow up, tool down 0.3 m in front of the base and 0.5 m up, fingers closing across x
# (the tcp at base (0.30, 0.00, 0.50), as high as a Panda's "ready" and clear of a table top)
HOME = (-0.372, -1.936, 1.396, -1.031, -1.571, -1.943)
# [rad/s^2]: Universal Robots' default joint acceleration limit (URDFs carry none)
ACCELERATIONS = {j: 3.14 for j in ARM_JOINTS}
GRIPPER = Gripper(("gripper_finger_joint1", "gripper_finger_joint2"), open=FINGER_OPEN, closed=0.0,
                  hand_frame="gripper_hand", links=("gripper_hand", "gripper_leftfinger", "gripper_rightfinger"),
                  finger_links=("gripper_leftfinger", "gripper_rightfinger"))
SIM = {"arm_kp": 4000.0, "arm_kd": 200.0, "arm_effort": (150.0, 150.0, 150.0, 28.0, 28.0, 28.0),
       "finger_kp": 1000.0, "finger_kd": 50.0, "grip_force": 20.0, "friction": 1.0}


@cache
def arm_model() -> ArmSpec:
    """The UR5's declaration, made once (a spec is compared by identity)."""
    return ArmSpec(MODEL, str(URDF), share_dir(), str(SRDF), "base_link", "gripper_tcp", ARM_JOINTS, GRIPPER,
                   HOME, ACCELERATIONS, None, SIM, grasps, grasps.retreat_dir,
                   description="Universal Robots UR5, 6 DoF (example-robot-data), parallel two-finger gripper")
