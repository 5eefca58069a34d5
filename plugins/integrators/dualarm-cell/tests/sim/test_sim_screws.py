"""Screw handling and box-lid assembly succeed only within tolerance, and fail outside it.

The screwdriver is grasped at its estimated pose. Screw heads and holes are then targeted
from the simulator's poses on purpose: these tests check the tolerance logic, so the offsets
must be exact (the ground truth is used only to set them up and to evaluate)."""
import numpy as np
import pytest
from ik_helper import grasp_pose, move_line, move_to
from setplan_dualarm_cell import layout as L

LID_IN_BOX = np.array([0.0, 0.0, L.BOX_SIZE[2] / 2 + L.LID_SIZE[2] / 2])
from setplan_sim.se3 import make_T

ARM = "left"           # layout: the left arm drives the screws


def _bit_to(cell, ik, p_tip, approach=0.05):
    """Move the held screwdriver's bit tip to p_tip (from `approach` above, straight down)."""
    T_tcp = cell.arms[ARM].tcp_T()
    tcp_to_tip = np.linalg.inv(T_tcp) @ cell.bit_tip_T()
    T_goal = T_tcp.copy()
    T_goal[:3, 3] = p_tip - T_tcp[:3, :3] @ tcp_to_tip[:3, 3]
    T_above = T_goal.copy()
    T_above[2, 3] += approach
    assert move_to(cell, ARM, ik, T_above, 1.2).ok
    out = move_line(cell, ARM, ik, T_goal, 0.8)
    assert out.ok, out
    cell.step(25)


@pytest.fixture(scope="module")
def held_screwdriver(cell, iks, localize_cell):
    cell.reset(0)
    est = localize_cell(cell)["screwdriver"]
    z_off = L.SCREWDRIVER_SIZE[2] / 2 - 0.03            # pads 3 cm below the top
    T_g = grasp_pose(est.pose, z_off, cell.arms[ARM].q_cmd, iks[ARM])
    T_pre = T_g.copy()
    T_pre[2, 3] += 0.08
    assert move_to(cell, ARM, iks[ARM], T_pre, 1.5).ok
    assert move_line(cell, ARM, iks[ARM], T_g, 1.0).ok
    assert cell.close_gripper(ARM, L.SCREWDRIVER_SIZE[1]) == "holding"
    assert cell.held[ARM] == "screwdriver"
    T_up = T_g.copy()
    T_up[2, 3] += 0.10
    assert move_line(cell, ARM, iks[ARM], T_up, 1.0).ok
    return cell


def _head(cell, screw):
    return (cell.ground_truth_pose(screw) @ [0, 0, L.SCREW_SIZE[2] / 2, 1])[:3]


def test_attach_requires_held_screwdriver(cell):
    cell.reset(0)
    r = cell.attach_screw_to_bit("screw_0")
    assert not r.ok and "not held" in r.reason


def test_screw_attach_and_insert_tolerances(held_screwdriver, iks):
    cell, ik = held_screwdriver, iks[ARM]
    # --- attach: 10 mm beside the head fails, 3 mm succeeds
    _bit_to(cell, ik, _head(cell, "screw_1") + [0.010, 0.0, 0.0])
    r = cell.attach_screw_to_bit("screw_1")
    assert not r.ok and 0.008 < r.error < 0.012, r
    _bit_to(cell, ik, _head(cell, "screw_1") + [0.0, 0.003, 0.0])
    r = cell.attach_screw_to_bit("screw_1")
    assert r.ok and r.error < 0.005, r
    assert cell.screw_parent["screw_1"][0] == "bit"
    T_lift = cell.arms[ARM].tcp_T()
    T_lift[2, 3] += 0.10
    assert move_line(cell, ARM, ik, T_lift, 0.8).ok
    tip = (cell.ground_truth_pose("screw_1") @ [0, 0, -L.SCREW_SIZE[2] / 2, 1])[:3]
    assert np.linalg.norm(tip - (cell.bit_tip_T()[:3, 3] - [0, 0, L.SCREW_SIZE[2]])) < 2e-3   # it came along

    # --- assembly: a lid 1 cm off does not fix, the lid in place does
    T_box = make_T(None, (0.40, 0.10, L.TABLE_TOP + L.BOX_SIZE[2] / 2))
    cell.place_object("box", T_box)
    T_box = cell.ground_truth_pose("box")
    r = cell.insert_screw("screw_1", 0)
    assert not r.ok and "seated" in r.reason
    cell.place_object("lid", T_box @ make_T(None, LID_IN_BOX + [0.01, 0, 0.001]))
    assert not cell.assembled
    cell.place_object("lid", T_box @ make_T(None, LID_IN_BOX + [0, 0, 0.001]))
    assert cell.assembled

    # --- insert: 6 mm from the hole fails, 2 mm succeeds; then the screw rides with the box
    hole = cell.hole_T(0)[:3, 3]
    _bit_to(cell, ik, hole + [0.006, 0, L.SCREW_SIZE[2]])
    r = cell.insert_screw("screw_1", 0)
    assert not r.ok and 0.004 < r.error < 0.008, r
    _bit_to(cell, ik, hole + [0.0, 0.002, L.SCREW_SIZE[2]])
    r = cell.insert_screw("screw_1", 0)
    assert r.ok and r.error < 0.003, r
    assert cell.screw_parent["screw_1"][0] == "box" and cell.filled == {0: "screw_1"}
    assert not cell.insert_screw("screw_1", 1).ok          # no longer on the bit
    T_rel = np.linalg.inv(cell.ground_truth_pose("box")) @ cell.ground_truth_pose("screw_1")
    cell.move_object("box", (0.0, 0.02, 0.0))
    assert np.allclose(np.linalg.inv(cell.ground_truth_pose("box")) @ cell.ground_truth_pose("screw_1"), T_rel,
                       atol=1e-6)
