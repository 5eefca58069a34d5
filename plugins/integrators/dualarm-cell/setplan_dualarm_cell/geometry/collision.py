"""python-fcl collision world of the cell: two Pandas link by link, table, magazine, objects.

Why this shape: the planner calls `Scene.valid(q)` thousands of times per query, so the
bodies are sorted once per query into fcl managers whose cross pairs need no filtering (SRDF
pairs, grasp and support exceptions are known up front). Only mixed group pairs fall back to a
short explicit pair loop. Every body is padded by margin/2 (arm meshes radially, boxes exactly),
so any two bodies keep about `margin` apart while planning. Held objects are attached to their
gripper's tcp and move with it.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Iterable

import coal
import fcl
import numpy as np
import pinocchio as pin

from setplan_panda.kinematics import ARM_JOINTS, FINGER_JOINTS, FINGER_OPEN, TCP_FRAME, find_panda, prefixed_xml

from .. import layout as L

# link groups of one Panda; pairs inside a group are adjacent or SRDF-disabled
LINK_GROUPS = {"prox": ("link1", "link2"), "mid": ("link3", "link4"), "dist": ("link5", "link6", "link7"),
               "grip": ("hand", "leftfinger", "rightfinger")}
GRIPPER_LINKS = LINK_GROUPS["grip"]


def gripper(arm: str) -> tuple[str, ...]:
    """Link keys of an arm's hand and fingers (used in allowed-contact pairs)."""
    return tuple(f"{arm}_panda_{n}" for n in GRIPPER_LINKS)


def _T_to_fcl(T: np.ndarray) -> fcl.Transform:
    return fcl.Transform(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def _convex(vertices: np.ndarray, tris: np.ndarray, pad: float) -> fcl.Convex:
    """fcl solid from a convex hull mesh, pushed out radially by `pad` (approximate inflation)."""
    c = vertices.mean(axis=0)
    d = vertices - c
    n = np.linalg.norm(d, axis=1, keepdims=True)
    v = vertices + pad * d / np.maximum(n, 1e-9)
    faces = np.hstack([np.full((len(tris), 1), 3), tris]).ravel().astype(int)
    return fcl.Convex(v, len(tris), faces)


@dataclass
class ArmBody:
    """One collision geometry of an arm: its link key, pinocchio parent joint and placement."""

    name: str
    link: str
    arm: str
    group: str
    geom_index: int
    shape: fcl.CollisionGeometry


@dataclass(frozen=True)
class ObjectSpec:
    """A box-shaped object of the cell (full side lengths)."""

    name: str
    size: tuple[float, float, float]


def default_objects(n_screws: int = 4) -> dict[str, ObjectSpec]:
    """The cell's movable objects (box, lid, screwdriver, screws) and fixtures."""
    objs = {"box": ObjectSpec("box", L.BOX_SIZE), "lid": ObjectSpec("lid", L.LID_SIZE),
            "screwdriver": ObjectSpec("screwdriver", L.SCREWDRIVER_SIZE),
            "magazine": ObjectSpec("magazine", L.MAGAZINE_SIZE), "table": ObjectSpec("table", L.TABLE_SIZE)}
    for i in range(n_screws):
        objs[f"screw_{i}"] = ObjectSpec(f"screw_{i}", L.SCREW_SIZE)
    return objs


class DualArmModel:
    """Both Pandas in one pinocchio model (prefixed names, mounted at their bases) plus their
    collision geometry. Shared by the fcl world (planning) and, built separately, the checker."""

    def __init__(self) -> None:
        asset = find_panda()
        model, geom = pin.Model(), pin.GeometryModel()
        self.srdf: dict[str, str] = {}
        for arm in L.ARM_NAMES:
            u, s = prefixed_xml(f"{arm}_")
            m = pin.buildModelFromXML(u)
            g = pin.buildGeomFromUrdfString(m, u, pin.GeometryType.COLLISION, package_dirs=[asset.share])
            model, geom = pin.appendModel(model, m, geom, g, 0, pin.SE3(np.eye(3), np.array(L.ARM_BASE_XYZ[arm])))
            self.srdf[arm] = s
        self.model, self.geom = model, geom
        self.data = model.createData()
        self.idx_q = {arm: np.array([model.joints[model.getJointId(f"{arm}_{n}")].idx_q for n in ARM_JOINTS])
                      for arm in L.ARM_NAMES}
        self.idx_f = {arm: np.array([model.joints[model.getJointId(f"{arm}_{n}")].idx_q for n in FINGER_JOINTS])
                      for arm in L.ARM_NAMES}
        self.tcp = {arm: model.getFrameId(f"{arm}_{TCP_FRAME}") for arm in L.ARM_NAMES}
        self.disabled = self._srdf_pairs()

    def _srdf_pairs(self) -> set[frozenset[str]]:
        out: set[frozenset[str]] = set()
        for s in self.srdf.values():
            for e in ET.fromstring(s).iter("disable_collisions"):
                out.add(frozenset((e.get("link1"), e.get("link2"))))
        return out

    def full_q(self, arm_q: dict[str, Iterable[float]], finger: dict[str, float] | None = None) -> np.ndarray:
        q = pin.neutral(self.model)
        for arm, v in arm_q.items():
            q[self.idx_q[arm]] = np.asarray(v, float)
            q[self.idx_f[arm]] = (finger or {}).get(arm, FINGER_OPEN)
        return q

    def tcp_pose(self, arm: str, q7) -> np.ndarray:
        q = self.full_q({arm: q7})
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.tcp[arm]].homogeneous.copy()


def link_key(geom_name: str) -> str:
    """'left_panda_leftfinger_3' -> 'left_panda_leftfinger'."""
    return geom_name.rsplit("_", 1)[0]


@dataclass
class Placed:
    """A body in a scene: name, link key (for allowed pairs), fcl object, how it moves."""

    name: str
    key: str
    obj: fcl.CollisionObject
    arm: str | None = None          # moving with this arm (None: static)
    geom_index: int = -1            # arm geometry: pinocchio geometry index
    T_tcp: np.ndarray | None = None  # held object: pose in the tcp frame
    group: str = "static"


@dataclass
class WorldSnapshot:
    """What a scene needs from the geometric state (kept free of the skills' types)."""

    arm_q: dict[str, np.ndarray]
    object_T: dict[str, np.ndarray]              # world pose of every free/resting object
    held: dict[str, list[tuple[str, np.ndarray]]]  # arm -> [(object, T_tcp_obj)] incl. attached parts
    finger: dict[str, float] = field(default_factory=dict)


class CollisionWorld:
    """fcl shapes of both arms and the objects; builds a `Scene` per planning query."""

    def __init__(self, objects: dict[str, ObjectSpec] | None = None, margin: float = 0.01,
                 dual: DualArmModel | None = None) -> None:
        self.margin = margin
        self.dual = dual or DualArmModel()
        self.objects = objects or default_objects()
        pad = margin / 2
        self.arm_bodies: dict[str, list[ArmBody]] = {a: [] for a in L.ARM_NAMES}
        for i, go in enumerate(self.dual.geom.geometryObjects):
            key = link_key(go.name)
            arm = key.split("_", 1)[0]
            short = key.split("panda_", 1)[1]
            group = next((g for g, links in LINK_GROUPS.items() if short in links), "base")
            g = go.geometry
            if isinstance(g, coal.BVHModelBase):
                tris = np.array([[t[0], t[1], t[2]] for t in (g.tri_indices(k) for k in range(g.num_tris))])
                shape = _convex(np.asarray(g.vertices()), tris, pad)
            elif isinstance(g, coal.Box):
                shape = fcl.Box(*(2 * np.asarray(g.halfSide) + 2 * pad))
            else:
                raise TypeError(f"unsupported collision geometry {type(g).__name__} in {go.name}")
            self.arm_bodies[arm].append(ArmBody(go.name, key, arm, group, i, shape))

    def object_shape(self, name: str) -> fcl.Box:
        return fcl.Box(*(np.asarray(self.objects[name].size) + self.margin))

    def scene(self, snap: WorldSnapshot, moving: Iterable[str], allowed: Iterable[Iterable[str]] = ()) -> "Scene":
        return Scene(self, snap, tuple(moving), {frozenset(p) for p in allowed})


class Scene:
    """One planning query: some arms move, the rest of the world is fixed."""

    def __init__(self, world: CollisionWorld, snap: WorldSnapshot, moving: tuple[str, ...],
                 allowed: set[frozenset[str]]) -> None:
        self.world, self.snap, self.moving = world, snap, moving
        self.dual = world.dual
        self.allowed = allowed | world.dual.disabled
        for arm, lst in snap.held.items():          # grasp exceptions: held parts touch their gripper
            self.allowed |= {frozenset((o, k)) for o, _ in lst for k in gripper(arm)}
        self.q_full = self.dual.full_q(snap.arm_q, snap.finger)
        pin.framesForwardKinematics(self.dual.model, self.dual.data, self.q_full)
        self.gdata = pin.GeometryData(self.dual.geom)
        pin.updateGeometryPlacements(self.dual.model, self.dual.data, self.dual.geom, self.gdata, self.q_full)
        movers: list[Placed] = []
        statics: list[Placed] = []
        for arm, bodies in world.arm_bodies.items():
            for b in bodies:
                T = self.gdata.oMg[b.geom_index].homogeneous
                p = Placed(b.name, b.link, fcl.CollisionObject(b.shape, _T_to_fcl(T)),
                           arm if (arm in moving and b.group != "base") else None, b.geom_index,
                           group=f"{arm}:{b.group}")
                (movers if p.arm else statics).append(p)
            for obj, T_tcp in snap.held.get(arm, []):
                T = self.dual.data.oMf[self.dual.tcp[arm]].homogeneous @ T_tcp
                p = Placed(obj, obj, fcl.CollisionObject(world.object_shape(obj), _T_to_fcl(T)),
                           arm if arm in moving else None, T_tcp=T_tcp, group=f"{arm}:held")
                (movers if p.arm else statics).append(p)
        held_names = {o for lst in snap.held.values() for o, _ in lst}
        for name, T in snap.object_T.items():
            if name in held_names:
                continue
            statics.append(Placed(name, name, fcl.CollisionObject(world.object_shape(name), _T_to_fcl(T))))
        self.movers, self.statics = movers, statics
        self._plan()

    # ------------------------------------------------------------------ check plan
    def _ok(self, a: Placed, b: Placed) -> bool:
        """True if the pair must be checked."""
        return frozenset((a.key, b.key)) not in self.allowed and a.key != b.key

    def _plan(self) -> None:
        groups: dict[str, list[Placed]] = {}
        for p in self.movers:
            groups.setdefault(p.group, []).append(p)
        self.groups = groups
        self.mgrs = {g: self._mgr(ps) for g, ps in groups.items()}
        plain = [s for s in self.statics if all(self._ok(s, m) for m in self.movers)]
        special = [s for s in self.statics if s not in plain]
        self.static_mgr = self._mgr(plain) if plain else None
        self.all_moving_mgr = self._mgr(self.movers) if self.movers else None
        self.mgr_vs_mgr: list[tuple[str, str]] = []
        self.mgr_vs_obj: list[tuple[str, Placed]] = []
        self.pairs: list[tuple[Placed, Placed]] = []
        names = list(groups)
        for i, g1 in enumerate(names):
            for g2 in names[i + 1:]:
                self._classify(groups[g1], groups[g2], lambda: self.mgr_vs_mgr.append((g1, g2)))
        for s in special:
            for g in names:
                self._classify([s], groups[g], lambda g=g, s=s: self.mgr_vs_obj.append((g, s)))

    def _classify(self, A: list[Placed], B: list[Placed], whole) -> None:
        ok = [(a, b) for a in A for b in B if self._ok(a, b)]
        if len(ok) == len(A) * len(B):
            whole()
        else:
            self.pairs.extend(ok)

    @staticmethod
    def _mgr(ps: list[Placed]) -> fcl.DynamicAABBTreeCollisionManager:
        m = fcl.DynamicAABBTreeCollisionManager()
        m.registerObjects([p.obj for p in ps])
        m.setup()
        return m

    # ------------------------------------------------------------------ queries
    def set_q(self, q: np.ndarray) -> None:
        """Move the moving arms: q is 7 (one arm) or 14 (two arms, order of self.moving)."""
        q = np.asarray(q, float)
        full = self.q_full.copy()
        for k, arm in enumerate(self.moving):
            full[self.dual.idx_q[arm]] = q[7 * k:7 * k + 7]
        model, data = self.dual.model, self.dual.data
        pin.framesForwardKinematics(model, data, full)
        pin.updateGeometryPlacements(model, data, self.dual.geom, self.gdata, full)
        for p in self.movers:
            T = self.gdata.oMg[p.geom_index].homogeneous if p.T_tcp is None else \
                data.oMf[self.dual.tcp[p.arm]].homogeneous @ p.T_tcp
            p.obj.setTransform(_T_to_fcl(T))
        for m in self.mgrs.values():
            m.update()
        if self.all_moving_mgr is not None:
            self.all_moving_mgr.update()

    def in_limits(self, q: np.ndarray) -> bool:
        lo, hi = self.dual.model.lowerPositionLimit, self.dual.model.upperPositionLimit
        for k, arm in enumerate(self.moving):
            idx = self.dual.idx_q[arm]
            v = np.asarray(q[7 * k:7 * k + 7])
            if np.any(v < lo[idx]) or np.any(v > hi[idx]):
                return False
        return True

    def valid(self, q: np.ndarray) -> bool:
        """Collision-free (with the padding) and inside the joint limits."""
        if not self.in_limits(q):
            return False
        self.set_q(q)
        return not self._collides()

    def _collides(self) -> bool:
        def hit(cd: fcl.CollisionData) -> bool:
            return cd.result.is_collision

        req = fcl.CollisionRequest(num_max_contacts=1, enable_contact=False)
        if self.static_mgr is not None and self.all_moving_mgr is not None:
            cd = fcl.CollisionData(request=req)
            self.all_moving_mgr.collide(self.static_mgr, cd, fcl.defaultCollisionCallback)
            if hit(cd):
                return True
        for g1, g2 in self.mgr_vs_mgr:
            cd = fcl.CollisionData(request=req)
            self.mgrs[g1].collide(self.mgrs[g2], cd, fcl.defaultCollisionCallback)
            if hit(cd):
                return True
        for g, s in self.mgr_vs_obj:
            cd = fcl.CollisionData(request=req)
            self.mgrs[g].collide(s.obj, cd, fcl.defaultCollisionCallback)
            if hit(cd):
                return True
        for a, b in self.pairs:
            if fcl.collide(a.obj, b.obj, req, fcl.CollisionResult()):
                return True
        return False

    def colliding_pairs(self, q: np.ndarray) -> list[tuple[str, str]]:
        """Every checked pair in collision at q (slow; for failure reasons and debugging)."""
        self.set_q(q)
        req = fcl.CollisionRequest(num_max_contacts=1, enable_contact=False)
        out = []
        bodies = self.movers + self.statics
        for i, a in enumerate(bodies):
            for b in bodies[i + 1:]:
                if a.arm is None and b.arm is None:
                    continue
                if a.arm is not None and b.arm is not None and a.group == b.group:
                    continue
                if self._ok(a, b) and fcl.collide(a.obj, b.obj, req, fcl.CollisionResult()):
                    out.append((a.name, b.name))
        return out
