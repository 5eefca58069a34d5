"""What the hands hold, looked at: an object that slid in the fingers (the finger opening does
not change when it slides along them) sits elsewhere in its hand than the grasp the planner
plans with, and every motion that puts it somewhere (an insertion into it, a join, a place) then
misses by that much.

After a failed step the depth camera looks at each held body with what is seated on it: its
points (the picture's instance labels, as for a body looked for after a failure: the
renderer's segmentation stands in for an instance-segmentation network; it gives points, never
a pose) are fitted to their joint box from where the hand's kinematics and the believed grasp
put it (ICP to the box's surface). Where the fit is tight and the box sits farther than
MOVED_M from the belief, the grasp becomes the seen one: the planner re-plans with the object
where it is in the hand (the geometric level chooses the motions for it, or, where none fits,
the level above places it and picks it again). The table's localizer is not asked: it cuts
what stands higher than a body resting on the table.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from setplan_geometry.se3 import T_from_pose, pose_from_T

from .perception import Perception

MOVED_M = 0.006           # a held body seen this far from its grasp has slid in the hand
FIT_RMS_M = 0.002         # a fit this tight (RMS distance of the points to the box) counts
MIN_POINTS = 200          # fewer labelled points: too little of it is seen to tell
ICP_ITERATIONS = 300


def surface_points(p: np.ndarray, half: np.ndarray) -> np.ndarray:
    """The nearest point on the surface of the box [-half, half] to each of `p` (box frame)."""
    q = np.clip(p, -half, half)
    inside = np.all(np.abs(p) < half, axis=1)
    if inside.any():
        gap = half - np.abs(p[inside])
        axis = np.argmin(gap, axis=1)
        rows = np.nonzero(inside)[0]
        q[rows, axis] = np.sign(p[rows, axis]) * half[axis]
    return q


def kabsch(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rigid motion D (4x4) that maps the points `a` onto `b` best (least squares)."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    U, _, Vt = np.linalg.svd((a - ca).T @ (b - cb))
    S = np.eye(3)
    S[2, 2] = np.sign(np.linalg.det(Vt.T @ U.T))
    D = np.eye(4)
    D[:3, :3] = Vt.T @ S @ U.T
    D[:3, 3] = cb - D[:3, :3] @ ca
    return D


def fit_box(points: np.ndarray, size, T0: np.ndarray, iterations: int = ICP_ITERATIONS) -> tuple[np.ndarray, float]:
    """The pose of a box of `size` whose surface `points` (world) lie on, from `T0`, and the
    RMS distance of the points to it."""
    half = np.asarray(size, float) / 2
    T = np.array(T0, float)
    for _ in range(iterations):
        local = (points - T[:3, 3]) @ T[:3, :3]
        D = kabsch(surface_points(local, half), local)
        T = T @ D
        if np.linalg.norm(D[:3, 3]) < 1e-6:
            break
    local = (points - T[:3, 3]) @ T[:3, :3]
    return T, float(np.sqrt(np.mean(np.sum((local - surface_points(local, half)) ** 2, axis=1))))


class HeldLook:
    """Looks at the held bodies and corrects the grasps they slid from (`seen_grasps`)."""

    def __init__(self, cell, perception: Perception, engine) -> None:
        self.cell, self.perception, self.engine = cell, perception, engine
        self.corrections: list[dict] = []

    def seen_grasps(self, geo, phase: str = "recover"):
        """GeoState with the grasp (and pose) of every held body that is seen elsewhere in its hand."""
        look = self.perception
        grasp, poses = dict(geo.grasp), dict(geo.object_pose)
        for arm, h in geo.held.items():
            if not h or h[0] not in look.specs or geo.grasp.get(arm) is None or arm not in self.engine.kin:
                continue
            obj = h[0]
            # the tool frame the grasp is planned in, where the arm's joints put it
            T_tcp = np.asarray(self.engine.kin[arm].fk(np.asarray(geo.arm_q[arm], float)), float)
            believed = T_tcp @ T_from_pose(geo.grasp[arm])
            T = self.seen(geo, obj, believed)
            if T is None or np.linalg.norm(T[:3, 3] - believed[:3, 3]) <= MOVED_M:
                continue
            look.faults.noticed()
            grasp[arm] = pose_from_T(np.linalg.inv(T_tcp) @ T)
            poses[obj] = pose_from_T(T)
            moved = 1000 * float(np.linalg.norm(T[:3, 3] - believed[:3, 3]))
            self.corrections.append({"arm": arm, "object": obj, "moved_mm": round(moved, 1)})
            look.log.events.append(f"{phase}: {obj} sits {moved:.0f} mm from its grasp in the {arm} hand; "
                                   f"planning with the grasp it is seen at")
        return replace(geo, grasp=grasp, object_pose=poses)

    def seen(self, geo, obj: str, believed: np.ndarray) -> np.ndarray | None:
        """Where the held `obj` is (its frame, world), fitted to its points with what sits on it
        as their joint box; None where too little of it is seen or the fit is loose."""
        look = self.perception
        joint = look.assembly(geo, obj)
        size, centre = (look.specs[obj].size, np.zeros(3)) if joint is None else (joint[0].size, joint[1])
        names = {obj} | {c for c in geo.children(obj) if c in look.specs}
        cloud = self.cell.render_static()
        ids = [i for i, n in cloud.label_names.items() if n in names]
        pts = np.asarray(cloud.points, float)[np.isin(cloud.entity_ids, ids)]
        if len(pts) < MIN_POINTS:
            return None
        offset = np.eye(4)
        offset[:3, 3] = centre
        T, rms = fit_box(pts, size, believed @ offset)
        if rms > FIT_RMS_M:
            look.log.events.append(f"held {obj}: its points fit its box loosely ({1000 * rms:.1f} mm RMS); "
                                   f"its grasp is kept")
            return None
        return T @ np.linalg.inv(offset)
