"""The simulated cell: seeded placement, resting objects, cameras, GIF frames."""
import numpy as np
from setplan_dualarm_cell import layout as L
from setplan_sim.camera import StaticCloud, WristImage


def test_placement_is_seeded_and_on_the_table(cell):
    cell.reset(5)
    a = {n: cell.ground_truth_pose(n) for n in cell.objects}
    cell.reset(6)
    b = {n: cell.ground_truth_pose(n) for n in cell.objects}
    cell.reset(5)
    for n in cell.objects:
        T = cell.ground_truth_pose(n)
        assert np.allclose(T[:3, 3], a[n][:3, 3], atol=1e-4)           # same seed, same cell
        assert np.linalg.norm(T[:2, 3] - b[n][:2, 3]) > 1e-3             # other seed, other cell
        assert abs(T[2, 3] - L.NOMINAL[n].xyz[2]) < 2e-3                 # resting on the table
        assert T[2, 2] > 0.999                                            # upright


def test_static_cloud_sees_every_object(cell):
    cell.reset(0)
    cloud = cell.render_static()
    assert isinstance(cloud, StaticCloud) and cloud.points.shape[1] == 3
    ids = {i for i, n in cloud.label_names.items() if n in cell.objects}
    seen = {cloud.label_names[i] for i in np.unique(cloud.entity_ids) if i in ids}
    assert seen == set(cell.objects)
    box = cloud.points[cloud.entity_ids == cell.objects["box"].per_scene_id]
    T = cell.ground_truth_pose("box")
    local = (box - T[:3, 3]) @ T[:3, :3]
    assert len(box) > 200 and (np.abs(local) - np.array(L.BOX_SIZE) / 2).max() < 0.004   # 0.5 mm noise


def test_wrist_camera_pose_and_projection(cell, iks):
    """K and the OpenCV pose from render_wrist project the world where the renderer drew it:
    the box centre lands inside the box's pixels (segmentation: evaluation only)."""
    from ik_helper import move_to
    from setplan_sim.se3 import make_T
    cell.reset(0)
    T_box = cell.ground_truth_pose("box")
    T_tcp = make_T(np.diag([1.0, -1.0, -1.0]), T_box[:3, 3] + [-0.06, 0.0, 0.12])
    assert move_to(cell, "left", iks["left"], T_tcp, 1.2).ok
    img = cell.render_wrist("left")
    assert isinstance(img, WristImage) and img.rgb.shape == (img.height, img.width, 3)
    T_cam_world = np.linalg.inv(img.T_world_cam)
    pc = T_cam_world[:3, :3] @ T_box[:3, 3] + T_cam_world[:3, 3]
    assert pc[2] > 0.05
    u, v = pc[:2] / pc[2] * [img.K[0, 0], img.K[1, 1]] + img.K[:2, 2]
    seg = cell.wrist_segmentation("left")
    assert seg[int(v), int(u)] == cell.objects["box"].per_scene_id
    assert np.linalg.norm(img.T_world_cam[:3, 3] - cell.arms["left"].hand_T()[:3, 3]) < 0.1


def test_gif_frames_are_recorded(cell, tmp_path):
    cell.reset(0)
    cell.start_recording(fps=10)
    q = cell.arms["left"].q_cmd
    cell.execute("left", [q + [0.2, 0, 0, 0, 0, 0, 0]], duration=0.5)
    frames = cell.stop_recording()
    assert 5 <= len(frames) <= 9 and frames[0].shape[0] <= 240 and frames[0].shape[1] <= 320
    path = cell.save_gif(str(tmp_path / "exec.gif"))
    import imageio.v2 as imageio
    assert len(imageio.mimread(path)) == len(frames)


def test_physics_is_fast(cell):
    import time
    t0 = time.perf_counter()
    cell.step(250)
    assert (time.perf_counter() - t0) / 250 < 0.002


def test_the_scene_starts_in_the_world_the_planner_sampled(cell):
    from setplan_dualarm_cell.operators_l2 import world_instance
    from setplan_panda.model import arm_model
    from setplan_sim.executor import planned_world
    world = world_instance(8, noise=0.05, seed=3, arm=arm_model())
    planned = planned_world(world)
    cell.reset(0, initial=planned)
    for n in cell.objects:
        T = cell.ground_truth_pose(n)
        assert np.linalg.norm(T[:3, 3] - planned[n][:3, 3]) < 2e-3, n          # settled where planned
    cell.reset(0)                       # without poses: its own seeded draw again
    assert np.linalg.norm(cell.ground_truth_pose("box")[:2, 3] - planned["box"][:2, 3]) > 1e-3
