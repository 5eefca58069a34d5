"""One planning query's collision checks: `Scene`, some arms moving through a fixed world.

Why this shape: the planner calls `Scene.valid(q)` thousands of times per query, so the
bodies are sorted once per query into fcl managers whose cross pairs need no filtering (SRDF
pairs, grasp and support exceptions are known up front). Only mixed group pairs fall back to a
short explicit pair loop. A `CollisionWorld` (world.py) builds one per query.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import fcl
import numpy as np
import pinocchio as pin

if TYPE_CHECKING:           # type hints only: the world builds scenes, a scene reads its world
    from .world import CollisionWorld, WorldSnapshot


def fcl_transform(T: np.ndarray) -> fcl.Transform:
    return fcl.Transform(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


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


def add_pair(partners: dict[str, set[str]], a: str, b: str) -> None:
    partners.setdefault(a, set()).add(b)
    partners.setdefault(b, set()).add(a)


def manager_of(objs: list[fcl.CollisionObject]) -> fcl.DynamicAABBTreeCollisionManager:
    m = fcl.DynamicAABBTreeCollisionManager()
    m.registerObjects(list(objs))
    m.setup()
    return m


class Scene:
    """One planning query: some arms move, the rest of the world is fixed.

    Check plan, fixed per scene: movers with the same set of statics they must avoid share one
    manager that is collided against a (cached) manager of exactly those statics; mover group
    pairs are checked manager against manager when no pair between them is allowed, else pair
    by pair. That covers every mover-static and cross-group mover-mover pair not allowed."""

    def __init__(self, world: CollisionWorld, snap: WorldSnapshot, moving: tuple[str, ...],
                 allowed: set[frozenset[str]], memo: dict[bytes, bool] | None = None) -> None:
        self.world, self.snap, self.moving = world, snap, moving
        self._memo: dict[bytes, bool] = {} if memo is None else memo     # q -> verdict
        self.dual = world.dual
        self.allowed = allowed | world.dual.disabled
        extra = set(allowed)
        for arm, lst in snap.held.items():          # grasp exceptions: held parts touch their gripper
            extra |= {frozenset((o, k)) for o, _ in lst for k in world.dual.gripper(arm)}
        self.allowed |= extra
        partners = {k: set(v) for k, v in world.partners.items()}
        for pr in extra:
            t = tuple(pr)
            add_pair(partners, t[0], t[-1])
        self.partners = partners
        model, data = self.dual.model, self.dual.data
        self.q_full = self.dual.full_q(snap.arm_q, snap.finger)
        self._q = self.q_full.copy()
        self._idx = np.concatenate([self.dual.idx_q[a] for a in moving]) if moving else np.zeros(0, int)
        lo, hi = model.lowerPositionLimit, model.upperPositionLimit
        self._lo, self._hi = lo[self._idx].copy(), hi[self._idx].copy()
        pin.forwardKinematics(model, data, self.q_full)
        pin.updateFramePlacements(model, data)
        self.gdata = world.gdata
        pin.updateGeometryPlacements(model, data, self.dual.geom, self.gdata)
        movers: list[Placed] = []
        statics: list[Placed] = []
        skeys: list[tuple] = []
        for arm, bodies in world.arm_bodies.items():
            for b in bodies:
                T = self.gdata.oMg[b.geom_index].homogeneous
                if arm in moving and b.group != "base":
                    movers.append(Placed(b.name, b.link, fcl.CollisionObject(b.shape, fcl_transform(T)), arm,
                                         b.geom_index, group=f"{arm}:{b.group}"))
                else:
                    k, o = world.static_obj(b.geom_index, b.shape, T)
                    statics.append(Placed(b.name, b.link, o, None, b.geom_index, group=f"{arm}:{b.group}"))
                    skeys.append(k)
            for obj, T_tcp in snap.held.get(arm, []):
                T = data.oMf[self.dual.tcp[arm]].homogeneous @ T_tcp
                if arm in moving:
                    movers.append(Placed(obj, obj, fcl.CollisionObject(world.object_shape(obj), fcl_transform(T)),
                                         arm, T_tcp=np.asarray(T_tcp, float), group=f"{arm}:held"))
                else:
                    k, o = world.static_obj(obj, world.object_shape(obj), T)
                    statics.append(Placed(obj, obj, o, None, T_tcp=T_tcp, group=f"{arm}:held"))
                    skeys.append(k)
        held_names = {o for lst in snap.held.values() for o, _ in lst}
        for name, T in snap.object_T.items():
            if name in held_names:
                continue
            k, o = world.static_obj(name, world.object_shape(name), T)
            statics.append(Placed(name, name, o))
            skeys.append(k)
        self.movers, self.statics = movers, statics
        self._skeys = skeys
        self._plan()

    # ------------------------------------------------------------------ check plan
    def _ok(self, a: Placed, b: Placed) -> bool:
        """True if the pair must be checked."""
        return a.key != b.key and b.key not in self.partners.get(a.key, ())

    def _plan(self) -> None:
        groups: dict[str, list[Placed]] = {}
        for p in self.movers:
            groups.setdefault(p.group, []).append(p)
        self.groups = groups
        # mover vs statics: group movers by the statics they may touch
        by_key: dict[str, list[int]] = {}
        for i, s in enumerate(self.statics):
            by_key.setdefault(s.key, []).append(i)
        by_excl: dict[tuple, list[Placed]] = {}
        for m in self.movers:
            ex = set(by_key.get(m.key, ()))
            for k in self.partners.get(m.key, ()):
                ex.update(by_key.get(k, ()))
            by_excl.setdefault(tuple(sorted(ex)), []).append(m)
        self.vs_static: list[tuple[fcl.DynamicAABBTreeCollisionManager, fcl.DynamicAABBTreeCollisionManager]] = []
        self._mover_mgrs: list[fcl.DynamicAABBTreeCollisionManager] = []
        n = len(self.statics)
        for ex, ms in by_excl.items():
            exs = set(ex)
            keep = [i for i in range(n) if i not in exs]
            if not keep:
                continue
            smgr = self.world.static_mgr(tuple(self._skeys[i] for i in keep), [self.statics[i].obj for i in keep])
            mm = manager_of([m.obj for m in ms])
            self._mover_mgrs.append(mm)
            self.vs_static.append((mm, smgr))
        # mover vs mover, across groups
        self.mgrs = {g: manager_of([p.obj for p in ps]) for g, ps in groups.items()}
        self.mgr_vs_mgr: list[tuple[str, str]] = []
        self.pairs: list[tuple[Placed, Placed]] = []
        names = list(groups)
        used: set[str] = set()
        for i, g1 in enumerate(names):
            for g2 in names[i + 1:]:
                A, B = groups[g1], groups[g2]
                ok = [(a, b) for a in A for b in B if self._ok(a, b)]
                if len(ok) == len(A) * len(B):
                    self.mgr_vs_mgr.append((g1, g2))
                    used.update((g1, g2))
                else:
                    self.pairs.extend(ok)
        self.mgrs = {g: m for g, m in self.mgrs.items() if g in used}
        self._vs_mgr = [(self.mgrs[g1], self.mgrs[g2]) for g1, g2 in self.mgr_vs_mgr]
        self._pair_objs = [(a.obj, b.obj) for a, b in self.pairs]
        self._update = list(self.mgrs.values()) + self._mover_mgrs
        self._req = fcl.CollisionRequest(num_max_contacts=1, enable_contact=False)
        self._cd = fcl.CollisionData(request=self._req)
        self._res = fcl.CollisionResult()
        # references into the placement vectors (stable: gdata and data are never resized);
        # indexing oMg / oMf through the bindings costs more than reading the pose itself
        oMg, oMf = self.gdata.oMg, self.dual.data.oMf
        self._tcp_movers = [(p.obj, p.T_tcp, self.dual.tcp[p.arm], oMf[self.dual.tcp[p.arm]])
                            for p in self.movers if p.T_tcp is not None]
        self._link_movers = [(p.obj, oMg[p.geom_index]) for p in self.movers if p.T_tcp is None]

    # ------------------------------------------------------------------ queries
    def set_q(self, q: np.ndarray) -> None:
        """Move the moving arms: q holds their joints, concatenated in the order of self.moving."""
        full = self._q
        full[self._idx] = q
        model, data = self.dual.model, self.dual.data
        pin.forwardKinematics(model, data, full)
        pin.updateGeometryPlacements(model, data, self.dual.geom, self.gdata)
        for obj, M in self._link_movers:
            obj.setRotation(M.rotation)
            obj.setTranslation(M.translation)
        for obj, T_tcp, f, M in self._tcp_movers:
            pin.updateFramePlacement(model, data, f)
            T = M.homogeneous @ T_tcp
            obj.setRotation(T[:3, :3])
            obj.setTranslation(T[:3, 3])
        for m in self._update:
            m.update()

    def in_limits(self, q: np.ndarray) -> bool:
        q = np.asarray(q, float)
        return bool((q >= self._lo).all() and (q <= self._hi).all())

    def valid(self, q: np.ndarray) -> bool:
        """Collision-free (with the padding) and inside the joint limits (memoized per exact q)."""
        q = np.asarray(q, float)
        k = q.tobytes()
        r = self._memo.get(k)
        if r is None:
            r = self._memo[k] = self.in_limits(q) and (self.set_q(q) or not self._collides())
        return r

    def _collides(self) -> bool:
        cb = fcl.defaultCollisionCallback
        cd = self._cd
        for m1, m2 in self.vs_static:
            m1.collide(m2, cd, cb)
            if cd.result.is_collision:
                self._cd = fcl.CollisionData(request=self._req)
                return True
        for m1, m2 in self._vs_mgr:
            m1.collide(m2, cd, cb)
            if cd.result.is_collision:
                self._cd = fcl.CollisionData(request=self._req)
                return True
        req, res = self._req, self._res
        for a, b in self._pair_objs:
            if fcl.collide(a, b, req, res):
                self._res = fcl.CollisionResult()
                return True
        return False

    def colliding_arms(self, q: np.ndarray) -> set[str]:
        """The arms not moving in this scene whose links or loads collide with the movers at q
        (an arm in the way, which could step aside)."""
        return {b.group.split(":")[0] for pair in self._colliding(q) for b in pair
                if b.arm is None and ":" in b.group}

    def colliding_pairs(self, q: np.ndarray) -> list[tuple[str, str]]:
        """Every checked pair in collision at q (slow; for failure reasons and debugging)."""
        return [(a.name, b.name) for a, b in self._colliding(q)]

    def _colliding(self, q: np.ndarray):
        """The checked pairs of bodies (at least one moving) in collision at q."""
        self.set_q(np.asarray(q, float))
        req = fcl.CollisionRequest(num_max_contacts=1, enable_contact=False)
        bodies = self.movers + self.statics
        for i, a in enumerate(bodies):
            for b in bodies[i + 1:]:
                if a.arm is None and b.arm is None:
                    continue
                if a.arm is not None and b.arm is not None and a.group == b.group:
                    continue
                if self._ok(a, b) and fcl.collide(a.obj, b.obj, req, fcl.CollisionResult()):
                    yield a, b
