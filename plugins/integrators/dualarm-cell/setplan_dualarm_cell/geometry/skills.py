"""L2 skills: what the planner's geometric operators call. One function per L1 skill.

Each skill takes an immutable GeoState and returns a SkillResult: ok, a precise reason when not
(skill, phase, arm, what failed), the joint trajectories per phase, and the new state.
Infeasibility is never an exception; it comes out of IK and collision checking (for instance a
box held "bottom" cannot be put down upright because every such placement puts the hand into
the table), not out of rules.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np
import pinocchio as pin

from setplan_panda.grasps import Grasp, box_grasps, handover_pairs, retreat_dir, screwdriver_grasps
from setplan_panda.ik import PandaIK, ik_seeds
from setplan_panda.kinematics import FINGER_OPEN, Q_READY, ArmKinematics, base_transform, make_T, rot_z

from .. import layout as L
from .cache import GeoCache, make_key
from .collision import CollisionWorld, Scene, WorldSnapshot, default_objects, gripper
from .motion import MotionResult, plan, tcp_line

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]   # xyz, quat wxyz
APPROACH = 0.08          # m: pre-grasp distance along the tool axis, lift height
SCREW_CLEARANCE = 0.03   # m: screw tip above the hole before inserting
SCREW_DEPTH = L.SCREW_SIZE[2]   # screws in 2 cm
VIEW_HEIGHT = 0.30       # m: wrist camera above the object
FIXTURES = ("table", "magazine")
SCREW_TILTS_DEG = (35.0, 20.0, 50.0)   # box tilt towards the driver while screwing
# The bit stops this far above the screw head (the magnetic bit lifts the screw): with the tip
# exactly on the head the padded 3 cm bar and the padded magazine would touch (the head stands
# 1 cm out, both paddings take 5 mm), and whether fcl calls that contact is rounding luck.
ENGAGE_GAP = 0.002
# Tool yaw candidates about the screw axis (k * 45 deg): square-on first; at 45 deg the 3 cm bar's
# corners reach the neighbouring screws at 3 cm pitch.
YAW_ORDER = (0, 2, 4, 6, 1, 3, 5, 7)
IK_MEMORY = 4            # recent IK solutions per arm used as extra seeds


# ---------------------------------------------------------------------- poses
def T_from_pose(p: Pose) -> np.ndarray:
    (x, y, z), (w, qx, qy, qz) = p
    return make_T(pin.Quaternion(w, qx, qy, qz).normalized().toRotationMatrix(), (x, y, z))


def pose_from_T(T: np.ndarray) -> Pose:
    q = pin.Quaternion(np.asarray(T[:3, :3], float))
    q.normalize()
    return (tuple(float(v) for v in T[:3, 3]), (float(q.w), float(q.x), float(q.y), float(q.z)))


def backed_off(T_obj: np.ndarray, T_obj_tcp: np.ndarray, dist: float = APPROACH) -> np.ndarray:
    """tcp pose `dist` away from the grasp T_obj @ T_obj_tcp along the grasp's retreat direction."""
    T = T_obj @ T_obj_tcp
    T = T.copy()
    T[:3, 3] += T_obj[:3, :3] @ retreat_dir(T_obj_tcp) * dist
    return T


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


# ---------------------------------------------------------------------- state
class StateKey:
    """GeoState.key(): the rounded key tuple with its hash computed once. make_key passes it
    through unchanged, so cache keys that contain it do not re-walk the whole state."""

    __slots__ = ("t", "h")

    def __init__(self, t: tuple) -> None:
        self.t, self.h = t, hash(t)

    def __hash__(self) -> int:
        return self.h

    def __eq__(self, other: object) -> bool:
        return isinstance(other, StateKey) and self.h == other.h and self.t == other.t

    def __repr__(self) -> str:
        return f"StateKey({self.h:#x})"


@dataclass(frozen=True)
class GeoState:
    """Geometric state: arm joints, object poses (world), what each arm holds.

    grasp[arm] is the held object's pose in the tcp frame; attached[child] = (parent, pose of
    the child in the parent frame), e.g. the lid on the box, screws in the box or on the bit.
    Treat the mappings as read-only; skills return new states.
    """

    arm_q: Mapping[str, tuple[float, ...]]
    object_pose: Mapping[str, Pose]
    held: Mapping[str, tuple[str, str] | None]
    grasp: Mapping[str, Pose | None] = field(default_factory=dict)
    attached: Mapping[str, tuple[str, Pose]] = field(default_factory=dict)

    def key(self):
        """Rounded, hashable identity of the state; computed once per (immutable) state."""
        k = self.__dict__.get("_key_memo")
        if k is None:
            k = StateKey(make_key((dict(self.arm_q), dict(self.object_pose), dict(self.held), dict(self.grasp),
                                   dict(self.attached))))
            object.__setattr__(self, "_key_memo", k)
        return k

    def holder_of(self, obj: str) -> str | None:
        return next((a for a, h in self.held.items() if h and h[0] == obj), None)

    def children(self, obj: str) -> list[str]:
        """Everything attached to obj, transitively (lid on box, screw on lid/box, ...)."""
        out = [c for c, (p, _) in self.attached.items() if p == obj]
        return out + [g for c in out for g in self.children(c)]


@dataclass(frozen=True)
class Trajectory:
    """A joint path of one phase. q is K x 7 (one arm) or K x 14 (left then right).
    snapshot is the world it runs in; allowed the contacts it may make (checker input)."""

    arm: str
    phase: str
    q: np.ndarray
    attached: str | None
    snapshot: WorldSnapshot
    moving: tuple[str, ...]
    allowed: frozenset = frozenset()


@dataclass(frozen=True)
class SkillResult:
    ok: bool
    reason: str
    trajectories: list[Trajectory]
    state: GeoState


def initial_state(n_screws: int = 4, layout_yaw: Mapping[str, float] | None = None) -> GeoState:
    """Default layout: arms at ready, objects at NOMINAL, screws standing in the magazine."""
    poses: dict[str, Pose] = {}
    for name, p in L.NOMINAL.items():
        poses[name] = pose_from_T(make_T(rot_z(p.yaw), p.xyz))
    poses["table"] = pose_from_T(make_T(None, L.TABLE_CENTER))
    mag = L.NOMINAL["magazine"]
    for i, (dx, dy) in enumerate(screw_slots(n_screws)):
        z = mag.xyz[2] + L.MAGAZINE_SIZE[2] / 2 + L.SCREW_SIZE[2] / 2 - 0.01     # 1 cm inside the magazine
        poses[f"screw_{i}"] = pose_from_T(make_T(None, (mag.xyz[0] + dx, mag.xyz[1] + dy, z)))
    q = tuple(float(v) for v in Q_READY)
    return GeoState({a: q for a in L.ARM_NAMES}, poses, {a: None for a in L.ARM_NAMES}, {a: None for a in L.ARM_NAMES})


def screw_slots(n: int) -> list[tuple[float, float]]:
    """Screw positions in the magazine: 2 columns along its 16 cm side for up to 10 screws.

    The pitch stays 3 cm (the padded 3 cm screwdriver bar must clear the neighbouring heads), so
    more than 10 screws do not fit the 8 x 16 cm magazine: then the grid grows to ceil(n/10)
    columns of up to 10 rows around the magazine's centre (a larger tray at the same height)."""
    pitch = 0.03
    cols = 2 if n <= 10 else -(-n // 10)
    rows = max(1, (n + cols - 1) // cols)
    out = []
    for i in range(n):
        r, c = divmod(i, cols)
        out.append(((c - (cols - 1) / 2) * pitch, (r - (rows - 1) / 2) * pitch))
    return out


# ---------------------------------------------------------------------- the engine
class GeoSkills:
    """Holds the expensive, reusable parts: kinematics, IK solvers, collision world, cache."""

    def __init__(self, n_screws: int = 4, margin: float = 0.01, seed: int = 0, plan_time: float = 3.0,
                 try_time: float = 0.75, n_experience: int = 3) -> None:
        self.kin = {a: ArmKinematics(a, base_transform(L.ARM_BASE_XYZ[a])) for a in L.ARM_NAMES}
        self.ik = {a: PandaIK(self.kin[a], restarts=10, seed=seed + k) for k, a in enumerate(L.ARM_NAMES)}
        self.world = CollisionWorld(default_objects(n_screws), margin)
        self.cache = GeoCache()
        self.seed = seed
        self.plan_time = plan_time          # s per RRT query in all, in tries of try_time s
        self.try_time = try_time
        self.n_experience = n_experience
        self.ik_memory: dict[str, list[np.ndarray]] = {a: [] for a in L.ARM_NAMES}
        self.experience: dict = {}          # (arm, phase, held) -> recent interior waypoints
        self.results: dict = {}             # output state key -> SkillResult (filled by operators_l2)
        self.motion_log: list = []          # (tag, how solved, seconds) per computed motion
        self.holes = L.HoleLayout.grid(max(1, n_screws))

    # ------------------------------------------------------------ world views
    def snapshot(self, s: GeoState) -> WorldSnapshot:
        held: dict[str, list[tuple[str, np.ndarray]]] = {}
        finger: dict[str, float] = {}
        for arm, h in s.held.items():
            if not h:
                continue
            obj = h[0]
            T_tcp_obj = T_from_pose(s.grasp[arm])
            lst = [(obj, T_tcp_obj)]
            for c in s.children(obj):
                lst.append((c, T_tcp_obj @ self._rel(s, obj, c)))
            held[arm] = lst
            finger[arm] = self.world.objects[obj].size[1] / 2
        return WorldSnapshot({a: np.asarray(q, float) for a, q in s.arm_q.items()},
                             {n: T_from_pose(p) for n, p in s.object_pose.items()}, held, finger)

    def _rel(self, s: GeoState, root: str, child: str) -> np.ndarray:
        """Pose of child in root's frame through the attachment chain."""
        parent, p = s.attached[child]
        T = T_from_pose(p)
        return T if parent == root else self._rel(s, root, parent) @ T

    def scene(self, s: GeoState, moving, allowed=()) -> tuple[Scene, WorldSnapshot, frozenset]:
        snap = self.snapshot(s)
        al = frozenset(frozenset(p) for p in allowed)
        return self.world.scene(snap, moving, al), snap, al

    def tcp(self, s: GeoState, arm: str) -> np.ndarray:
        return self.kin[arm].fk(s.arm_q[arm])

    # ------------------------------------------------------------ cached primitives
    def solve_ik(self, s: GeoState, arm: str, T: np.ndarray, scene: Scene, allowed: frozenset,
                 extra_seeds=()) -> np.ndarray | None:
        key = ("ik", arm, T, s.key(), allowed, tuple(np.asarray(e) for e in extra_seeds))

        def compute():
            # the current joints first, then recent solutions (near-identical targets recur in
            # the per-screw loop), then ready and its wrist-turned variants, then random restarts
            seeds = ik_seeds(self.kin[arm], [s.arm_q[arm], *extra_seeds, *self.ik_memory[arm]])
            q = self.ik[arm].solve(T, seeds=seeds, accept=scene.valid)
            if q is not None:
                mem = self.ik_memory[arm]
                mem.insert(0, q)
                del mem[IK_MEMORY:]
            return q

        return self.cache.get_or_compute("ik", key, compute)

    def vias(self, tag, scene: Scene, q0, q1) -> list[list[np.ndarray]]:
        """Via-point candidates for a joint motion, tried before RRT: earlier solutions of the
        same phase (the per-screw loop repeats near-identical motions), then retracted postures
        (ready, and start/goal pulled half-way towards ready). Each is collision-checked."""
        out = [list(v) for v in self.experience.get(tag, ())]
        if len(scene.moving) == 1:
            r = self.kin[scene.moving[0]].q_ready
            q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
            out += [[r], [0.5 * (q0 + r), 0.5 * (q1 + r)], [0.5 * (0.5 * (q0 + q1) + r)]]
        return out

    def remember(self, tag, path: np.ndarray) -> None:
        if tag is None or len(path) < 3:
            return
        lst = self.experience.setdefault(tag, [])
        lst.insert(0, np.array(path[1:-1]))
        del lst[self.n_experience:]

    def move(self, s: GeoState, scene: Scene, allowed: frozenset, q0, q1, tag=None) -> MotionResult:
        key = ("motion", scene.moving, s.key(), allowed, np.asarray(q0), np.asarray(q1))

        def compute() -> MotionResult:
            r = plan(scene, q0, q1, self.plan_time, self.seed + 1, vias=self.vias(tag, scene, q0, q1),
                     try_time=self.try_time)
            if r.ok and not r.straight:
                self.remember(tag, r.path)
            self.motion_log.append((tag, r.reason if r.ok else "failed", r.t_plan))
            return r

        return self.cache.get_or_compute("motion", key, compute)

    def line(self, arm: str, scene: Scene, q0, T0, T1, n: int = 8) -> MotionResult:
        return tcp_line(self.ik[arm], scene, np.asarray(q0, float), T0, T1, n)

    # ------------------------------------------------------------ state updates
    def with_arm(self, s: GeoState, arm: str, q) -> GeoState:
        """New arm joints; the held object (and its children) follow the tcp."""
        arm_q = dict(s.arm_q)
        arm_q[arm] = tuple(float(v) for v in q)
        poses = dict(s.object_pose)
        h = s.held.get(arm)
        if h:
            T_obj = self.kin[arm].fk(q) @ T_from_pose(s.grasp[arm])
            poses[h[0]] = pose_from_T(T_obj)
            for c in s.children(h[0]):
                poses[c] = pose_from_T(T_obj @ self._rel(s, h[0], c))
        return replace(s, arm_q=arm_q, object_pose=poses)

    @staticmethod
    def with_held(s: GeoState, arm: str, obj: str | None, mode: str = "", T_tcp_obj: np.ndarray | None = None) \
            -> GeoState:
        held, grasp = dict(s.held), dict(s.grasp)
        held[arm] = (obj, mode) if obj else None
        grasp[arm] = pose_from_T(T_tcp_obj) if obj else None
        return replace(s, held=held, grasp=grasp)

    @staticmethod
    def with_attached(s: GeoState, child: str, parent: str | None, T_parent_child: np.ndarray | None = None) \
            -> GeoState:
        att = dict(s.attached)
        if parent is None:
            att.pop(child, None)
        else:
            att[child] = (parent, pose_from_T(T_parent_child))
        return replace(s, attached=att)

    def traj(self, arm, phase, path, snap, moving, allowed, attached=None) -> Trajectory:
        return Trajectory(arm, phase, np.asarray(path, float), attached, snap, tuple(moving), allowed)

    # ------------------------------------------------------------ building blocks
    def _goto(self, s: GeoState, arm: str, q_goal, phase: str, allowed=()) -> tuple[MotionResult, Trajectory | None]:
        sc, snap, al = self.scene(s, [arm], allowed)
        held = s.held.get(arm)
        r = self.move(s, sc, al, np.asarray(s.arm_q[arm]), q_goal, (arm, phase, held[0] if held else None))
        return r, (self.traj(arm, phase, r.path, snap, [arm], al, held[0] if held else None) if r.ok else None)

    def _line(self, s: GeoState, arm: str, T_goal: np.ndarray, phase: str, allowed=()):
        sc, snap, al = self.scene(s, [arm], allowed)
        r = self.line(arm, sc, s.arm_q[arm], self.tcp(s, arm), T_goal)
        held = s.held.get(arm)
        return r, (self.traj(arm, phase, r.path, snap, [arm], al, held[0] if held else None) if r.ok else None)

    def _grasps(self, obj: str, mode: str) -> list[Grasp]:
        size = self.world.objects[obj].size
        if obj == "box":
            return box_grasps(size, mode, obj, dxs=(0.025, -0.025, 0.0)) if mode in ("top", "bottom") else []
        if obj == "screwdriver":
            return screwdriver_grasps(size, obj) if mode in ("top", "") else []
        if obj == "lid":
            from setplan_panda.grasps import lid_grasps
            return lid_grasps(size, obj) if mode in ("top", "") else []
        return []

    @staticmethod
    def _fail(skill: str, phase: str, arm: str, what: str, s: GeoState, trajs=()) -> SkillResult:
        return SkillResult(False, f"{skill}: phase '{phase}', arm {arm}: {what}", list(trajs), s)

    # ------------------------------------------------------------ skills
    def pick(self, s: GeoState, arm: str, obj: str, mode: str) -> SkillResult:
        """approach (RRT to 8 cm before the grasp), grasp (tool line in), lift (8 cm up)."""
        if s.held.get(arm):
            return self._fail("pick", "precondition", arm, f"already holds {s.held[arm][0]}", s)
        if s.holder_of(obj):
            return self._fail("pick", "precondition", arm, f"{obj} is held by {s.holder_of(obj)}", s)
        grasps = self._grasps(obj, mode)
        if not grasps:
            return self._fail("pick", "grasp", arm, f"no grasp generator for {obj} mode {mode!r}", s)
        T_obj = T_from_pose(s.object_pose[obj])
        grip = [(o, k) for o in [obj] + s.children(obj) for k in gripper(arm)]   # what is attached moves with it
        support = [(obj, f) for f in FIXTURES] + [(obj, o) for o in s.object_pose if o.startswith("screw_")]
        why: Counter[str] = Counter()
        for g in grasps:
            T_g = T_obj @ g.T_obj_tcp
            T_pre = backed_off(T_obj, g.T_obj_tcp)
            sc_g, _, al_g = self.scene(s, [arm], grip)
            q_g = self.solve_ik(s, arm, T_g, sc_g, al_g)
            if q_g is None:
                why["no collision-free IK at the grasp pose"] += 1
                continue
            s_g = self.with_arm(s, arm, q_g)
            r_back, _ = self._line(s_g, arm, T_pre, "approach", grip)       # grasp -> pre, reversed below
            if not r_back.ok:
                why[f"approach line: {r_back.reason}"] += 1
                continue
            q_pre = r_back.path[-1]
            r_app, t_app = self._goto(s, arm, q_pre, "approach")
            if not r_app.ok:
                why[f"approach motion: {r_app.reason}"] += 1
                continue
            s_pre = self.with_arm(s, arm, q_pre)
            _, snap_pre, al_pre = self.scene(s_pre, [arm], grip)
            t_grasp = self.traj(arm, "grasp", r_back.path[::-1], snap_pre, [arm], al_pre)
            s_held = self.with_held(s_g, arm, obj, mode, np.linalg.inv(g.T_obj_tcp))
            T_lift = make_T(None, (0, 0, APPROACH)) @ T_g
            r_lift, t_lift = self._line(s_held, arm, T_lift, "lift", support)
            if not r_lift.ok:
                why[f"lift: {r_lift.reason}"] += 1
                continue
            return SkillResult(True, f"picked {obj} ({g.label})", [t_app, t_grasp, t_lift],
                               self.with_arm(s_held, arm, r_lift.path[-1]))
        return self._fail("pick", "grasp", arm, f"{obj} mode {mode!r}: all {len(grasps)} grasps failed: {dict(why)}", s)

    def place(self, s: GeoState, arm: str, obj: str, target_xyz_yaw) -> SkillResult:
        """transfer (RRT to 8 cm above), release (down onto the table), retreat (tool line out)."""
        h = s.held.get(arm)
        if not h or h[0] != obj:
            return self._fail("place", "precondition", arm, f"does not hold {obj}", s)
        x, y, z, yaw = target_xyz_yaw
        T_tcp_obj = T_from_pose(s.grasp[arm])
        support = [(o, f) for o in [obj, *s.children(obj)] for f in FIXTURES]
        why: Counter[str] = Counter()
        for yy in (yaw, yaw + np.pi):               # the box is symmetric under a half turn
            T_obj = make_T(rot_z(yy), (x, y, z))
            T_tcp = T_obj @ np.linalg.inv(T_tcp_obj)
            sc, _, al = self.scene(s, [arm], support)
            q_t = self.solve_ik(s, arm, T_tcp, sc, al)
            if q_t is None:
                n_any = self.ik[arm].solve(T_tcp, seeds=ik_seeds(self.kin[arm], [s.arm_q[arm]]))
                if n_any is not None:
                    pairs = sc.colliding_pairs(n_any)
                    k = f"release pose in collision ({pairs[:2]})"
                else:
                    k = "release pose out of reach (no IK)"
                why[k] += 1
                continue
            lowered = self._lower_onto(s, arm, q_t, T_tcp, "release", support, obj, why)
            if lowered is None:
                continue
            s_t, t_tr, t_rel = lowered
            s_free = self.with_held(s_t, arm, None)
            r_ret, t_ret = self._line(s_free, arm, backed_off(T_obj, np.linalg.inv(T_tcp_obj)), "retreat",
                                      [(o, k) for o in [obj, *s.children(obj)] for k in gripper(arm)])
            if not r_ret.ok:
                why[f"retreat: {r_ret.reason}"] += 1
                continue
            return SkillResult(True, f"placed {obj}", [t_tr, t_rel, t_ret], self.with_arm(s_free, arm, r_ret.path[-1]))
        return self._fail("place", "release", arm, f"{obj} held {h[1]!r}: every placement failed: {dict(why)}", s)

    def _lower_onto(self, s: GeoState, arm: str, q_t, T_tcp: np.ndarray, phase: str, allowed,
                    obj: str, why: Counter):
        """Bring the held object to the tcp pose T_tcp (joints q_t) from APPROACH above it:
        transfer there, then the straight descent. Returns (state at the target, transfer
        trajectory, descent trajectory), or None with the reason counted in `why`."""
        s_t = self.with_arm(s, arm, q_t)
        r_up, _ = self._line(s_t, arm, make_T(None, (0, 0, APPROACH)) @ T_tcp, phase, allowed)
        if not r_up.ok:
            why[f"{phase} line: {r_up.reason}"] += 1
            return None
        r_tr, t_tr = self._goto(s, arm, r_up.path[-1], "transfer")
        if not r_tr.ok:
            why[f"transfer: {r_tr.reason}"] += 1
            return None
        _, snap, al = self.scene(self.with_arm(s, arm, r_up.path[-1]), [arm], allowed)
        return s_t, t_tr, self.traj(arm, phase, r_up.path[::-1], snap, [arm], al, obj)

    def assemble(self, s: GeoState, arm: str, box: str = "box", lid: str = "lid") -> SkillResult:
        """Put the held box, opening down, onto the lid lying on the table; lift both.

        The box's +z face (the lid side) meets the lid, so the box is turned over: a box held
        "bottom" (hand on its bottom face) has the hand above it and can do this; "top" cannot.
        """
        h = s.held.get(arm)
        if not h or h[0] != box:
            return self._fail("assemble", "precondition", arm, f"does not hold {box}", s)
        T_lid = T_from_pose(s.object_pose[lid])
        d = L.BOX_SIZE[2] / 2 + L.LID_SIZE[2] / 2
        T_box_lid_flip = make_T(rot_x(np.pi), (0, 0, 0))
        T_tcp_box = T_from_pose(s.grasp[arm])
        why: Counter[str] = Counter()
        for yaw in (0.0, np.pi):
            T_box = T_lid @ make_T(rot_z(yaw)) @ T_box_lid_flip @ make_T(None, (0, 0, -d))
            T_tcp = T_box @ np.linalg.inv(T_tcp_box)
            pairs = [(box, lid)] + [(lid, f) for f in FIXTURES]
            sc, _, al = self.scene(s, [arm], pairs)
            q_t = self.solve_ik(s, arm, T_tcp, sc, al)
            if q_t is None:
                why["no collision-free IK at the join pose"] += 1
                continue
            lowered = self._lower_onto(s, arm, q_t, T_tcp, "join", pairs, box, why)
            if lowered is None:
                continue
            s_t, t_tr, t_join = lowered
            T_box_lid = np.linalg.inv(T_box) @ T_lid
            s_j = self.with_attached(s_t, lid, box, T_box_lid)
            r_l, t_l = self._line(s_j, arm, make_T(None, (0, 0, APPROACH)) @ T_tcp, "lift", pairs)
            if not r_l.ok:
                why[f"lift: {r_l.reason}"] += 1
                continue
            return SkillResult(True, f"assembled {lid} onto {box}", [t_tr, t_join, t_l],
                               self.with_arm(s_j, arm, r_l.path[-1]))
        return self._fail("assemble", "join", arm, f"{box} held {h[1]!r}: {dict(why)}", s)

    def handover(self, s: GeoState, giver: str, taker: str, obj: str) -> SkillResult:
        """give (giver to the handover pose), take (taker approach + grasp with the other mode),
        release (giver opens and backs off along its tool axis)."""
        h = s.held.get(giver)
        if not h or h[0] != obj:
            return self._fail("handover", "precondition", giver, f"does not hold {obj}", s)
        if s.held.get(taker):
            return self._fail("handover", "precondition", taker, f"already holds {s.held[taker][0]}", s)
        T_tcp_obj = T_from_pose(s.grasp[giver])
        T_obj_gtcp = np.linalg.inv(T_tcp_obj)
        size = self.world.objects[obj].size
        mode_t = "bottom" if h[1] == "top" else "top"
        why: Counter[str] = Counter()
        pairs = handover_pairs(size, h[1], L.HANDOVER_XYZ, obj=obj)
        tried = set()
        for pr in pairs:
            gx = T_obj_gtcp[0, 3]
            if abs(gx) > 1e-6 and np.sign(pr.taker.T_obj_tcp[0, 3]) == np.sign(gx):
                continue
            key = (round(float(np.arctan2(pr.T_world_obj[1, 0], pr.T_world_obj[0, 0])), 3), pr.taker.label)
            if key in tried:
                continue
            tried.add(key)
            T_g = pr.T_world_obj @ T_obj_gtcp
            sc, _, al = self.scene(s, [giver])
            q_g = self.solve_ik(s, giver, T_g, sc, al)
            if q_g is None:
                why["giver: no collision-free IK at the handover pose"] += 1
                continue
            s_g = self.with_arm(s, giver, q_g)
            grip_t = [(o, k) for o in [obj, *s.children(obj)] for k in gripper(taker)]
            T_t = pr.T_world_obj @ pr.taker.T_obj_tcp
            sc_t, _, al_t = self.scene(s_g, [taker], grip_t)
            q_t = self.solve_ik(s_g, taker, T_t, sc_t, al_t)
            if q_t is None:
                why["taker: no collision-free IK at the grasp"] += 1
                continue
            r_back, _ = self._line(self.with_arm(s_g, taker, q_t), taker, backed_off(pr.T_world_obj, pr.taker.T_obj_tcp),
                                   "take", grip_t)
            if not r_back.ok:
                why[f"taker approach line: {r_back.reason}"] += 1
                continue
            r_give, t_give = self._goto(s, giver, q_g, "give")
            if not r_give.ok:
                why[f"give motion: {r_give.reason}"] += 1
                continue
            r_app, t_app = self._goto(s_g, taker, r_back.path[-1], "take_approach")
            if not r_app.ok:
                why[f"taker approach motion: {r_app.reason}"] += 1
                continue
            _, snap, al = self.scene(self.with_arm(s_g, taker, r_back.path[-1]), [taker], grip_t)
            t_take = self.traj(taker, "take", r_back.path[::-1], snap, [taker], al)
            s_both = self.with_arm(s_g, taker, q_t)
            s_new = self.with_held(self.with_held(s_both, giver, None), taker, obj, mode_t,
                                   np.linalg.inv(pr.taker.T_obj_tcp))
            grip_g = [(o, k) for o in [obj, *s.children(obj)] for k in gripper(giver)]
            r_ret, t_ret = self._line(s_new, giver, backed_off(pr.T_world_obj, T_obj_gtcp), "release", grip_g)
            if not r_ret.ok:
                why[f"giver retreat: {r_ret.reason}"] += 1
                continue
            return SkillResult(True, f"handed {obj} {giver}->{taker} ({mode_t})", [t_give, t_app, t_take, t_ret],
                               self.with_arm(s_new, giver, r_ret.path[-1]))
        return self._fail("handover", "take", f"{giver}->{taker}", f"{obj}: {why or 'no handover pair'}", s)

    def _tip(self, s: GeoState, arm: str) -> np.ndarray:
        """Bit tip (screwdriver's bottom end) in the tcp frame."""
        return T_from_pose(s.grasp[arm]) @ make_T(None, (0, 0, -L.SCREWDRIVER_SIZE[2] / 2))

    def pick_screw(self, s: GeoState, arm: str, screw: str) -> SkillResult:
        """approach (RRT above the screw), engage (bit tip down onto the head), lift (screw on the bit)."""
        h = s.held.get(arm)
        if not h or h[0] != "screwdriver":
            return self._fail("pick_screw", "precondition", arm, "does not hold the screwdriver", s)
        if screw in s.attached:
            return self._fail("pick_screw", "precondition", arm, f"{screw} is not in the magazine", s)
        T_screw = T_from_pose(s.object_pose[screw])
        T_head = make_T(None, T_screw[:3, 3] + (0, 0, L.SCREW_SIZE[2] / 2 + ENGAGE_GAP))
        T_tip_tcp = np.linalg.inv(self._tip(s, arm))
        contact = [("screwdriver", screw)]
        why: Counter[str] = Counter()
        for k in YAW_ORDER:
            T_tcp = T_head @ make_T(rot_z(2 * np.pi * k / 8)) @ T_tip_tcp
            sc, _, al = self.scene(s, [arm], contact)
            q_e = self.solve_ik(s, arm, T_tcp, sc, al)
            if q_e is None:
                why["no collision-free IK with the bit on the screw"] += 1
                continue
            s_e = self.with_arm(s, arm, q_e)
            T_up = make_T(None, (0, 0, 0.05)) @ T_tcp
            r_up, _ = self._line(s_e, arm, T_up, "engage", contact)
            if not r_up.ok:
                why[f"engage line: {r_up.reason}"] += 1
                continue
            r_app, t_app = self._goto(s, arm, r_up.path[-1], "approach")
            if not r_app.ok:
                why[f"approach: {r_app.reason}"] += 1
                continue
            _, snap, al = self.scene(self.with_arm(s, arm, r_up.path[-1]), [arm], contact)
            t_eng = self.traj(arm, "engage", r_up.path[::-1], snap, [arm], al, "screwdriver")
            T_sd = T_from_pose(s_e.object_pose["screwdriver"])
            s_a = self.with_attached(s_e, screw, "screwdriver", np.linalg.inv(T_sd) @ T_screw)
            r_l, t_l = self._line(s_a, arm, T_up, "lift", [(screw, "magazine"), *contact])
            if not r_l.ok:
                why[f"lift: {r_l.reason}"] += 1
                continue
            return SkillResult(True, f"{screw} on the bit", [t_app, t_eng, t_l], self.with_arm(s_a, arm, r_l.path[-1]))
        return self._fail("pick_screw", "engage", arm, f"{screw}: {dict(why)}", s)

    def screw_poses(self, s: GeoState, driver: str, box: str) -> list[np.ndarray]:
        """Candidate box poses for screwing: upright-ish at SCREWING_XYZ, tilted towards the
        driver (the driver's tool reach ends about 0.7 m up), the current pose first."""
        side = np.sign(L.ARM_BASE_XYZ[driver][1]) or 1.0
        out = []
        T_now = T_from_pose(s.object_pose[box])
        if np.linalg.norm(T_now[:3, 3] - L.SCREWING_XYZ) < 0.01 and T_now[2, 2] > np.cos(np.radians(55)):
            out.append(T_now)
        for th in SCREW_TILTS_DEG:
            for yaw in (0.0, np.pi / 2, np.pi, -np.pi / 2):
                out.append(make_T(rot_x(-side * np.radians(th)) @ rot_z(yaw), L.SCREWING_XYZ))
        return out

    def screw(self, s: GeoState, driver: str, holder: str, screw: str, hole_index: int) -> SkillResult:
        """present (holder brings the box "bottom" to SCREWING_XYZ), transfer (driver above the
        hole), insert (screw 3 cm clearance + 2 cm down along the hole axis), retreat (bit back
        out, the screw stays in the box)."""
        h = s.held.get(driver)
        if not h or h[0] != "screwdriver" or s.attached.get(screw, ("",))[0] != "screwdriver":
            return self._fail("screw", "precondition", driver, f"must hold the screwdriver with {screw} on the bit", s)
        hh = s.held.get(holder)
        if not hh or hh[1] != "bottom":
            return self._fail("screw", "precondition", holder, "must hold the box 'bottom'", s)
        if not 0 <= hole_index < len(self.holes.positions):
            return self._fail("screw", "precondition", driver, f"hole {hole_index} not in the layout", s)
        box = hh[0]
        T_tcp_box = T_from_pose(s.grasp[holder])
        T_tcp_screw = T_from_pose(s.grasp[driver]) @ T_from_pose(s.attached[screw][1])
        contact = [(screw, box), ("screwdriver", box), ("screwdriver", screw)] + \
            [(screw, c) for c in s.children(box)] + [("screwdriver", c) for c in s.children(box)]
        why: Counter[str] = Counter()

        def bump(k: str) -> None:
            why[k] += 1

        for T_box in self.screw_poses(s, driver, box):
            moved = not np.allclose(T_box, T_from_pose(s.object_pose[box]), atol=1e-6)
            if moved:
                sc_h, _, al_h = self.scene(s, [holder])
                q_h = self.solve_ik(s, holder, T_box @ np.linalg.inv(T_tcp_box), sc_h, al_h)
                if q_h is None:
                    bump("holder: no collision-free IK at the screwing pose")
                    continue
                s1 = self.with_arm(s, holder, q_h)
            else:
                s1 = s
            T_hole = T_box @ make_T(None, self.holes.positions[hole_index])
            q_in = T_in = None
            for k in YAW_ORDER:
                R = T_hole[:3, :3] @ rot_z(2 * np.pi * k / 8)
                T_in = make_T(R, T_hole[:3, 3] - T_hole[:3, 2] * (SCREW_DEPTH / 2)) @ np.linalg.inv(T_tcp_screw)
                sc, _, al = self.scene(s1, [driver], contact)
                q_in = self.solve_ik(s1, driver, T_in, sc, al)
                if q_in is not None:
                    break
            if q_in is None:
                bump("driver: no collision-free IK with the screw in the hole")
                continue
            s_in = self.with_arm(s1, driver, q_in)
            T_above = make_T(None, T_hole[:3, 2] * (SCREW_DEPTH + SCREW_CLEARANCE)) @ T_in
            r_up, _ = self._line(s_in, driver, T_above, "insert", contact)
            if not r_up.ok:
                bump(f"driver insert line: {r_up.reason}")
                continue
            trajs = []
            if moved:
                r_p, t_p = self._goto(s, holder, q_h, "present")
                if not r_p.ok:
                    bump(f"holder present motion: {r_p.reason}")
                    continue
                trajs.append(t_p)
            r_tr, t_tr = self._goto(s1, driver, r_up.path[-1], "transfer")
            if not r_tr.ok:
                bump(f"driver transfer: {r_tr.reason}")
                continue
            _, snap, al = self.scene(self.with_arm(s1, driver, r_up.path[-1]), [driver], contact)
            t_ins = self.traj(driver, "insert", r_up.path[::-1], snap, [driver], al, "screwdriver")
            T_screw_w = T_from_pose(s_in.object_pose[screw])
            s_done = self.with_attached(s_in, screw, box, np.linalg.inv(T_box) @ T_screw_w)
            r_r, t_r = self._line(s_done, driver, T_above, "retreat", contact)
            if not r_r.ok:
                bump(f"driver retreat: {r_r.reason}")
                continue
            return SkillResult(True, f"{screw} in hole {hole_index}", trajs + [t_tr, t_ins, t_r],
                               self.with_arm(s_done, driver, r_r.path[-1]))
        return self._fail("screw", "insert", f"{driver}/{holder}", f"{screw} hole {hole_index}: {dict(why)}", s)

    def localize_view(self, s: GeoState, arm: str, obj: str) -> SkillResult:
        """view: wrist camera (along the tool axis) VIEW_HEIGHT above the object, looking down."""
        T_obj = T_from_pose(s.object_pose[obj])
        why: Counter[str] = Counter()
        for yaw in (0.0, np.pi / 2, -np.pi / 2, np.pi):
            T = make_T(rot_z(yaw) @ np.diag([1.0, -1.0, -1.0]), T_obj[:3, 3] + (0, 0, VIEW_HEIGHT))
            sc, _, al = self.scene(s, [arm])
            q = self.solve_ik(s, arm, T, sc, al)
            if q is None:
                why["no collision-free IK"] += 1
                continue
            r, t = self._goto(s, arm, q, "view")
            if r.ok:
                return SkillResult(True, f"viewing {obj}", [t], self.with_arm(s, arm, q))
            why[r.reason] += 1
        return self._fail("localize_view", "view", arm, f"{obj}: {dict(why)}", s)


# ---------------------------------------------------------------------- module-level API
_DEFAULT: GeoSkills | None = None


def default_skills() -> GeoSkills:
    """One shared engine (kinematics, IK, collision world, cache) per process."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = GeoSkills()
    return _DEFAULT


def pick(state: GeoState, arm: str, obj: str, mode: str) -> SkillResult:
    return default_skills().pick(state, arm, obj, mode)


def place(state: GeoState, arm: str, obj: str, target_xyz_yaw) -> SkillResult:
    return default_skills().place(state, arm, obj, target_xyz_yaw)


def assemble(state: GeoState, arm: str, box: str = "box", lid: str = "lid") -> SkillResult:
    return default_skills().assemble(state, arm, box, lid)


def handover(state: GeoState, giver: str, taker: str, obj: str) -> SkillResult:
    return default_skills().handover(state, giver, taker, obj)


def pick_screw(state: GeoState, arm: str, screw: str) -> SkillResult:
    return default_skills().pick_screw(state, arm, screw)


def screw(state: GeoState, arm_driver: str, arm_holder: str, screw: str, hole_index: int) -> SkillResult:
    return default_skills().screw(state, arm_driver, arm_holder, screw, hole_index)


def localize_view(state: GeoState, arm: str, obj: str) -> SkillResult:
    return default_skills().localize_view(state, arm, obj)
