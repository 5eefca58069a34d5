"""The UR5 with its gripper as one URDF: example-robot-data's UR5 plus a parallel two-finger gripper.

example-robot-data ships the UR5 (ur5_joint_limited_robot.urdf: every joint within +-pi) but no
gripper with joints (ur5_gripper.urdf's fingers are fixed boxes), so this supplier composes its
own onto the flange (tool0): a palm and two prismatic fingers of primitive boxes, each finger
joint's value its pad's distance from the centre (0 .. FINGER_OPEN, the engines' convention).
The composed files ship in urdf/ (the planner, the simulator and the viewer read one file;
its mesh URIs stay package://example-robot-data/..., resolved against the installed share
directory); `python -m setplan_ur5.compose` writes them again, and a test checks that the
shipped ones are what the installed example-robot-data composes to.
"""
from __future__ import annotations

import importlib.metadata
import os
import sys
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

SOURCE = "robots/ur_description/urdf/ur5_joint_limited_robot.urdf"
SOURCE_SRDF = "robots/ur_description/srdf/ur5.srdf"
HERE = Path(__file__).parent / "urdf"
URDF = HERE / "ur5_parallel_gripper.urdf"
SRDF = HERE / "ur5_parallel_gripper.srdf"

FINGER_OPEN = 0.045          # [m] each finger: 0 .. 45 mm from the centre (90 mm opening)
PALM = (0.05, 0.14, 0.06)    # palm box, from the flange along the tool axis
FINGER = (0.02, 0.015, 0.055)   # finger box (x, thickness across the grip, length along the tool)
TIP_BEYOND_TCP = 0.0095      # finger tips end 9.5 mm beyond the tcp
PAD = 2 * TIP_BEYOND_TCP     # each finger touches with a pad at its tip (tcp +-9.5 mm); the rest of
SHANK_GAP = 0.005            # the finger stands 5 mm further out, so that only the pads squeeze a part
TCP_Z = PALM[2] + FINGER[2] - TIP_BEYOND_TCP     # tcp on the tool axis from the flange

GRIPPER = f"""
  <joint name="gripper_mount_joint" type="fixed">
    <parent link="tool0"/><child link="gripper_hand"/><origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="gripper_hand">
    <visual><origin xyz="0 0 {PALM[2] / 2}"/><geometry><box size="{PALM[0]} {PALM[1]} {PALM[2]}"/></geometry>
      <material name="gripper_grey"><color rgba="0.25 0.25 0.28 1"/></material></visual>
    <collision><origin xyz="0 0 {PALM[2] / 2}"/><geometry><box size="{PALM[0]} {PALM[1]} {PALM[2]}"/></geometry></collision>
    <inertial><origin xyz="0 0 {PALM[2] / 2}"/><mass value="0.6"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0011"/></inertial>
  </link>
  <joint name="gripper_tcp_joint" type="fixed">
    <parent link="gripper_hand"/><child link="gripper_tcp"/><origin xyz="0 0 {TCP_Z:.4f}" rpy="0 0 0"/>
  </joint>
  <link name="gripper_tcp"/>
""" + "".join(f"""
  <joint name="gripper_finger_joint{k}" type="prismatic">
    <parent link="gripper_hand"/><child link="gripper_{side}finger"/>
    <origin xyz="0 0 {PALM[2]}" rpy="0 0 0"/><axis xyz="0 {sign} 0"/>
    <limit effort="60" lower="0.0" upper="{FINGER_OPEN}" velocity="0.2"/>
  </joint>
  <link name="gripper_{side}finger">
    <visual><origin xyz="0 {sign * (FINGER[1] / 2 + SHANK_GAP)} {(FINGER[2] - PAD) / 2}"/>
      <geometry><box size="{FINGER[0]} {FINGER[1]} {FINGER[2] - PAD}"/></geometry>
      <material name="gripper_grey"/></visual>
    <visual><origin xyz="0 {sign * FINGER[1] / 2} {FINGER[2] - PAD / 2}"/>
      <geometry><box size="{FINGER[0]} {FINGER[1]} {PAD}"/></geometry>
      <material name="gripper_pad"><color rgba="0.1 0.1 0.1 1"/></material></visual>
    <collision><origin xyz="0 {sign * (FINGER[1] / 2 + SHANK_GAP)} {(FINGER[2] - PAD) / 2}"/>
      <geometry><box size="{FINGER[0]} {FINGER[1]} {FINGER[2] - PAD}"/></geometry></collision>
    <collision><origin xyz="0 {sign * FINGER[1] / 2} {FINGER[2] - PAD / 2}"/>
      <geometry><box size="{FINGER[0]} {FINGER[1]} {PAD}"/></geometry></collision>
    <inertial><origin xyz="0 {sign * FINGER[1] / 2} {FINGER[2] / 2}"/><mass value="0.05"/>
      <inertia ixx="1.4e-05" ixy="0" ixz="0" iyy="1.4e-05" iyz="0" izz="2.6e-06"/></inertial>
  </link>""" for k, side, sign in ((1, "left", 1), (2, "right", -1)))

# the gripper's pairs that touch by construction (the flange, the palm, the fingers): "Default",
# the reason the simulator (SAPIEN) also reads as "never check"
GRIPPER_PAIRS = [("wrist_3_link", "gripper_hand"), ("wrist_3_link", "gripper_leftfinger"),
                 ("wrist_3_link", "gripper_rightfinger"), ("gripper_hand", "gripper_leftfinger"),
                 ("gripper_hand", "gripper_rightfinger"), ("gripper_leftfinger", "gripper_rightfinger"),
                 ("wrist_2_link", "gripper_hand"), ("wrist_1_link", "gripper_hand")]


@lru_cache(maxsize=1)
def share_dir() -> str:
    """The directory package://example-robot-data/... URIs resolve against, found through the
    installed example-robot-data distribution's own file list (no assumed install layout)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise FileNotFoundError("the UR5 needs example-robot-data (pip install example-robot-data)") from None
    for f in dist.files or ():
        if str(f).endswith(SOURCE):
            path = Path(dist.locate_file(f))
            return str(path.parents[len(Path(SOURCE).parts)])   # .../share, above example-robot-data/
    raise FileNotFoundError(f"example-robot-data {dist.version} ships no {SOURCE}")


def source(rel: str) -> Path:
    return Path(share_dir()) / "example-robot-data" / rel


def composed_urdf() -> str:
    """The UR5 URDF with the gripper on its flange (the ee_link's placeholder cube dropped)."""
    text = source(SOURCE).read_text()
    root = ET.fromstring(text)
    for link in root.findall("link"):
        if link.get("name") == "ee_link":
            for c in link.findall("collision"):
                link.remove(c)
    root.set("name", "ur5_parallel_gripper")
    body = ET.tostring(root, encoding="unicode")
    head = "<?xml version=\"1.0\"?>\n<!-- composed by setplan_ur5.compose from example-robot-data's " \
           f"{Path(SOURCE).name}: do not edit, run python -m setplan_ur5.compose -->\n"
    return head + body.replace("</robot>", GRIPPER + "\n</robot>") + "\n"


def composed_srdf() -> str:
    """ur5.srdf's pairs (with the reason "Adjacent" SAPIEN's loader requires) plus the gripper's."""
    root = ET.fromstring(source(SOURCE_SRDF).read_text())
    root.set("name", "ur5_parallel_gripper")
    for e in root.iter("disable_collisions"):
        e.set("reason", e.get("reason") or "Adjacent")
    for a, b in GRIPPER_PAIRS:
        ET.SubElement(root, "disable_collisions", link1=a, link2=b, reason="Default")
    ET.indent(root)
    return "<?xml version=\"1.0\"?>\n" + ET.tostring(root, encoding="unicode") + "\n"


def main() -> int:
    URDF.write_text(composed_urdf())
    SRDF.write_text(composed_srdf())
    print(f"wrote {os.path.relpath(URDF)} and {os.path.relpath(SRDF)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
