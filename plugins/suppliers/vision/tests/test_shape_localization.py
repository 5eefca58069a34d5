"""Localization by shape: the point model is sampled from the object's shape (a cylinder, a
mesh file), and the pose error counts only what the shape's symmetry leaves (synthetic clouds)."""
import numpy as np
import pytest
from setplan_vision.localizer import ObjectSpec, localize
from setplan_vision.pointcloud_localization import (
    register,
    resolve_symmetry,
    rot_angle,
    rot_z,
    shape_mesh,
    symmetric_pose_error,
)

from setplan.shapes import BoxShape, CylinderShape, MeshShape

CAM = np.array([0.9, 0.0, 1.05])
TABLE_Z = 0.20
POST = CylinderShape(0.02, 0.06)
WEDGE_OBJ = "v 0 0 0\nv 0.1 0 0\nv 0.1 0.05 0\nv 0 0.05 0\nv 0 0 0.04\nv 0 0.05 0.04\n" \
            "f 1 4 3 2\nf 1 2 5\nf 4 6 3\nf 1 5 6 4\nf 2 3 6 5\n"


def _T(yaw, p):
    T = np.eye(4)
    T[:3, :3] = rot_z(yaw)
    T[:3, 3] = p
    return T


def _visible(shape, T, rng, n=6000, noise=0.0005):
    """Surface samples of the shape at T that face CAM and lie above the table, with depth noise."""
    pcd = shape_mesh(shape).sample_points_uniformly(number_of_points=n, use_triangle_normal=True)
    P = np.asarray(pcd.points) @ T[:3, :3].T + T[:3, 3]
    N = np.asarray(pcd.normals) @ T[:3, :3].T
    keep = (np.einsum("ij,ij->i", N, CAM - P) > 0) & (P[:, 2] > TABLE_Z + 0.001)
    P = P[keep]
    ray = (P - CAM) / np.linalg.norm(P - CAM, axis=1, keepdims=True)
    return P + ray * rng.normal(0, noise, (len(P), 1))


def test_a_cylinder_is_symmetric_about_its_axis_and_end_over_end():
    T = _T(0.3, (0.5, 0.0, 0.23))
    spun = T.copy()
    spun[:3, :3] = T[:3, :3] @ rot_z(1.2)
    assert symmetric_pose_error(spun, T, POST)[1] == pytest.approx(0.0, abs=1e-9)
    assert symmetric_pose_error(spun, T, BoxShape((0.04, 0.04, 0.06)))[1] > 0.3      # a box is not
    flipped = T.copy()
    flipped[:3, :3] = T[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    assert symmetric_pose_error(flipped, T, POST)[1] == pytest.approx(0.0, abs=1e-9)
    resolved = resolve_symmetry(flipped, POST, T[:3, :3])
    assert rot_angle(resolved[:3, :3], T[:3, :3]) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("seed", [0, 1])
def test_a_cylinder_is_registered_against_its_own_model(seed):
    rng = np.random.default_rng(seed)
    T_true = _T(rng.uniform(-0.5, 0.5), (0.5 + rng.uniform(-0.02, 0.02), 0.1, TABLE_Z + POST.length / 2))
    prior = _T(0.0, (0.51, 0.11, TABLE_Z + POST.length / 2))
    est = register(_visible(POST, T_true, rng), POST, prior, CAM)
    et, er = symmetric_pose_error(est.pose, T_true, POST)
    assert et < 0.002 and er < np.radians(2.0) and est.fitness > 0.9
    assert rot_angle(est.pose[:3, :3], prior[:3, :3]) < np.radians(2.0)      # the spin taken from the prior


def test_a_mesh_part_is_told_from_a_box_and_localized(tmp_path):
    (tmp_path / "wedge.obj").write_text(WEDGE_OBJ)
    wedge = MeshShape(str(tmp_path / "wedge.obj"))
    rng = np.random.default_rng(3)
    truth = {"wedge": _T(np.pi + 0.2, (0.45, 0.15, TABLE_Z + 0.02)), "post": _T(0.0, (0.50, -0.15, TABLE_Z + 0.03))}
    priors = {n: _T(np.pi + 0.15 if n == "wedge" else 0.0, T[:3, 3] + (0.01, -0.01, 0.0)) for n, T in truth.items()}
    table = np.c_[rng.uniform([0.3, -0.45], [0.8, 0.45], (6000, 2)), np.full(6000, TABLE_Z)]
    specs = [ObjectSpec("wedge", wedge.extent, shape=wedge), ObjectSpec("post", POST.extent, shape=POST)]
    cloud = np.vstack([table] + [_visible(s.shape, truth[s.name], rng) for s in specs])
    est = localize(cloud, specs, priors, bounds=(np.array([0.3, -0.45, 0.19]), np.array([0.8, 0.45, 0.45])),
                   camera_position=CAM)
    for s in specs:
        et, er = symmetric_pose_error(est[s.name].pose, truth[s.name], s.shape)
        assert et < 0.004 and er < np.radians(3.0), (s.name, et, np.degrees(er))
