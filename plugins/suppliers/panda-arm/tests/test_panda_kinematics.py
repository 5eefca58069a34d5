"""The Panda's declaration (setplan_panda.model) as the engine builds it, and its grasp generators."""
from __future__ import annotations

import numpy as np
import pytest
from setplan_geometry.se3 import pose_error
from setplan_panda.grasps import R_DOWN, box_grasps, handover_pairs, retreat_dir, screwdriver_grasps
from setplan_panda.kinematics import base_transform, make_T
from setplan_panda.model import arm_model

BASES = {"left": (0.0, 0.30, 0.0), "right": (0.0, -0.30, 0.0)}


@pytest.fixture(scope="module")
def arms():
    out = {}
    for k, (name, xyz) in enumerate(BASES.items()):
        kin = arm_model().kinematics(name, base_transform(xyz))
        out[name] = (kin, arm_model().ik(kin, seed=k))
    return out


@pytest.mark.parametrize("arm", list(BASES))
def test_fk_pinocchio_matches_placo(arms, arm):
    kin, ik = arms[arm]
    rng = np.random.default_rng(3)
    for _ in range(25):
        q = rng.uniform(kin.lower, kin.upper)
        ep, er = pose_error(kin.fk(q), ik.placo_fk(q))
        assert ep < 1e-3 and er < 1e-3


def test_base_pose_is_applied(arms):
    kin, _ = arms["right"]
    T = kin.fk(kin.q_ready)
    assert abs(T[1, 3] - (-0.30)) < 1e-6 and T[2, 2] < -0.99      # in front of its base, tool down


def test_joint_names_are_prefixed_and_mapped_by_name(arms):
    kin, _ = arms["left"]
    assert kin.joint_names[0] == "left_panda_joint1"
    q = kin.full_q(np.arange(7) * 0.1)
    for k, n in enumerate(kin.joint_names):
        assert q[kin.model.joints[kin.model.getJointId(n)].idx_q] == pytest.approx(0.1 * k)


@pytest.mark.parametrize("arm", list(BASES))
def test_ik_solutions_verified_by_fk(arms, arm):
    kin, ik = arms[arm]
    rng = np.random.default_rng(7)
    n_ok = 0
    for _ in range(20):
        q_goal = kin.q_ready + 0.35 * rng.uniform(kin.lower - kin.q_ready, kin.upper - kin.q_ready)
        T = kin.fk(q_goal)
        q = ik.solve(T)
        if q is None:
            continue
        n_ok += 1
        ep, er = pose_error(kin.fk(q), T)
        assert ep < 1e-4 and er < 1e-3 and kin.within_limits(q)
    assert n_ok >= 19


def test_ik_unreachable_returns_none(arms):
    kin, ik = arms["left"]
    assert ik.solve(make_T(R_DOWN, (1.5, 0.3, 0.3)), restarts=2) is None


def test_ik_accept_filter_rejects(arms):
    kin, ik = arms["left"]
    T = kin.fk(kin.q_ready)
    assert ik.solve(T, accept=lambda q: False, restarts=1) is None


def test_declared_limits_are_the_urdfs_plus_declared_accelerations():
    spec = arm_model()
    lim = spec.joint_limits
    assert list(lim) == list(spec.arm_joints) and spec.dof == 7
    assert (lim["panda_joint4"].lower, lim["panda_joint4"].upper, lim["panda_joint4"].velocity) == (-3.0718, -0.0698, 2.175)
    assert lim["panda_joint2"].acceleration == 7.5


def test_box_grasp_modes():
    size = (0.10, 0.06, 0.05)
    for g in box_grasps(size, "top"):
        assert g.T_obj_tcp[2, 2] == pytest.approx(-1) and g.T_obj_tcp[2, 3] > 0
        assert abs(g.T_obj_tcp[1, 1]) == pytest.approx(1)                 # fingers close across y (6 cm)
        assert g.finger == pytest.approx(0.03)
    for g in box_grasps(size, "bottom"):
        assert g.T_obj_tcp[2, 2] == pytest.approx(1) and g.T_obj_tcp[2, 3] < 0
    with pytest.raises(ValueError):
        box_grasps(size, "side")


def test_handover_pairs_are_complementary_and_apart():
    pairs = handover_pairs((0.10, 0.06, 0.05), "top", (0.45, 0.0, 0.55))
    assert pairs
    for p in pairs:
        assert p.giver.mode == "top" and p.taker.mode == "bottom"
        assert p.giver.T_obj_tcp[0, 3] * p.taker.T_obj_tcp[0, 3] < 0          # opposite ends of the box


def test_retreat_directions():
    top = box_grasps((0.10, 0.06, 0.05), "top", dxs=(0.025,))[0]
    bottom = box_grasps((0.10, 0.06, 0.05), "bottom", dxs=(0.025,))[0]
    assert retreat_dir(top.T_obj_tcp) == pytest.approx([0, 0, 1])
    assert retreat_dir(bottom.T_obj_tcp) == pytest.approx([1, 0, 0])


def test_screwdriver_grasped_near_top():
    for g in screwdriver_grasps((0.03, 0.03, 0.16)):
        assert g.T_obj_tcp[2, 3] == pytest.approx(0.08 - 0.015) and g.T_obj_tcp[2, 2] == pytest.approx(-1)
