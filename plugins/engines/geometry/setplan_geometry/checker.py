"""Independent dense re-checker of planned trajectories: pinocchio + coal, pairwise, no margin.

Why a second checker: the planner uses python-fcl, padded convex hulls and a broad phase. This
one uses the arms' BVH collision meshes through coal, loops over every collision pair that
the SRDFs and the trajectory's allowed contacts leave (no broad phase, no padding), and samples
each segment at <= `step` rad per joint. Tests run planner output through it.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .arms import ArmMount
from .shapes import coal_geometry
from .world import ObjectSpec, WorldSnapshot


@dataclass(frozen=True)
class CheckReport:
    ok: bool
    n_configs: int
    reason: str = ""


class TrajectoryChecker:
    """Builds the arms once; per trajectory adds the objects and filters the pairs."""

    def __init__(self, arms: Sequence[ArmMount], objects: dict[str, ObjectSpec]) -> None:
        self.objects = dict(objects)
        self.mounts = {a.name: a for a in arms}
        model, geom = pin.Model(), pin.GeometryModel()
        self.srdf = []
        for a in arms:
            u, s = a.spec.prefixed(a.prefix)
            m = pin.buildModelFromXML(u)
            g = pin.buildGeomFromUrdfString(m, u, pin.GeometryType.COLLISION, package_dirs=[a.spec.package_dir])
            model, geom = pin.appendModel(model, m, geom, g, 0, pin.SE3(a.T_base[:3, :3], a.T_base[:3, 3]))
            self.srdf.append(s)
        self.model, self.arm_geom = model, geom
        self.data = model.createData()
        self.jid = {a.name: [model.getJointId(a.prefix + n) for n in a.spec.arm_joints] for a in arms}
        self.fid = {a.name: [model.getJointId(a.prefix + n) for n in a.spec.finger_joints] for a in arms}
        self.tcp = {a.name: model.getFrameId(a.prefix + a.spec.tcp_frame) for a in arms}

    def _q(self, arm_q: dict, finger: dict) -> np.ndarray:
        q = pin.neutral(self.model)
        for arm, a in self.mounts.items():
            for j, v in zip(self.jid[arm], arm_q[arm]):
                q[self.model.joints[j].idx_q] = v
            for j in self.fid[arm]:
                q[self.model.joints[j].idx_q] = finger.get(arm, a.spec.finger_open)
        return q

    def _build(self, snap: WorldSnapshot, moving: tuple[str, ...], allowed: set[frozenset[str]]):
        geom = self.arm_geom.copy()
        held_names = set()
        for arm, lst in snap.held.items():
            f = self.tcp[arm]
            fr = self.model.frames[f]
            for obj, T_tcp in lst:
                held_names.add(obj)
                M = fr.placement * pin.SE3(T_tcp[:3, :3], T_tcp[:3, 3])
                geom.addGeometryObject(pin.GeometryObject(obj, fr.parentJoint, f, M,
                                                          coal_geometry(self.objects[obj].body)))
                for link in self.mounts[arm].spec.gripper_links:
                    allowed = allowed | {frozenset((obj, self.mounts[arm].prefix + link))}
        for name, T in snap.object_T.items():
            if name not in held_names:
                geom.addGeometryObject(pin.GeometryObject(name, 0, 0, pin.SE3(T[:3, :3], T[:3, 3]),
                                                          coal_geometry(self.objects[name].body)))
        geom.addAllCollisionPairs()
        for s in self.srdf:
            pin.removeCollisionPairsFromXML(self.model, geom, s)
        moving_joints = {j for arm in moving for j in self.jid[arm] + self.fid[arm]}
        # a body moves if its parent joint is (a descendant of) a moving arm joint
        moves = []
        for go in geom.geometryObjects:
            j = go.parentJoint
            m = False
            while j > 0:
                if j in moving_joints:
                    m = True
                    break
                j = self.model.parents[j]
            moves.append(m)
        keys = [go.name if go.name in self.objects else go.name.rsplit("_", 1)[0] for go in geom.geometryObjects]
        # copy the indices first: the bound vector hands out references that shift on removal
        for a, b in [(cp.first, cp.second) for cp in geom.collisionPairs]:
            if (not moves[a] and not moves[b]) or frozenset((keys[a], keys[b])) in allowed or keys[a] == keys[b]:
                geom.removeCollisionPair(pin.CollisionPair(a, b))
        return geom, keys

    def check(self, snap: WorldSnapshot, moving: tuple[str, ...], q_path: np.ndarray,
              allowed=(), step: float = 0.005) -> CheckReport:
        """Dense re-check of a joint path (K x joints of the moving arms) in the world `snap`."""
        allowed = {frozenset(p) for p in allowed}
        geom, keys = self._build(snap, tuple(moving), allowed)
        gdata = pin.GeometryData(geom)
        lo, hi = self.model.lowerPositionLimit, self.model.upperPositionLimit
        q_path = np.atleast_2d(np.asarray(q_path, float))
        samples = []
        for i in range(len(q_path) - 1):
            a, b = q_path[i], q_path[i + 1]
            k = max(1, int(np.ceil(np.abs(b - a).max() / step)))
            samples += [(i, t, a + t * (b - a)) for t in np.arange(k) / k]
        samples.append((len(q_path) - 1, 0.0, q_path[-1]))
        n = 0
        for i, t, qm in samples:
            arm_q = {arm: np.asarray(v, float) for arm, v in snap.arm_q.items()}
            k = 0
            for arm in moving:
                d = len(self.jid[arm])
                arm_q[arm] = qm[k:k + d]
                k += d
            q = self._q(arm_q, snap.finger)
            n += 1
            for arm in moving:
                idx = [self.model.joints[j].idx_q for j in self.jid[arm]]
                if np.any(q[idx] < lo[idx] - 1e-9) or np.any(q[idx] > hi[idx] + 1e-9):
                    return CheckReport(False, n, f"joint limits violated at waypoint {i}")
            if pin.computeCollisions(self.model, self.data, geom, gdata, q, False):
                hits = [(keys[cp.first], keys[cp.second]) for k_, cp in enumerate(geom.collisionPairs)
                        if gdata.collisionResults[k_].isCollision()]
                return CheckReport(False, n, f"collision at waypoint {i}+{t:.3f}: {hits[:4]}")
        return CheckReport(True, n)
