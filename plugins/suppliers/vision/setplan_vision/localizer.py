"""Object localization for the planner: depth-cloud registration, then optional wrist-camera
refinement before a grasp. The planner only ever sees these estimates, never the simulator's
ground truth."""
from __future__ import annotations

import time

import numpy as np

from setplan.shapes import BoxShape

from .pointcloud_localization import Estimate, ObjectSpec, register, segment_objects
from .wrist_refinement import WristRefinement, refine_box_pose

__all__ = ["Estimate", "ObjectSpec", "WristRefinement", "localize", "refine_with_wrist"]


def localize(cloud: np.ndarray, object_specs: list[ObjectSpec], prior_poses: dict[str, np.ndarray] | None = None,
             bounds=None, camera_position=None) -> dict[str, Estimate]:
    """{name: Estimate} for every object whose cluster was found; none for a picture without
    points (a blank or failed depth image is an observation that found nothing, not an error).

    cloud: (N, 3) world points of the depth camera. prior_poses: rough poses (the nominal
    layout) that pick each object's cluster and resolve box symmetries; required here because
    the objects are told apart by where they should be, not by what they look like; each is
    registered against a model sampled from its shape (ObjectSpec.body). bounds:
    (lo, hi) crop of the workspace. camera_position orients the normals."""
    if prior_poses is None:
        raise ValueError("prior_poses are needed to tell the objects apart")
    t0 = time.perf_counter()
    parts = segment_objects(cloud, object_specs, prior_poses, bounds)
    out = {}
    for spec in object_specs:
        pts = parts.get(spec.name)
        if pts is None or len(pts) < 10:
            continue
        out[spec.name] = register(pts, spec.body, prior_poses[spec.name], camera_position)
    localize.last_time = time.perf_counter() - t0
    return out


def refine_with_wrist(rgb: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray, spec: ObjectSpec,
                      estimate: Estimate) -> tuple[Estimate, WristRefinement]:
    """Refine `estimate` from a wrist image (colour silhouette corners + PnP). On failure the
    point-cloud estimate is returned unchanged, with the reason in the refinement record."""
    if spec.color is None:
        raise ValueError(f"{spec.name}: the wrist refinement needs the object's colour")
    if not isinstance(spec.body, BoxShape):
        return estimate, WristRefinement(None, 0, float("nan"), f"the corner refinement needs a box, "
                                                                f"{spec.name} is a {type(spec.body).__name__}")
    r = refine_box_pose(rgb, K, T_world_cam, spec.size, spec.color, estimate.pose)
    if r.pose is None:
        return estimate, r
    return Estimate(r.pose, estimate.fitness, estimate.rmse, r.n_corners, "wrist"), r
