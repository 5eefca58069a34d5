"""Execution and grasping at the ESTIMATED pose; a grasp on a moved object must fail."""
import numpy as np
import pytest
from ik_helper import grasp_pose, move_line, move_to
from setplan_dualarm_cell import layout as L

BOX_WIDTH = L.BOX_SIZE[1]
Z_GRASP = 0.005          # tcp 5 mm above the box centre


def _approach_and_close(cell, ik, T_obj_est, arm="left", strict=True):
    """Pre-grasp 10 cm above, straight descent, close. strict: the descent must not be blocked
    (a moved object may block it: a finger lands on its top)."""
    T_g = grasp_pose(T_obj_est, Z_GRASP, cell.arms[arm].q_cmd, ik)
    T_pre = T_g.copy()
    T_pre[2, 3] += 0.10
    out = move_to(cell, arm, ik, T_pre, 1.5)
    assert out.ok, out
    out = move_line(cell, arm, ik, T_g, 1.0)
    assert not strict or (out.ok and out.joint_error < 0.005), out
    return T_g, cell.close_gripper(arm, BOX_WIDTH)


def test_execute_reaches_trajectory_end(cell, iks):
    cell.reset(0)
    ik = iks["right"]
    q0 = cell.arms["right"].q_cmd.copy()
    q1 = q0 + np.array([0.3, 0.2, -0.2, 0.3, 0.1, -0.2, 0.4])
    traj = np.linspace(q0, q1, 20)
    out = cell.execute("right", traj, duration=1.5)
    assert out.ok and out.joint_error < 1e-3 and out.tracking_error < 0.02, out
    out = cell.execute("right", np.linspace(q1, q0, 40), dt=0.05)       # sampled (planner-timed)
    assert out.ok and abs(out.duration - (39 * 0.05 + 0.2)) < 0.05, out
    assert np.allclose(ik.fk(cell.arms["right"].q()), ik.fk(q0), atol=1e-3)
    with pytest.raises(ValueError):
        cell.execute("right", np.zeros((3, 6)))


def test_grasp_at_estimated_pose_lifts_box(cell, iks, localize_cell):
    cell.reset(1)
    est = localize_cell(cell)["box"]
    z0 = cell.ground_truth_pose("box")[2, 3]
    T_g, state = _approach_and_close(cell, iks["left"], est.pose)
    assert state == "holding" and cell.held["left"] == "box"
    T_up = T_g.copy()
    T_up[2, 3] += 0.10
    assert move_line(cell, "left", iks["left"], T_up, 1.0).ok
    cell.step(100)
    assert cell.ground_truth_pose("box")[2, 3] - z0 > 0.09
    cell.open_gripper("left")
    cell.step(150)
    assert abs(cell.ground_truth_pose("box")[2, 3] - z0) < 0.01     # released: it fell back


@pytest.mark.parametrize("shift, allowed", [((0.09, 0.0, 0.0), {"empty"}),
                                            ((0.0, 0.05, 0.0), {"empty", "mismatch"})])
def test_grasp_fails_when_object_moved_after_localization(cell, iks, localize_cell, shift, allowed):
    cell.reset(2)
    est = localize_cell(cell)["box"]
    cell.move_object("box", shift)             # the world changed after the picture
    _, state = _approach_and_close(cell, iks["left"], est.pose, strict=False)
    assert state in allowed and state != "holding"
    assert cell.held["left"] is None
    cell.open_gripper("left")
