"""SE(3) helpers of the simulation: SAPIEN poses and camera orientations (SAPIEN imported
lazily, so the rest is testable alone); 4x4 helpers are the geometry engine's."""
from __future__ import annotations

import numpy as np
from setplan_geometry.se3 import make_T, pose_error, rot_angle, rot_z  # noqa: F401  (one set of SE(3) helpers)


def quat_wxyz(R: np.ndarray) -> np.ndarray:
    """Rotation matrix -> unit quaternion (w, x, y, z), SAPIEN's order (Shepperd's method:
    stable near 180 deg, where sign-copying shortcuts pick the wrong axis)."""
    R = np.asarray(R, float)
    tr = np.trace(R)
    i = int(np.argmax([tr, R[0, 0], R[1, 1], R[2, 2]]))
    if i == 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif i == 1:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif i == 2:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    q = q / np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def look_at_R(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Rotation of a SAPIEN camera entity (+x forward, +y left, +z up) at eye looking at target."""
    f = np.asarray(target, float) - np.asarray(eye, float)
    f /= np.linalg.norm(f)
    left = np.cross(np.asarray(up, float), f)
    left /= np.linalg.norm(left)
    return np.stack([f, left, np.cross(f, left)], axis=1)


def to_pose(T: np.ndarray):
    """4x4 -> sapien.Pose (sapien imported lazily: the caller already set up Vulkan)."""
    import sapien
    return sapien.Pose(np.asarray(T[:3, 3], float), quat_wxyz(T[:3, :3]))


def from_pose(pose) -> np.ndarray:
    return np.asarray(pose.to_transformation_matrix(), float)
