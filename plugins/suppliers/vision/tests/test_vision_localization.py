"""Point-cloud localization and wrist refinement on synthetic data (no simulator needed)."""
import cv2
import numpy as np
import pytest
from setplan_vision.localizer import Estimate, ObjectSpec, localize, refine_with_wrist
from setplan_vision.pointcloud_localization import box_symmetries, register_box, rot_angle, rot_z, symmetric_pose_error
from setplan_vision.wrist_refinement import box_corners, project

CAM = np.array([0.9, 0.0, 1.05])
TABLE_Z = 0.20


def _T(yaw, p):
    T = np.eye(4)
    T[:3, :3] = rot_z(yaw)
    T[:3, 3] = p
    return T


def _visible_box_points(T, size, rng, step=0.003, noise=0.0005):
    """Surface samples of the faces that face CAM (no bottom), with depth noise."""
    half = np.asarray(size) / 2
    pts = []
    for ax in range(3):
        for sgn in (-1, 1):
            if ax == 2 and sgn < 0:
                continue
            n_w = T[:3, :3][:, ax] * sgn
            c_w = T[:3, 3] + n_w * half[ax]
            if n_w @ (CAM - c_w) <= 0:
                continue
            o = [k for k in range(3) if k != ax]
            g = np.stack(np.meshgrid(*[np.arange(-half[k], half[k] + 1e-9, step) for k in o]), -1).reshape(-1, 2)
            loc = np.zeros((len(g), 3))
            loc[:, o] = g
            loc[:, ax] = sgn * half[ax]
            pts.append(loc @ T[:3, :3].T + T[:3, 3])
    P = np.vstack(pts)
    ray = (P - CAM) / np.linalg.norm(P - CAM, axis=1, keepdims=True)
    return P + ray * rng.normal(0, noise, (len(P), 1))


def _table(rng, n=6000):
    xy = rng.uniform([0.3, -0.45], [0.8, 0.45], (n, 2))
    return np.c_[xy, np.full(n, TABLE_Z) + rng.normal(0, 0.0005, n)]


def test_box_symmetries():
    assert len(box_symmetries((0.1, 0.06, 0.05))) == 4
    assert len(box_symmetries((0.03, 0.03, 0.16))) == 8
    assert len(box_symmetries((0.06, 0.06, 0.06))) == 24


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_register_box_from_partial_view(seed):
    rng = np.random.default_rng(seed)
    size = (0.10, 0.06, 0.05)
    T_true = _T(rng.uniform(-0.1, 0.1), (0.45 + rng.uniform(-0.04, 0.04), 0.2, TABLE_Z + 0.025))
    prior = _T(0.0, (0.45, 0.2, TABLE_Z + 0.025))
    est = register_box(_visible_box_points(T_true, size, rng), size, prior, CAM)
    et, er = symmetric_pose_error(est.pose, T_true, size)
    assert et < 0.003 and er < np.radians(1.0) and est.fitness > 0.9
    assert rot_angle(est.pose[:3, :3], T_true[:3, :3]) < np.radians(1.0)    # symmetry resolved


def test_localize_tells_objects_apart():
    rng = np.random.default_rng(4)
    specs = [ObjectSpec("box", (0.10, 0.06, 0.05)), ObjectSpec("bar", (0.03, 0.03, 0.16))]
    truth = {"box": _T(0.05, (0.47, 0.18, TABLE_Z + 0.025)), "bar": _T(-0.04, (0.41, -0.22, TABLE_Z + 0.08))}
    priors = {"box": _T(0.0, (0.45, 0.20, TABLE_Z + 0.025)), "bar": _T(0.0, (0.40, -0.25, TABLE_Z + 0.08))}
    cloud = np.vstack([_table(rng)] + [_visible_box_points(truth[s.name], s.size, rng) for s in specs])
    est = localize(cloud, specs, priors, bounds=(np.array([0.3, -0.45, 0.19]), np.array([0.8, 0.45, 0.45])),
                   camera_position=CAM)
    for s in specs:
        et = np.linalg.norm(est[s.name].pose[:3, 3] - truth[s.name][:3, 3])
        er = rot_angle(est[s.name].pose[:3, :3], truth[s.name][:3, :3])
        assert et < 0.005 and er < np.radians(2.0), (s.name, et, np.degrees(er))
    with pytest.raises(ValueError):
        localize(cloud, specs)


def _draw_box(T_world_obj, T_world_cam, K, size, color, w=320, h=240):
    """A flat-shaded box drawn with OpenCV: visible faces filled in shades of its colour."""
    img = np.full((h, w, 3), (150, 140, 130), np.uint8)
    T_cw = np.linalg.inv(T_world_cam)
    C = box_corners(size)
    cam_obj = np.linalg.inv(T_world_obj) @ np.r_[T_world_cam[:3, 3], 1]
    half = np.asarray(size) / 2
    for ax in range(3):
        for sgn in (-1, 1):
            if sgn * cam_obj[ax] <= half[ax]:
                continue
            face = [i for i in range(8) if np.sign(C[i, ax]) == sgn]
            uv = project(T_cw, K, C[face] @ T_world_obj[:3, :3].T + T_world_obj[:3, 3])
            hull = cv2.convexHull(uv.astype(np.float32))
            shade = 0.6 + 0.4 * (ax == 2)
            rgb = tuple(int(255 * c * shade) for c in color)
            cv2.fillConvexPoly(img, np.round(hull[:, 0] * 16 - 8).astype(np.int32), rgb, lineType=cv2.LINE_8, shift=4)
    return img


def test_refine_with_wrist_on_a_synthetic_image():
    size, color = (0.10, 0.06, 0.05), (0.10, 0.45, 0.85)
    T_obj = _T(0.3, (0.45, 0.2, TABLE_Z + 0.025))
    K = np.array([[207.8, 0, 160.0], [0, 207.8, 120.0], [0, 0, 1]])
    eye = np.array([0.33, 0.16, 0.44])
    z = T_obj[:3, 3] - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0, 0, 1.0])
    x /= np.linalg.norm(x)
    T_cam = np.eye(4)
    T_cam[:3, :3] = np.stack([x, np.cross(z, x), z], 1)
    T_cam[:3, 3] = eye
    img = _draw_box(T_obj, T_cam, K, size, color)
    rough = T_obj @ _T(np.radians(2.0), (0.004, -0.003, 0.0))
    spec = ObjectSpec("box", size, color)
    est, info = refine_with_wrist(img, K, T_cam, spec, Estimate(rough, 1.0, 0.0))
    assert info.pose is not None, info
    # 6 silhouette corners at ~25 cm, 320x240: the residual is mostly along the viewing ray
    assert np.linalg.norm(est.pose[:3, 3] - T_obj[:3, 3]) < 0.004
    assert rot_angle(est.pose[:3, :3], T_obj[:3, :3]) < np.radians(1.0) < rot_angle(rough[:3, :3], T_obj[:3, :3])
    # nothing of the colour in view: the point-cloud estimate comes back unchanged
    est2, info2 = refine_with_wrist(np.full_like(img, 128), K, T_cam, spec, Estimate(rough, 1.0, 0.0))
    assert info2.pose is None and est2.pose is rough


def test_sparse_side_faces_that_fall_apart_still_belong_to_their_body():
    """A tall box seen from above: a dense top and side faces broken into patches more than a
    DBSCAN radius apart (grazing angle). The patches within the body's footprint join its
    cluster, so the registration sees its height and finds it upright; a separate body next to
    it keeps its own points."""
    from setplan_vision.pointcloud_localization import segment_objects
    rng = np.random.default_rng(3)
    size = (0.10, 0.06, 0.062)
    T = _T(0.0, [0.55, 0.0, TABLE_Z + size[2] / 2])
    g = np.stack(np.meshgrid(np.arange(-0.05, 0.05 + 1e-9, 0.003), np.arange(-0.03, 0.03 + 1e-9, 0.003)), -1).reshape(-1, 2)
    top = np.c_[g + T[:2, 3], np.full(len(g), TABLE_Z + size[2])]
    patches = []
    for x in (-0.04, 0.0, 0.04):                   # 3 x 3 patches on the side facing the camera
        for z in (0.008, 0.026, 0.044):
            pg = np.stack(np.meshgrid(np.arange(0, 0.012, 0.003), np.arange(0, 0.006, 0.002)), -1).reshape(-1, 2)
            patches.append(np.c_[T[0, 3] + x + pg[:, 0], np.full(len(pg), T[1, 3] - 0.03), TABLE_Z + z + pg[:, 1]])
    other = _visible_box_points(_T(0.0, [0.55, 0.16, TABLE_Z + 0.025]), (0.06, 0.06, 0.05), rng)
    cloud = np.vstack([_table(rng), top, *patches, other])
    specs = [ObjectSpec("tall", size), ObjectSpec("other", (0.06, 0.06, 0.05))]
    priors = {"tall": T, "other": _T(0.0, [0.55, 0.16, TABLE_Z + 0.025])}
    parts = segment_objects(cloud, specs, priors)
    assert parts["tall"][:, 2].min() < TABLE_Z + 0.015            # the side patches joined
    assert parts["other"][:, 1].min() > 0.12 and parts["tall"][:, 1].max() < 0.04
    est = register_box(parts["tall"], size, T, CAM)
    err_t, err_r = symmetric_pose_error(est.pose, T, size)
    assert err_t < 0.005 and np.degrees(err_r) < 3


@pytest.mark.parametrize("cloud", [np.zeros((0, 3)), np.zeros((2, 3)), np.full((50, 3), np.nan), "table"],
                         ids=["no-points", "two-points", "nan-points", "only-the-table"])
def test_a_blank_picture_finds_nothing_instead_of_raising(cloud):
    """A depth picture with no points (open3d's RANSAC raises on fewer than 3) is an
    observation that found nothing: no estimate, so the executor looks again or names why."""
    if isinstance(cloud, str):
        cloud = _bare_table()
    spec = ObjectSpec("box", (0.10, 0.06, 0.05))
    assert localize(cloud, [spec], {"box": _T(0.0, [0.5, 0.0, TABLE_Z + 0.025])}) == {}


def _bare_table() -> np.ndarray:
    g = np.stack(np.meshgrid(np.arange(0.2, 0.8, 0.004), np.arange(-0.3, 0.3, 0.004)), -1).reshape(-1, 2)
    return np.column_stack([g, np.full(len(g), TABLE_Z)])


def test_a_picture_cropped_to_nothing_finds_nothing():
    cloud = _bare_table()
    far = (np.array([5.0, 5.0, 5.0]), np.array([6.0, 6.0, 6.0]))
    spec = ObjectSpec("box", (0.10, 0.06, 0.05))
    assert localize(cloud, [spec], {"box": _T(0.0, [0.5, 0.0, TABLE_Z + 0.025])}, far) == {}
