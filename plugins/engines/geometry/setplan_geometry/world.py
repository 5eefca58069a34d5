"""python-fcl collision world: any number of arms link by link, plus objects of any shape.

Every body is padded by margin/2 (arm meshes and object meshes radially, boxes and cylinders
exactly: shapes.py), so any two bodies keep
about `margin` apart while planning. Held objects are attached to their gripper's tcp and move
with it. The arms come as `ArmMount`s (a supplier's `ArmSpec` at a base pose); nothing here
knows an arm model or what the objects are. The world's shapes and static bodies are built
and cached here; each planning query's checks are a `Scene` (scene.py).
"""
from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET
from collections import OrderedDict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import coal
import fcl
import numpy as np
import pinocchio as pin

from setplan.shapes import BoxShape, Shape, Solid

from .arms import ArmMount
from .scene import Scene, add_pair, fcl_transform, manager_of
from .shapes import fcl_geometry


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
    """An object or fixture of a world: its extent (full side lengths of the box about its
    frame, which placing, grasping and sampling reason with) and its shape (None: a box of
    that size), which collision checking uses."""

    name: str
    size: tuple[float, float, float]
    shape: Shape | None = None

    @classmethod
    def of(cls, name: str, body: Solid | Shape) -> ObjectSpec:
        """The spec of a part's body (setplan.shapes), its extent from its shape."""
        shape = body.shape if isinstance(body, Solid) else body
        return cls(name, tuple(float(v) for v in shape.extent), shape)

    @property
    def body(self) -> Shape:
        """The shape collision checking uses."""
        return self.shape if self.shape is not None else BoxShape(tuple(self.size))


class ArmsModel:
    """All arms of a world in one pinocchio model (prefixed names, mounted at their bases) plus
    their collision geometry. Shared by the fcl world (planning); the checker builds its own."""

    def __init__(self, arms: Sequence[ArmMount]) -> None:
        model, geom = pin.Model(), pin.GeometryModel()
        self.arms = {a.name: a for a in arms}
        self.srdf: dict[str, str] = {}
        for a in arms:
            u, s = a.spec.prefixed(a.prefix)
            m = pin.buildModelFromXML(u)
            g = pin.buildGeomFromUrdfString(m, u, pin.GeometryType.COLLISION, package_dirs=[a.spec.package_dir])
            model, geom = pin.appendModel(model, m, geom, g, 0, pin.SE3(a.T_base[:3, :3], a.T_base[:3, 3]))
            self.srdf[a.name] = s
        self.model, self.geom = model, geom
        self.data = model.createData()

        def idx(a: ArmMount, names) -> np.ndarray:
            return np.array([model.joints[model.getJointId(a.prefix + n)].idx_q for n in names], dtype=int)

        self.idx_q = {a.name: idx(a, a.spec.arm_joints) for a in arms}
        self.idx_f = {a.name: idx(a, a.spec.finger_joints) for a in arms}
        self.finger_open = {a.name: a.spec.finger_open for a in arms}
        self.tcp = {a.name: model.getFrameId(a.prefix + a.spec.tcp_frame) for a in arms}
        self.disabled = self._srdf_pairs()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.arms)

    def gripper(self, arm: str) -> tuple[str, ...]:
        """Link keys of an arm's hand and fingers (used in allowed-contact pairs)."""
        a = self.arms[arm]
        return tuple(a.prefix + n for n in a.spec.gripper_links)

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
            q[self.idx_f[arm]] = (finger or {}).get(arm, self.finger_open[arm])
        return q

    def tcp_pose(self, arm: str, q) -> np.ndarray:
        q = self.full_q({arm: q})
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.tcp[arm]].homogeneous.copy()


def link_key(geom_name: str) -> str:
    """Geometry name -> link key: 'left_panda_leftfinger_3' -> 'left_panda_leftfinger'."""
    return geom_name.rsplit("_", 1)[0]


@dataclass
class WorldSnapshot:
    """What a scene needs from the geometric state (kept free of the skills' types)."""

    arm_q: dict[str, np.ndarray]
    object_T: dict[str, np.ndarray]              # world pose of every free/resting object
    held: dict[str, list[tuple[str, np.ndarray]]]  # arm -> [(object, T_tcp_obj)] incl. attached parts
    finger: dict[str, float] = field(default_factory=dict)


class CollisionWorld:
    """fcl shapes of the arms and the objects; builds a `Scene` per planning query.

    Static bodies never move inside a scene, so their fcl objects (keyed by body and exact
    pose) and the broad-phase managers over sets of them are cached here and shared by all
    scenes with the same surroundings (most queries of a skill share one snapshot)."""

    STATIC_CACHE = 20000     # static fcl objects kept (dropped all at once beyond this)
    MGR_CACHE = 512          # static managers kept
    SCENE_CACHE = 64         # scenes kept for queries in the same surroundings
    VERDICT_CACHE = 8192     # surroundings whose state checks are kept

    def __init__(self, arms: ArmsModel, objects: dict[str, ObjectSpec], margin: float = 0.01) -> None:
        self.margin = margin
        self.recipe = (list(arms.arms.values()), dict(objects), margin)    # what builds this world again
        self.dual = self.arms = arms       # `dual`: the name the scenes and motion planner use
        self.objects = dict(objects)
        pad = margin / 2
        self.arm_bodies: dict[str, list[ArmBody]] = {a: [] for a in arms.names}
        for i, go in enumerate(arms.geom.geometryObjects):
            key = link_key(go.name)
            arm = key.split("_", 1)[0]
            group = arms.arms[arm].spec.group_of(key[len(arm) + 1:])
            g = go.geometry
            if isinstance(g, coal.BVHModelBase):
                tris = np.array([[t[0], t[1], t[2]] for t in (g.tri_indices(k) for k in range(g.num_tris))])
                shape = _convex(np.asarray(g.vertices()), tris, pad)
            elif isinstance(g, coal.Box):
                shape = fcl.Box(*(2 * np.asarray(g.halfSide) + 2 * pad))
            else:
                raise TypeError(f"unsupported collision geometry {type(g).__name__} in {go.name}")
            self.arm_bodies[arm].append(ArmBody(go.name, key, arm, group, i, shape))
        self._shapes: dict[str, fcl.CollisionGeometry] = {}
        self._static_objs: dict = {}
        self._static_mgrs: dict = {}
        self._scenes: OrderedDict[bytes, Scene] = OrderedDict()
        self._verdicts: OrderedDict[bytes, dict[bytes, bool]] = OrderedDict()
        self.gdata = pin.GeometryData(self.dual.geom)   # shared: every use recomputes all placements
        # key -> keys it may touch (SRDF-disabled pairs), the per-scene base of the allowed pairs
        self.partners: dict[str, set[str]] = {}
        for pr in self.dual.disabled:
            add_pair(self.partners, *tuple(pr) * (2 if len(pr) == 1 else 1))

    def object_shape(self, name: str) -> fcl.CollisionGeometry:
        sh = self._shapes.get(name)
        if sh is None:
            sh = self._shapes[name] = fcl_geometry(self.objects[name].body, self.margin / 2)
        return sh

    def static_obj(self, ident, shape, T: np.ndarray) -> tuple[tuple, fcl.CollisionObject]:
        """The (shared, never moved) fcl object of a static body at pose T, and its cache key."""
        T = np.ascontiguousarray(T, float)
        k = (ident, T.tobytes())
        o = self._static_objs.get(k)
        if o is None:
            if len(self._static_objs) >= self.STATIC_CACHE:
                self._static_objs.clear()
            o = self._static_objs[k] = fcl.CollisionObject(shape, fcl_transform(T))
        return k, o

    def static_mgr(self, keys: tuple, objs: list[fcl.CollisionObject]) -> fcl.DynamicAABBTreeCollisionManager:
        m = self._static_mgrs.get(keys)
        if m is None:
            if len(self._static_mgrs) >= self.MGR_CACHE:
                self._static_mgrs.pop(next(iter(self._static_mgrs)))
            m = self._static_mgrs[keys] = manager_of(objs)
        return m

    def scene(self, snap: WorldSnapshot, moving: Iterable[str], allowed: Iterable[Iterable[str]] = ()) -> Scene:
        """The scene of a query: the one built before for the same surroundings (`surroundings`),
        else a new one. Its state checks are kept per surroundings beyond the scene itself: a
        check is a function of them and the moving arms' joints alone, so the validator's
        re-check of a planned trajectory, and the next query in the same world, look up the
        verdicts of the states checked before and compute only the others."""
        moving, allowed = tuple(moving), {frozenset(p) for p in allowed}
        sig = surroundings(snap, moving, allowed)
        sc = self._scenes.get(sig)
        if sc is not None:
            self._scenes.move_to_end(sig)
            return sc
        sc = self._scenes[sig] = Scene(self, snap, moving, allowed, self._memo_of(sig))
        if len(self._scenes) > self.SCENE_CACHE:
            self._scenes.popitem(last=False)
        return sc


    def checks(self, snap: WorldSnapshot, moving: Iterable[str], allowed: Iterable[Iterable[str]] = ()) -> KeptChecks:
        """The state checks of a scene without building it while every state asked was
        checked before in these surroundings (the validator's re-check of planned paths)."""
        moving, allowed = tuple(moving), {frozenset(p) for p in allowed}
        sig = surroundings(snap, moving, allowed)
        return KeptChecks(lambda: self.scene(snap, moving, allowed), self._scenes.get(sig) or None,
                          self._memo_of(sig))

    def learn(self, snap: WorldSnapshot, moving: Iterable[str], allowed: Iterable[Iterable[str]],
              verdicts: dict[bytes, bool]) -> None:
        """State checks made elsewhere (another process planning in the same world)."""
        memo = self._memo_of(surroundings(snap, tuple(moving), {frozenset(p) for p in allowed}))
        for k, v in verdicts.items():
            memo.setdefault(k, v)

    def _memo_of(self, sig: bytes) -> dict[bytes, bool]:
        """The state checks kept for these surroundings (the oldest surroundings dropped)."""
        memo = self._verdicts.get(sig)
        if memo is None:
            memo = self._verdicts[sig] = {}
            if len(self._verdicts) > self.VERDICT_CACHE:
                self._verdicts.popitem(last=False)
        else:
            self._verdicts.move_to_end(sig)
        return memo


class KeptChecks:
    """`valid` and `colliding_pairs` of a scene, from the kept verdicts where they have the
    state; the scene itself is built at the first state they lack."""

    def __init__(self, build, scene: Scene | None, memo: dict[bytes, bool]) -> None:
        self._build, self._scene, self._memo = build, scene, memo

    def scene(self) -> Scene:
        if self._scene is None:
            self._scene = self._build()
        return self._scene

    def valid(self, q: np.ndarray) -> bool:
        q = np.asarray(q, float)
        r = self._memo.get(q.tobytes())
        return self.scene().valid(q) if r is None else r

    def colliding_pairs(self, q: np.ndarray) -> list[tuple[str, str]]:
        return self.scene().colliding_pairs(q)


def surroundings(snap: WorldSnapshot, moving: tuple[str, ...], allowed: set[frozenset[str]]) -> bytes:
    """A digest of all a scene's state checks depend on besides the moving arms' joints: which
    arms move, the contacts allowed, the other arms' joints, every finger opening, what each
    arm holds and how, and where every free object is (exact values: equal digests, equal
    verdicts). The moving arms' own joints in the snapshot are not in it (a check sets them)."""
    h = hashlib.blake2b(digest_size=20)
    held = {o for lst in snap.held.values() for o, _ in lst}
    h.update(repr((moving, sorted(tuple(sorted(p)) for p in allowed), sorted(snap.finger.items()),
                   sorted((a, o) for a, lst in snap.held.items() for o, _ in lst))).encode())
    for arm in sorted(snap.arm_q):
        if arm not in moving:
            h.update(arm.encode() + b"\0" + np.ascontiguousarray(snap.arm_q[arm], float).tobytes())
    for arm in sorted(snap.held):
        for obj, T in snap.held[arm]:
            h.update(obj.encode() + b"\0" + np.ascontiguousarray(T, float).tobytes())
    for name in sorted(snap.object_T):
        if name not in held:
            h.update(name.encode() + b"\0" + np.ascontiguousarray(snap.object_T[name], float).tobytes())
    return h.digest()
