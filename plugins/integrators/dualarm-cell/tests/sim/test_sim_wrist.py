"""Wrist-camera refinement of a point-cloud estimate before a grasp (pycolmap PnP on the
box's silhouette corners, detected by colour)."""
import numpy as np
from ik_helper import move_to
from setplan_sim.se3 import make_T, pose_error, rot_z
from setplan_vision.localizer import Estimate, refine_with_wrist
from sim_helpers import object_specs


def _look_at_box(cell, ik, T_box_est, arm="left"):
    """Hand above the estimated box, tilted 25 deg so that two side faces show."""
    a = np.radians(25)
    R = np.diag([1.0, -1.0, -1.0]) @ np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    cam_off = np.array([0.06, 0.0, 0.02 - 0.1034])           # wrist camera in the tcp frame
    target = T_box_est[:3, 3]
    eye = target - R[:, 2] * 0.26                              # camera 26 cm before the box along its axis
    T = make_T(R, eye - R @ cam_off)
    assert move_to(cell, arm, ik, T, 1.5).ok


def test_wrist_refinement_improves_a_rough_estimate(cell, iks, localize_cell):
    cell.reset(1)
    est = localize_cell(cell)["box"]
    spec = next(s for s in object_specs() if s.name == "box")
    _look_at_box(cell, iks["left"], est.pose)
    img = cell.render_wrist("left")
    T_true = cell.ground_truth_pose("box")
    rough = est.pose @ make_T(rot_z(np.radians(2.0)), (0.004, -0.003, 0.0))     # a worse prior
    refined, info = refine_with_wrist(img.rgb, img.K, img.T_world_cam, spec, Estimate(rough, 1.0, 0.0))
    assert info.pose is not None, info
    et, er = pose_error(refined.pose, T_true)
    e0 = pose_error(rough, T_true)
    assert refined.source == "wrist" and info.n_corners >= 4
    assert et < 0.003 and er < np.radians(1.5), (et, np.degrees(er), info)
    assert et < e0[0]
