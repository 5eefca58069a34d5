"""Object localization in a depth point cloud (open3d), for objects of any shape.

Pipeline (recipe 06, shaped for several objects resting on one table):
  crop to the workspace -> RANSAC table plane, keep what is above it -> DBSCAN clusters ->
  each object takes the cluster nearest its prior -> points higher than the object are cut
  (e.g. parts sticking out of a tray) -> FPFH + RANSAC global registration against a point
  model sampled from the object's shape (setplan.shapes: a box's, a cylinder's or the
  designer's mesh), plus a hypothesis started from the cluster centroid at the prior's yaw ->
  two-stage point-to-plane ICP -> the best verified hypothesis -> the shape's symmetry
  (a box's half turns, a cylinder's turn about its axis) resolved towards the prior.
Pure numpy/open3d: no simulator here, so it runs on recorded clouds as well.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cache

import numpy as np
import open3d as o3d

from setplan.shapes import BoxShape, CylinderShape, MeshShape, Shape

reg = o3d.pipelines.registration
o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)


@dataclass(frozen=True)
class ObjectSpec:
    """What the localizer knows of an object: its name, its extent (full side lengths about
    its frame) [m], (for the wrist camera) its nominal RGB colour in 0..1, and its shape
    (None: a box of that size)."""

    name: str
    size: tuple[float, float, float]
    color: tuple[float, float, float] | None = None
    shape: Shape | None = None

    @property
    def body(self) -> Shape:
        return self.shape if self.shape is not None else BoxShape(tuple(float(v) for v in self.size))


def _shape(form) -> Shape:
    """A Shape from a Shape or a box's size (the functions below take either)."""
    if isinstance(form, (BoxShape, CylinderShape, MeshShape)):
        return form
    return BoxShape(tuple(float(v) for v in form))


@dataclass
class Estimate:
    """An estimated object pose with the registration's quality (ICP inlier fraction and rmse)."""

    pose: np.ndarray              # 4x4 world <- object
    fitness: float
    rmse: float                   # [m]
    n_points: int = 0
    source: str = "pointcloud"


# ---------------------------------------------------------------------- geometry helpers
def rot_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    R = np.asarray(Ra, float).T @ np.asarray(Rb, float)
    s = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(np.arctan2(s, 0.5 * (np.trace(R) - 1.0)))


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@cache
def box_symmetries(size: tuple[float, float, float], tol: float = 1e-6) -> tuple[np.ndarray, ...]:
    """Proper rotations mapping a box of this size onto itself (4 for distinct sides, 8 for a
    square cross-section, 24 for a cube)."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((-1, 1), repeat=3):
            P = np.zeros((3, 3))
            P[range(3), perm] = signs
            if np.linalg.det(P) > 0 and np.allclose(np.abs(P) @ np.asarray(size), size, atol=tol):
                out.append(P)
    return tuple(out)


def _axis_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two lines (directions up to sign)."""
    return float(np.arccos(min(1.0, abs(float(a @ b)))))


def symmetric_pose_error(T_est: np.ndarray, T_true: np.ndarray, form) -> tuple[float, float]:
    """(translation, rotation) error modulo the shape's symmetries (`form`: a Shape or a box's
    size): a box's half turns, a cylinder's axis (any turn about it, either way up), none of
    a mesh's: the honest error for the shape."""
    shape = _shape(form)
    et = float(np.linalg.norm(T_est[:3, 3] - T_true[:3, 3]))
    if isinstance(shape, CylinderShape):
        return et, _axis_angle(T_est[:3, 2], T_true[:3, 2])
    if isinstance(shape, MeshShape):
        return et, rot_angle(T_est[:3, :3], T_true[:3, :3])
    er = min(rot_angle(T_est[:3, :3] @ S, T_true[:3, :3]) for S in box_symmetries(tuple(shape.size)))
    return et, er


def resolve_symmetry(T: np.ndarray, form, R_ref: np.ndarray) -> np.ndarray:
    """The symmetric equivalent of T whose rotation is closest to R_ref (a cylinder: its axis
    kept, pointing R_ref's way, its x axis R_ref's turned onto the axis' normal plane)."""
    shape = _shape(form)
    out = T.copy()
    if isinstance(shape, MeshShape):
        return out
    if isinstance(shape, CylinderShape):
        z = T[:3, 2] * (1.0 if T[:3, 2] @ R_ref[:, 2] >= 0 else -1.0)
        x = R_ref[:, 0] - (R_ref[:, 0] @ z) * z
        if np.linalg.norm(x) < 1e-6:                     # R_ref's x along the axis: its y will do
            x = R_ref[:, 1] - (R_ref[:, 1] @ z) * z
        x /= np.linalg.norm(x)
        out[:3, :3] = np.column_stack([x, np.cross(z, x), z])
        return out
    S = min(box_symmetries(tuple(shape.size)), key=lambda S: rot_angle(T[:3, :3] @ S, R_ref))
    out[:3, :3] = T[:3, :3] @ S
    return out


# ---------------------------------------------------------------------- segmentation
MIN_PLANE_POINTS = 3          # RANSAC's sample: fewer points (a blank picture) hold no table, no object
def crop(points: np.ndarray, lo, hi) -> np.ndarray:
    """Indices of the points inside an axis-aligned box."""
    return np.where(np.all((points >= lo) & (points <= hi), axis=1))[0]


def remove_plane(points: np.ndarray, distance: float = 0.003, min_height: float = 0.004,
                 seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """RANSAC the dominant (table) plane; return (indices above it by min_height, heights of
    all points above the plane, normal pointing up)."""
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    o3d.utility.random.seed(seed)
    plane, _ = pcd.segment_plane(distance_threshold=distance, ransac_n=3, num_iterations=300)
    n, d = np.array(plane[:3]), plane[3]
    if n[2] < 0:
        n, d = -n, -d
    h = points @ n + d
    return np.where(h > min_height)[0], h


def cluster(points: np.ndarray, eps: float = 0.008, min_points: int = 10, attach: float = 0.015) -> list[np.ndarray]:
    """DBSCAN clusters (indices), largest first. Points DBSCAN calls noise join the nearest
    cluster within `attach`: faces seen at a grazing angle are sparse, and without them a
    slab's registration has only its top face, which leaves it free to slide in its plane."""
    if len(points) == 0:
        return []
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    labels = np.asarray(pcd.cluster_dbscan(eps=eps, min_points=min_points))
    noise = np.where(labels < 0)[0]
    core = np.where(labels >= 0)[0]
    if len(noise) and len(core):
        tree = o3d.geometry.KDTreeFlann(o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points[core])))
        for i in noise:
            k, idx, d2 = tree.search_knn_vector_3d(points[i], 1)
            if k and d2[0] < attach ** 2:
                labels[i] = labels[core[idx[0]]]
    out = [np.where(labels == k)[0] for k in range(labels.max() + 1)]
    return sorted(out, key=len, reverse=True)


# ---------------------------------------------------------------------- registration
def shape_mesh(shape: Shape) -> o3d.geometry.TriangleMesh:
    """The open3d surface of a shape about its part frame (setplan.shapes' conventions)."""
    if isinstance(shape, BoxShape):
        mesh = o3d.geometry.TriangleMesh.create_box(*shape.size)
        mesh.translate(-np.asarray(shape.size, float) / 2)
    elif isinstance(shape, CylinderShape):         # open3d's cylinder: along z, centred
        mesh = o3d.geometry.TriangleMesh.create_cylinder(float(shape.radius), float(shape.length), 48, 4)
    elif isinstance(shape, MeshShape):
        v, f = shape.triangles()
        mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(np.asarray(v, float)),
                                         o3d.utility.Vector3iVector(np.asarray(f, np.int32)))
    else:
        raise TypeError(f"unknown shape {type(shape).__name__}")
    return mesh


@cache
def _model(shape: Shape, voxel: float):
    """Point model sampled from the shape's surface (object frame = its part frame), with
    FPFH at voxel size."""
    mesh = shape_mesh(shape)
    o3d.utility.random.seed(0)
    dense = mesh.sample_points_uniformly(number_of_points=20000, use_triangle_normal=True)
    down = dense.voxel_down_sample(voxel)
    fpfh = reg.compute_fpfh_feature(down, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100))
    return dense, down, fpfh


def voxel_for(size) -> float:
    """Voxel size: 4 mm, finer for thin objects so that their sides keep a few points."""
    return float(min(0.004, max(0.002, min(size) / 3)))


def register_box(points: np.ndarray, size, prior: np.ndarray | None = None,
                 camera_position=None, attempts: int = 3, seed: int = 0) -> Estimate:
    """Pose of a box of `size` from its (partial) surface points (`register` of a BoxShape)."""
    return register(points, BoxShape(tuple(float(s) for s in size)), prior, camera_position, attempts, seed)


def register(points: np.ndarray, form, prior: np.ndarray | None = None,
             camera_position=None, attempts: int = 3, seed: int = 0) -> Estimate:
    """Pose of an object of shape `form` (a Shape or a box's size) from its (partial) surface
    points, against a point model sampled from the shape.

    Hypotheses: FPFH+RANSAC `attempts` times, and one from the centroid at the prior's yaw.
    Each is refined by point-to-plane ICP (coarse then fine); the best fine fitness wins
    among those consistent with the prior (within 10 cm and 30 deg once the shape's
    symmetry is resolved towards it, when given)."""
    shape = _shape(form)
    voxel = voxel_for(shape.extent)
    dense, model_down, model_fpfh = _model(shape, voxel)
    src = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, float)))
    src = src.voxel_down_sample(voxel)
    src.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2.5 * voxel, max_nn=30))
    if camera_position is not None:
        src.orient_normals_towards_camera_location(np.asarray(camera_position, float))
    inits = []
    if len(src.points) >= 10:
        fpfh = reg.compute_fpfh_feature(src, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100))
        o3d.utility.random.seed(seed)
        for _ in range(attempts):
            g = reg.registration_ransac_based_on_feature_matching(
                src, model_down, fpfh, model_fpfh, True, 1.5 * voxel,
                reg.TransformationEstimationPointToPoint(False), 3,
                [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9),
                 reg.CorrespondenceCheckerBasedOnDistance(1.5 * voxel)],
                reg.RANSACConvergenceCriteria(50000, 0.999))
            inits.append(("ransac", g.transformation))
    if prior is not None:
        # centroid of the visible points is biased towards the camera: the ICP removes that
        T0 = np.eye(4)
        T0[:3, :3] = prior[:3, :3]
        T0[:3, 3] = np.asarray(src.get_center())
        inits.append(("centroid", np.linalg.inv(T0)))
    best = None
    for kind, init in inits:
        icp = reg.registration_icp(src, dense, 3 * voxel, init, reg.TransformationEstimationPointToPlane(),
                                   reg.ICPConvergenceCriteria(max_iteration=40))
        icp = reg.registration_icp(src, dense, 0.75 * voxel, icp.transformation,
                                   reg.TransformationEstimationPointToPlane(),
                                   reg.ICPConvergenceCriteria(max_iteration=40))
        T = np.linalg.inv(icp.transformation)            # source = world, target = object frame
        if prior is not None:
            T = resolve_symmetry(T, shape, prior[:3, :3])
            consistent = (np.linalg.norm(T[:3, 3] - prior[:3, 3]) < 0.10
                          and rot_angle(T[:3, :3], prior[:3, :3]) < np.radians(30))
        else:
            consistent = True
        key = (consistent, round(icp.fitness, 3), -icp.inlier_rmse)
        if best is None or key > best[0]:
            best = (key, Estimate(T, float(icp.fitness), float(icp.inlier_rmse), len(src.points), kind))
    if best is None:
        raise ValueError("too few points to register")
    return best[1]


# ---------------------------------------------------------------------- several objects
def segment_objects(points: np.ndarray, specs: list[ObjectSpec], priors: dict[str, np.ndarray],
                    bounds=None) -> dict[str, np.ndarray]:
    """{name: its points}: crop, remove the table plane, cluster, give each object the free
    cluster nearest (in xy) to its prior, then the fragments that lie within its footprint
    around that cluster, and cut points higher than the object stands.

    Fragments: a box's side faces, seen at a grazing angle, are sparse and fall apart into
    small clusters of their own; without them a tall body's registration has little more than
    its top face and may fit it as a side (a lidded box then comes out lying down)."""
    pts = np.asarray(points, float).reshape(-1, 3)
    pts = pts[crop(pts, *bounds)] if bounds is not None else pts[np.isfinite(pts).all(axis=1)]
    if len(pts) < MIN_PLANE_POINTS:        # a blank picture (or nothing in the workspace): none found
        return {}
    above, height = remove_plane(pts)
    pts_above, h_above = pts[above], height[above]
    clusters = cluster(pts_above)
    cents = [pts_above[c, :2].mean(0) for c in clusters]
    taken: set[int] = set()
    seeds: dict[str, int] = {}
    order = sorted(specs, key=lambda s: -np.prod(s.size))     # big objects choose first
    for spec in order:
        ref = priors[spec.name][:2, 3]
        free = [k for k in range(len(clusters)) if k not in taken]
        if not free:
            break
        k = min(free, key=lambda k: np.linalg.norm(cents[k] - ref))
        taken.add(k)
        seeds[spec.name] = k
    members = {name: [k] for name, k in seeds.items()}
    reach = {s.name: float(np.hypot(s.size[0], s.size[1])) / 2 for s in specs}
    for k in range(len(clusters)):
        if k in taken:
            continue
        far = {name: float(np.linalg.norm(pts_above[clusters[k], :2] - cents[seed], axis=1).max())
               for name, seed in seeds.items()}
        inside = [name for name, d in far.items() if d <= reach[name]]
        if inside:
            members[min(inside, key=far.get)].append(k)
    out = {}
    for spec in order:
        if spec.name not in members:
            continue
        idx = np.concatenate([clusters[k] for k in members[spec.name]])
        keep = h_above[idx] < spec.size[2] + 0.003          # resting upright: nothing above its top
        out[spec.name] = pts_above[idx[keep]]
    return out
