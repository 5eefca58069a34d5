"""Pose regions: a position region times an orientation cone, in a named frame.

An orientation cone {R : angle(R·axis, direction) <= half_angle} says where one body axis
(the tool's z, say) may point. Inclusion of cones with different body axes is decided
exactly: over the first set, R·axis_b sweeps circles of radius angle(axis_a, axis_b) around
the first cone, so its largest angle from direction_b is ∠(d_a, d_b) + α + θ, folded back past π.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from .base import Concept, more_detailed
from .instances import Pose
from .numeric import Ball, Box, angle_between

if TYPE_CHECKING:
    import numpy as np

_EPS = 1e-9


def quat_to_matrix(q: Sequence[float]) -> np.ndarray:
    import numpy as np
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_to_quat(R: np.ndarray) -> tuple[float, float, float, float]:
    import numpy as np
    t = np.trace(R)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = (0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s)
    else:
        i = int(np.argmax(np.diag(R)))
        if i == 0:
            s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
            q = ((R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s)
        elif i == 1:
            s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
            q = ((R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s)
        else:
            s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
            q = ((R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s)
    qa = np.asarray(q) / np.linalg.norm(q)
    return tuple(float(v) for v in qa)


class PoseRegion(Concept):
    """Poses in `frame` whose position lies in `position` (a Box or Ball over R^3) and whose
    body axis `axis` points within `half_angle` radians of `direction`."""

    def __init__(self, base: str, frame: str, position: Box | Ball,
                 axis: Sequence[float] = (0, 0, 1), direction: Sequence[float] = (0, 0, 1),
                 half_angle: float = math.pi) -> None:
        import numpy as np
        if getattr(position, "dim", 3) != 3:
            raise ValueError("PoseRegion: the position region must be 3-dimensional")
        self.base, self.frame, self.position = base, frame, position
        self.axis = tuple(float(v) for v in np.asarray(axis, float) / np.linalg.norm(axis))
        self.direction = tuple(float(v) for v in np.asarray(direction, float) / np.linalg.norm(direction))
        self.half_angle = float(min(max(half_angle, 0.0), math.pi))

    def contains(self, value: Any) -> bool:
        if not isinstance(value, Pose) or value.frame != self.frame:
            return False
        if not self.position.contains(tuple(value.position)):
            return False
        if self.half_angle >= math.pi:
            return True
        import numpy as np
        pointing = quat_to_matrix(value.quaternion) @ np.asarray(self.axis)
        return angle_between(pointing, self.direction) <= self.half_angle + _EPS

    def is_empty_set(self) -> bool:
        return self.position.is_empty_set()

    def finite_elements(self) -> frozenset | None:
        return None

    def _included_in(self, other: Concept) -> bool | None:
        if not isinstance(other, PoseRegion):
            return None if not isinstance(other, (Box, Ball)) else False
        if other.frame != self.frame:
            return False
        if not more_detailed(self.position, _rebased(other.position, self.position.base)):
            return False
        if other.half_angle >= math.pi - _EPS:
            return True
        theta = angle_between(self.axis, other.axis)
        delta = angle_between(self.direction, other.direction)
        # angle(R·axis_a, direction_b) over the first set spans [lo, hi]; around each such
        # R·axis_a, R·axis_b sweeps a circle of radius theta, whose farthest point from
        # direction_b lies min(x + theta, 2π - x - theta) away
        lo = max(0.0, delta - self.half_angle)
        hi = min(math.pi, delta + self.half_angle)
        if hi + theta <= math.pi:
            reach = hi + theta
        elif lo + theta <= math.pi:
            reach = math.pi
        else:
            reach = 2 * math.pi - lo - theta
        return reach <= other.half_angle + _EPS

    def sample(self, rng: np.random.Generator) -> Pose:
        import numpy as np
        position = self.position.sample(rng)
        # a direction within the cone, then a rotation taking `axis` there, then a twist about it
        alpha = rng.uniform(0, self.half_angle)
        phi = rng.uniform(0, 2 * math.pi)
        d = np.asarray(self.direction)
        perp = np.cross(d, [1, 0, 0]) if abs(d[0]) < 0.9 else np.cross(d, [0, 1, 0])
        perp /= np.linalg.norm(perp)
        target = _rotate(d, _rotate(perp, d, phi), alpha)
        R = _rotation_between(np.asarray(self.axis), target)
        R = _axis_angle(target, rng.uniform(0, 2 * math.pi)) @ R
        return Pose(self.frame, tuple(position), matrix_to_quat(R))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, PoseRegion) and (self.base, self.frame, self.position, self.axis,
                                                  self.direction, self.half_angle) == (
            other.base, other.frame, other.position, other.axis, other.direction, other.half_angle)

    def __hash__(self) -> int:
        return hash(("PoseRegion", self.base, self.frame, self.position, self.axis, self.half_angle))

    def __repr__(self) -> str:
        return (f"{self.base}@{self.frame}({self.position!r}, axis {self.axis} within "
                f"{math.degrees(self.half_angle):.1f}° of {self.direction})")


def _rebased(region: Box | Ball, base: str) -> Box | Ball:
    if region.base == base:
        return region
    if isinstance(region, Box):
        return Box(base, region.lo, region.hi)
    return Ball(base, region.center, region.radius)


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    import numpy as np
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    return _axis_angle(axis, angle) @ v


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    import numpy as np
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    v = np.cross(a, b)
    s, c = np.linalg.norm(v), float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        perp = np.cross(a, [1, 0, 0]) if abs(a[0]) < 0.9 else np.cross(a, [0, 1, 0])
        return _axis_angle(perp, math.pi)
    return _axis_angle(v, math.atan2(s, c))
