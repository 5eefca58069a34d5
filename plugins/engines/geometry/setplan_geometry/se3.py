"""SE(3) helpers shared by the engines: 4x4 transforms, (xyz, wxyz) poses, pose errors."""
from __future__ import annotations

import numpy as np
import pinocchio as pin

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]   # xyz, quat wxyz


def make_T(R: np.ndarray | None = None, p=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 homogeneous transform."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def rot_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """Geodesic angle between two rotations (atan2 form: precise for small angles)."""
    R = np.asarray(Ra, float).T @ np.asarray(Rb, float)
    s = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    c = 0.5 * (np.trace(R) - 1.0)
    return float(np.arctan2(s, c))


def pose_error(Ta: np.ndarray, Tb: np.ndarray) -> tuple[float, float]:
    """(position error [m], rotation angle [rad])."""
    return float(np.linalg.norm(Ta[:3, 3] - Tb[:3, 3])), rot_angle(Ta[:3, :3], Tb[:3, :3])


def T_from_pose(p: Pose) -> np.ndarray:
    (x, y, z), (w, qx, qy, qz) = p
    return make_T(pin.Quaternion(w, qx, qy, qz).normalized().toRotationMatrix(), (x, y, z))


def pose_from_T(T: np.ndarray) -> Pose:
    q = pin.Quaternion(np.asarray(T[:3, :3], float))
    q.normalize()
    return (tuple(float(v) for v in T[:3, 3]), (float(q.w), float(q.x), float(q.y), float(q.z)))
