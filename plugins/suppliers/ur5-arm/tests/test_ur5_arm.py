"""The UR5's declaration (setplan_ur5.model): its composed URDF, what the engines build from it."""
from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from setplan_geometry.arm_model import ArmDeclarationError
from setplan_geometry.se3 import make_T, pose_error
from setplan_ur5 import compose
from setplan_ur5.grasps import grasps_for, ungraspable
from setplan_ur5.model import arm_model


@pytest.fixture(scope="module")
def arm():
    spec = arm_model()
    kin = spec.kinematics("left", make_T(None, (0.0, 0.3, 0.2)))
    return spec, kin, spec.ik(kin, seed=0)


def test_the_shipped_urdf_and_srdf_are_what_the_installed_example_robot_data_composes_to():
    assert compose.URDF.read_text() == compose.composed_urdf()
    assert compose.SRDF.read_text() == compose.composed_srdf()


def test_six_joints_and_limits_read_from_the_urdf():
    spec = arm_model()
    assert spec.dof == 6 and len(spec.home) == 6
    limits = {j.get("name"): j.find("limit") for j in ET.parse(spec.urdf).getroot().findall("joint")}
    for name, lim in spec.joint_limits.items():
        assert (lim.lower, lim.upper, lim.velocity) == tuple(float(limits[name].get(k)) for k in ("lower", "upper", "velocity"))
        assert lim.acceleration > 0


def test_link_groups_are_derived_and_cover_every_moving_link_with_geometry():
    spec = arm_model()
    assert spec.group_of("base_link") == "base"
    assert spec.gripper_links == ("gripper_hand", "gripper_leftfinger", "gripper_rightfinger")
    for link in ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link"):
        assert spec.group_of(link) != "base"
    for links in spec.link_groups.values():     # a group's inner pairs are ones the SRDF exempts
        for i, a in enumerate(links):
            for b in links[i + 1:]:
                assert frozenset((a, b)) in spec.ignored_pairs() or spec.group_of(a) == "grip"


def test_home_points_the_tool_down_in_front_of_the_base(arm):
    spec, kin, _ = arm
    T = kin.fk(kin.q_ready)
    assert T[2, 2] < -0.99 and T[0, 3] == pytest.approx(0.30, abs=1e-3) and T[2, 3] == pytest.approx(0.70, abs=1e-3)


def test_fk_pinocchio_matches_placo_and_ik_is_verified(arm):
    _, kin, ik = arm
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform(kin.lower, kin.upper)
        ep, er = pose_error(kin.fk(q), ik.placo_fk(q))
        assert ep < 1e-6 and er < 1e-6
    solved = 0
    for _ in range(10):
        q_goal = kin.q_ready + 0.3 * rng.uniform(kin.lower - kin.q_ready, kin.upper - kin.q_ready) / np.pi
        q = ik.solve(kin.fk(q_goal))
        if q is not None:
            solved += 1
            ep, er = pose_error(kin.fk(q), kin.fk(q_goal))
            assert ep < 1e-4 and er < 1e-3 and kin.within_limits(q)
    assert solved >= 9


def test_grasps_fit_the_gripper_opening():
    assert ungraspable("box", (0.10, 0.06, 0.05)) is None
    assert "opens 90 mm" in ungraspable("box", (0.10, 0.095, 0.05))
    top = grasps_for("box", (0.10, 0.06, 0.05), "top")
    assert top and all(g.T_obj_tcp[2, 2] == pytest.approx(-1) and g.finger == pytest.approx(0.03) for g in top)


def test_a_declaration_its_urdf_contradicts_is_refused_naming_the_file():
    spec = arm_model()
    with pytest.raises(ArmDeclarationError, match=r"ur5_parallel_gripper.urdf.*no joint 'elbow'"):
        dataclasses.replace(spec, arm_joints=("elbow",) + spec.arm_joints[1:])
    with pytest.raises(ArmDeclarationError, match=r"home has 5 values for 6 joints"):
        dataclasses.replace(spec, home=spec.home[:5])
    with pytest.raises(ArmDeclarationError, match=r"no acceleration limit declared for joint 'wrist_3_joint'"):
        dataclasses.replace(spec, accelerations={j: 1.0 for j in spec.arm_joints[:5]})
