"""Independent dense re-checker of planned trajectories: pinocchio + coal, pairwise, no margin.

Why a second checker: the planner uses python-fcl, padded convex hulls and a broad phase. This
one uses the Panda's BVH collision meshes through coal, loops over every collision pair that
the SRDF and the trajectory's allowed contacts leave (no broad phase, no padding), and samples
each segment at <= `step` rad per joint. Tests run planner output through it.
"""
from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from setplan_panda.kinematics import ARM_JOINTS, FINGER_JOINTS, FINGER_OPEN, TCP_FRAME, find_panda, prefixed_xml

from .. import layout as L
from .collision import ObjectSpec, WorldSnapshot, default_objects


@dataclass(frozen=True)
class CheckReport:
    ok: bool
    n_configs: int
    reason: str = ""


class TrajectoryChecker:
    """Builds both arms once; per trajectory adds the objects and filters the pairs."""

    def __init__(self, objects: dict[str, ObjectSpec] | None = None) -> None:
        share = find_panda().share
        self.objects = objects or default_objects()
        model, geom = pin.Model(), pin.GeometryModel()
        self.srdf = []
        for arm in L.ARM_NAMES:
            u, s = prefixed_xml(f"{arm}_")
            m = pin.buildModelFromXML(u)
            g = pin.buildGeomFromUrdfString(m, u, pin.GeometryType.COLLISION, package_dirs=[share])
            model, geom = pin.appendModel(model, m, geom, g, 0, pin.SE3(np.eye(3), np.array(L.ARM_BASE_XYZ[arm])))
            self.srdf.append(s)
        self.model, self.arm_geom = model, geom
        self.data = model.createData()
        self.jid = {arm: [model.getJointId(f"{arm}_{n}") for n in ARM_JOINTS] for arm in L.ARM_NAMES}
        self.fid = {arm: [model.getJointId(f"{arm}_{n}") for n in FINGER_JOINTS] for arm in L.ARM_NAMES}
        self.tcp = {arm: model.getFrameId(f"{arm}_{TCP_FRAME}") for arm in L.ARM_NAMES}

    def _q(self, arm_q: dict, finger: dict) -> np.ndarray:
        q = pin.neutral(self.model)
        for arm in L.ARM_NAMES:
            for j, v in zip(self.jid[arm], arm_q[arm]):
                q[self.model.joints[j].idx_q] = v
            for j in self.fid[arm]:
                q[self.model.joints[j].idx_q] = finger.get(arm, FINGER_OPEN)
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
                                                          coal.Box(*self.objects[obj].size)))
                for link in ("hand", "leftfinger", "rightfinger"):
                    allowed = allowed | {frozenset((obj, f"{arm}_panda_{link}"))}
        for name, T in snap.object_T.items():
            if name not in held_names:
                geom.addGeometryObject(pin.GeometryObject(name, 0, 0, pin.SE3(T[:3, :3], T[:3, 3]),
                                                          coal.Box(*self.objects[name].size)))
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
        """Dense re-check of a joint path (K x 7*len(moving)) in the world `snap`."""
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
            for j, arm in enumerate(moving):
                arm_q[arm] = qm[7 * j:7 * j + 7]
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
