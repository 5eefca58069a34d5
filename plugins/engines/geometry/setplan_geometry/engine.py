"""The geometric engine: IK, collision-free motions and generic manipulation skills.

`GeoEngine(arms, objects)` holds the expensive, reusable parts (each arm's kinematics and IK
from its supplier's `ArmSpec`, the python-fcl world, the IK/motion cache) and offers skills
that take an immutable GeoState and return a SkillResult: ok, a precise reason when not
(skill, phase, arm, what failed), the joint trajectories per phase, and the new state.
Infeasibility is never an exception; it comes out of IK and collision checking, not rules.

The skills are generic: which object, which grasps (the arm supplier's generators), where to
put it, which contacts are allowed are the caller's (a cell's geometric operators) to say.
- pick(s, arm, obj, mode, grasps): approach, grasp (tool line in), lift
- place(s, arm, obj, T_candidates): transfer above, lower, open, retreat
- lower_onto(...): the transfer + straight descent that place and joining share
- handover(s, giver, taker, obj, pairs, taker_mode): both arms, complementary grasps
- engage(s, arm, tool, part, T_tool_tip): a tool tip onto a part's +z end, the part attached
- insert(s, arm, part, into, T_target): a part on the tool along the target's z axis
- view(s, arm, obj): a wrist camera along the tool axis above an object
`describe(s)` returns the world as JSON (arms with URDF and base, objects with shape and pose).
"""
from __future__ import annotations

import itertools
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace

import numpy as np

from .arms import ArmMount
from .cache import GeoCache
from .motion import MotionResult, plan, segment_valid, tcp_line
from .se3 import T_from_pose, make_T, pose_from_T, rot_z
from .state import GeoState, SkillResult, Trajectory
from .world import ArmsModel, CollisionWorld, ObjectSpec, Scene, WorldSnapshot

APPROACH = 0.08          # m: pre-grasp distance along the tool axis, lift height
VIEW_HEIGHT = 0.30       # m: wrist camera above the object
# Tool yaw candidates about an insertion axis (k * 45 deg): square-on first.
YAW_ORDER = (0, 2, 4, 6, 1, 3, 5, 7)
IK_MEMORY = 4            # recent IK solutions per arm used as extra seeds


def backed_off(T_obj: np.ndarray, T_obj_tcp: np.ndarray, retreat: np.ndarray, dist: float = APPROACH) -> np.ndarray:
    """tcp pose `dist` away from the grasp T_obj @ T_obj_tcp along `retreat` (object frame)."""
    T = (T_obj @ T_obj_tcp).copy()
    T[:3, 3] += T_obj[:3, :3] @ retreat * dist
    return T


class _OnFirstUse(dict):
    """A dict whose values are made by their factory when first read."""

    def __init__(self, factories: dict) -> None:
        super().__init__()
        self._factories = factories

    def __missing__(self, key):
        value = self[key] = self._factories[key]()
        return value


# RRTConnect's work per motion query (state checks): about 3 s in tries of 0.75 s on one idle
# core of the development machine (16k checks/s), the same outcome however loaded it is
PLAN_CHECKS = 48_000
TRY_CHECKS = 12_000


class GeoEngine:
    """Kinematics, IK solvers, collision world and cache of one world, plus its skills.

    Args:
        arms: the world's arms (a supplier's ArmSpec at a base pose each).
        objects: every box-shaped body by name (movable objects, fixtures, the table).
        supports: bodies a part may touch when set down or lifted (the table, fixtures).
        margin: padding kept between bodies while planning [m].
        finger_width: finger opening per held object (default: half its y side).
    """

    def __init__(self, arms: Sequence[ArmMount], objects: Mapping[str, ObjectSpec], supports: Iterable[str] = (),
                 margin: float = 0.01, seed: int = 0, plan_time: float = 12.0, try_time: float = 0.75,
                 n_experience: int = 3, finger_width: Mapping[str, float] | None = None,
                 plan_checks: int | None = PLAN_CHECKS, try_checks: int = TRY_CHECKS) -> None:
        self.mounts = {a.name: a for a in arms}
        self.spec = {a.name: a.spec for a in arms}
        self.kin = {a.name: a.spec.kinematics(a.name, a.T_base) for a in arms}
        # an IK solver costs seconds to build (placo loads the URDF): made on first use, so
        # composing a domain stays cheap and planning pays for the arms it moves
        self.ik = _OnFirstUse({a.name: (lambda a=a, k=k: a.spec.ik(self.kin[a.name], restarts=10, seed=seed + k))
                               for k, a in enumerate(arms)})
        self.arms = ArmsModel(arms)
        self.world = CollisionWorld(self.arms, dict(objects), margin)
        self.supports = tuple(supports)
        self.finger_width = dict(finger_width or {})
        self.cache = GeoCache()
        self.seed = seed
        # an RRT query's budget: plan_checks state checks in tries of try_checks (None: time,
        # plan_time s in tries of try_time s); with plan_checks the clock decides nothing
        self.plan_time = plan_time
        self.try_time = try_time
        self.plan_checks, self.try_checks = plan_checks, try_checks
        self.n_experience = n_experience
        self.ik_memory: dict[str, list[np.ndarray]] = {a: [] for a in self.mounts}
        self.experience: dict = {}          # (arm, phase, held) -> recent interior waypoints
        self.results: dict = {}             # output state key -> SkillResult (filled by the twins)
        self._steps = itertools.count(1)    # the salts of the L2 steps' keys in `results` (never reused)
        self.choice: tuple | None = None    # (kind or None, index): the L2 search's choice (choose)
        self.direct_first = False           # the next motion only as a straight joint line (move)
        self.motion_log: list = []          # (tag, how solved, seconds) per computed motion

    def gripper(self, arm: str) -> tuple[str, ...]:
        return self.arms.gripper(arm)

    def forget(self) -> None:
        """Drop what earlier queries taught (cache, experience, recent IK solutions, results):
        a benchmark's next run starts as a fresh engine would, without rebuilding it."""
        self.start_run()
        self.results.clear()

    def start_run(self) -> None:
        """What a new domain's planning starts from: no cached IK solutions or motions, no
        experience, the IK restarts afresh, so that it plans as a fresh process would (the L2
        networks' memory belongs to the run's world instance: network.NetworkMemory). The
        SkillResults behind earlier plans' worlds stay readable."""
        self.cache.clear()
        self.experience.clear()
        self.motion_log.clear()
        for mem in self.ik_memory.values():
            mem.clear()
        for k, name in enumerate(self.mounts):          # the IK restarts' random streams afresh
            ik = dict.get(self.ik, name)
            if ik is not None and hasattr(ik, "rng"):
                ik.rng = np.random.default_rng(self.seed + k)

    def next_step(self) -> int:
        """A new salt for an L2 step's record in `results`: unique for this engine's lifetime,
        so that runs sharing the (cached) engine never overwrite each other's records."""
        return next(self._steps)

    def retreat_dir(self, arm: str, T_obj_tcp: np.ndarray) -> np.ndarray:
        """Where the open hand backs off a grasp (object frame): the supplier's rule, else -z."""
        fn = self.spec[arm].retreat
        return fn(T_obj_tcp) if fn is not None else -T_obj_tcp[:3, 2]

    def ready_state(self, object_T: Mapping[str, np.ndarray]) -> GeoState:
        """Arms at their ready posture, nothing held, objects at the given world poses."""
        return GeoState({a: tuple(float(v) for v in self.kin[a].q_ready) for a in self.mounts},
                        {n: pose_from_T(T) for n, T in object_T.items()},
                        {a: None for a in self.mounts}, {a: None for a in self.mounts})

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
            finger[arm] = self.finger_width.get(obj, self.world.objects[obj].size[1] / 2)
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
            seeds = self.spec[arm].ik_seeds(self.kin[arm], [s.arm_q[arm], *extra_seeds, *self.ik_memory[arm]])
            q = self.ik[arm].solve(T, seeds=seeds, accept=scene.valid)
            if q is not None:
                mem = self.ik_memory[arm]
                mem.insert(0, q)
                del mem[IK_MEMORY:]
            return q

        return self.cache.get_or_compute("ik", key, compute)

    def in_the_way(self, s: GeoState, arm: str, T: np.ndarray, scene: Scene) -> tuple[np.ndarray | None, set[str]]:
        """Why `arm` has no collision-free IK at T: a solution that ignores collisions (None:
        out of reach) and the other arms it collides with there (which could step aside)."""
        q = self.ik[arm].solve(T, seeds=self.spec[arm].ik_seeds(self.kin[arm], [s.arm_q[arm]]))
        return q, (scene.colliding_arms(q) if q is not None else set())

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
        if self.direct_first:               # the L2 search asked for a direct reach: this motion
            self.direct_first = False       # is a straight joint line or nothing (network.py)
            q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
            if scene.valid(q0) and scene.valid(q1) and segment_valid(scene, q0, q1):
                return MotionResult(True, np.stack([q0, q1]), "straight line", 0.0, True)
            return MotionResult(False, None, "no straight joint line (a via point may help)")
        key = ("motion", scene.moving, s.key(), allowed, np.asarray(q0), np.asarray(q1))

        def compute() -> MotionResult:
            r = plan(scene, q0, q1, self.plan_time, self.seed + 1, vias=self.vias(tag, scene, q0, q1),
                     try_time=self.try_time, max_checks=self.plan_checks, try_checks=self.try_checks)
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

    def traj(self, arm, phase, path, snap, moving, allowed, attached=None, events=()) -> Trajectory:
        return Trajectory(arm, phase, np.asarray(path, float), attached, snap, tuple(moving), allowed, tuple(events))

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

    def choose(self, kind: str, candidates) -> list:
        """The candidates a skill tries, in the caller's order: all of them, or only the one
        the geometric level's search chose (`self.choice` = (kind, index); a kind of None
        takes the skill's first candidate set and records its kind). See network.py."""
        out = list(candidates)
        if self.choice is None:
            return out
        want, k = self.choice
        if want is None:
            want = kind
            self.choice = (kind, k)
        return out[k:k + 1] if want == kind else out

    @staticmethod
    def fail(skill: str, phase: str, arm: str, what: str, s: GeoState, trajs=()) -> SkillResult:
        return SkillResult(False, f"{skill}: phase '{phase}', arm {arm}: {what}", list(trajs), s)

    def carried(self, s: GeoState, obj: str) -> list[str]:
        """The object and everything attached to it (they move together)."""
        return [obj, *s.children(obj)]

    # ------------------------------------------------------------ skills
    def pick(self, s: GeoState, arm: str, obj: str, mode: str, grasps: Sequence, support: Iterable[str] = (),
             allow: Iterable = ()) -> SkillResult:
        """approach (motion to APPROACH before the grasp), grasp (tool line in, the gripper
        closes), lift (APPROACH up). `grasps`: candidates with T_obj_tcp, finger and label;
        `support`: bodies the object may touch while it is lifted off them; `allow`: more
        contact pairs for the grasp (e.g. finger tips just above the table at a thin part)."""
        if s.held.get(arm):
            return self.fail("pick", "precondition", arm, f"already holds {s.held[arm][0]}", s)
        if s.holder_of(obj):
            return self.fail("pick", "precondition", arm, f"{obj} is held by {s.holder_of(obj)}", s)
        if not grasps:
            return self.fail("pick", "grasp", arm, f"no grasp for {obj} mode {mode!r}", s)
        T_obj = T_from_pose(s.object_pose[obj])
        grip = [(o, k) for o in self.carried(s, obj) for k in self.gripper(arm)] + list(allow)   # what is attached moves with it
        lift_ok = [(obj, f) for f in (*self.supports, *support)] + list(allow)
        why: Counter[str] = Counter()
        for g in self.choose("grasp", grasps):
            T_g = T_obj @ g.T_obj_tcp
            T_pre = backed_off(T_obj, g.T_obj_tcp, self.retreat_dir(arm, g.T_obj_tcp))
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
            close = {"kind": "close", "when": "after", "arm": arm, "object": obj, "width": 2 * g.finger}
            t_grasp = self.traj(arm, "grasp", r_back.path[::-1], snap_pre, [arm], al_pre, events=[close])
            s_held = self.with_held(s_g, arm, obj, mode, np.linalg.inv(g.T_obj_tcp))
            T_lift = make_T(None, (0, 0, APPROACH)) @ T_g
            r_lift, t_lift = self._line(s_held, arm, T_lift, "lift", lift_ok)
            if not r_lift.ok:
                why[f"lift: {r_lift.reason}"] += 1
                continue
            return SkillResult(True, f"picked {obj} ({g.label})", [t_app, t_grasp, t_lift],
                               self.with_arm(s_held, arm, r_lift.path[-1]))
        return self.fail("pick", "grasp", arm, f"{obj} mode {mode!r}: all {len(grasps)} grasps failed: {dict(why)}", s)

    def place(self, s: GeoState, arm: str, obj: str, targets: Sequence[np.ndarray], support: Iterable[str] = (),
              skill: str = "place", allow: Iterable = ()) -> SkillResult:
        """transfer (motion to APPROACH above), release (down onto the support, the gripper
        opens), retreat (tool line out). `targets`: candidate world poses of the object, tried
        in order; `support`: bodies it may touch besides the engine's supports; `allow`: more
        contact pairs while it is lowered and released. Where every target fails and another arm
        blocked a release pose or descent (one that has just handed the object over stands next
        to it; or one holding a workpiece while a tool is put back), that arm first steps aside
        to its ready posture ("aside", with its load) and the targets are tried again - unless
        it holds a body the object is put onto or may touch."""
        h = s.held.get(arm)
        if not h or h[0] != obj:
            return self.fail(skill, "precondition", arm, f"does not hold {obj}", s)
        support, allow = tuple(support), list(allow)
        why: Counter[str] = Counter()
        in_the_way: set[str] = set()
        placed = self._place_once(s, arm, obj, targets, support, allow, why, in_the_way)
        if placed is not None:
            return placed
        bearing = set(support) | {b for pair in allow for b in pair}
        for other in sorted(in_the_way):
            load = s.held.get(other)
            if load and bearing & set(self.carried(s, load[0])):
                continue                    # it holds what the object is put onto or against
            r_aside, t_aside = self._goto(s, other, self.kin[other].q_ready, "aside")
            if not r_aside.ok:
                why[f"{other} aside: {r_aside.reason}"] += 1
                continue
            placed = self._place_once(self.with_arm(s, other, r_aside.path[-1]), arm, obj, targets, support,
                                      allow, why, set())
            if placed is not None:
                return replace(placed, reason=f"{placed.reason} ({other} stepped aside)",
                               trajectories=[t_aside, *placed.trajectories])
        return self.fail(skill, "release", arm, f"{obj} held {h[1]!r}: every placement failed: {dict(why)}", s)

    def _place_once(self, s: GeoState, arm: str, obj: str, targets: Sequence[np.ndarray], support: Iterable[str],
                    allow: Iterable, why: Counter, in_the_way: set[str]) -> SkillResult | None:
        """One pass of `place` over the targets from `s`; None with the reasons counted in
        `why` and the other arms whose bodies block a release pose or descent added to
        `in_the_way`."""
        T_tcp_obj = T_from_pose(s.grasp[arm])
        allow = list(allow)
        rest = [(o, f) for o in self.carried(s, obj) for f in (*self.supports, *support)] + allow
        for T_obj in self.choose("placement", targets):
            T_tcp = T_obj @ np.linalg.inv(T_tcp_obj)
            sc, _, al = self.scene(s, [arm], rest)
            q_t = self.solve_ik(s, arm, T_tcp, sc, al)
            if q_t is None:
                n_any, arms = self.in_the_way(s, arm, T_tcp, sc)
                if n_any is not None:
                    k = f"release pose in collision ({sc.colliding_pairs(n_any)[:2]})"
                    in_the_way.update(arms)
                else:
                    k = "release pose out of reach (no IK)"
                why[k] += 1
                continue
            opened = {"kind": "open", "when": "after", "arm": arm}
            lowered = self.lower_onto(s, arm, q_t, T_tcp, "release", rest, obj, why, events=[opened],
                                      in_the_way=in_the_way)
            if lowered is None:
                continue
            s_t, t_tr, t_rel = lowered
            s_free = self.with_held(s_t, arm, None)
            T_obj_tcp = np.linalg.inv(T_tcp_obj)
            r_ret, t_ret = self._line(s_free, arm, backed_off(T_obj, T_obj_tcp, self.retreat_dir(arm, T_obj_tcp)),
                                      "retreat", [(o, k) for o in self.carried(s, obj) for k in self.gripper(arm)]
                                      + allow)
            if not r_ret.ok:
                why[f"retreat: {r_ret.reason}"] += 1
                continue
            return SkillResult(True, f"placed {obj}", [t_tr, t_rel, t_ret], self.with_arm(s_free, arm, r_ret.path[-1]))
        return None

    def lower_onto(self, s: GeoState, arm: str, q_t, T_tcp: np.ndarray, phase: str, allowed,
                   obj: str, why: Counter, events=(), in_the_way: set[str] | None = None):
        """Bring the held object to the tcp pose T_tcp (joints q_t) from APPROACH above it:
        transfer there, then the straight descent. Returns (state at the target, transfer
        trajectory, descent trajectory), or None with the reason counted in `why` (and the
        other arms that block the descent added to `in_the_way`)."""
        s_t = self.with_arm(s, arm, q_t)
        r_up, _ = self._line(s_t, arm, make_T(None, (0, 0, APPROACH)) @ T_tcp, phase, allowed)
        if not r_up.ok:
            why[f"{phase} line: {r_up.reason}"] += 1
            if in_the_way is not None and r_up.blocked_at is not None:
                in_the_way.update(self.scene(s_t, [arm], allowed)[0].colliding_arms(r_up.blocked_at))
            return None
        r_tr, t_tr = self._goto(s, arm, r_up.path[-1], "transfer")
        if not r_tr.ok:
            why[f"transfer: {r_tr.reason}"] += 1
            return None
        _, snap, al = self.scene(self.with_arm(s, arm, r_up.path[-1]), [arm], allowed)
        return s_t, t_tr, self.traj(arm, phase, r_up.path[::-1], snap, [arm], al, obj, events)

    def handover(self, s: GeoState, giver: str, taker: str, obj: str, pairs: Sequence, taker_mode: str) \
            -> SkillResult:
        """give (giver to the handover pose), take (taker approach + grasp, the taker's gripper
        closes), release (giver opens and backs off). `pairs`: candidates with T_world_obj and
        the taker's grasp; the giver keeps the grasp it has."""
        h = s.held.get(giver)
        if not h or h[0] != obj:
            return self.fail("handover", "precondition", giver, f"does not hold {obj}", s)
        if s.held.get(taker):
            return self.fail("handover", "precondition", taker, f"already holds {s.held[taker][0]}", s)
        T_tcp_obj = T_from_pose(s.grasp[giver])
        T_obj_gtcp = np.linalg.inv(T_tcp_obj)
        why: Counter[str] = Counter()
        tried, viable = set(), []
        for pr in pairs:
            gx = T_obj_gtcp[0, 3]
            if abs(gx) > 1e-6 and np.sign(pr.taker.T_obj_tcp[0, 3]) == np.sign(gx):
                continue
            key = (round(float(np.arctan2(pr.T_world_obj[1, 0], pr.T_world_obj[0, 0])), 3), pr.taker.label)
            if key in tried:
                continue
            tried.add(key)
            viable.append(pr)
        for pr in self.choose("handover", viable):
            T_g = pr.T_world_obj @ T_obj_gtcp
            sc, _, al = self.scene(s, [giver])
            q_g = self.solve_ik(s, giver, T_g, sc, al)
            if q_g is None:
                why["giver: no collision-free IK at the handover pose"] += 1
                continue
            s_g = self.with_arm(s, giver, q_g)
            grip_t = [(o, k) for o in self.carried(s, obj) for k in self.gripper(taker)]
            T_t = pr.T_world_obj @ pr.taker.T_obj_tcp
            sc_t, _, al_t = self.scene(s_g, [taker], grip_t)
            q_t = self.solve_ik(s_g, taker, T_t, sc_t, al_t)
            if q_t is None:
                why["taker: no collision-free IK at the grasp"] += 1
                continue
            back = backed_off(pr.T_world_obj, pr.taker.T_obj_tcp, self.retreat_dir(taker, pr.taker.T_obj_tcp))
            r_back, _ = self._line(self.with_arm(s_g, taker, q_t), taker, back, "take", grip_t)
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
            close = {"kind": "close", "when": "after", "arm": taker, "object": obj, "width": 2 * pr.taker.finger}
            t_take = self.traj(taker, "take", r_back.path[::-1], snap, [taker], al, events=[close])
            s_both = self.with_arm(s_g, taker, q_t)
            s_new = self.with_held(self.with_held(s_both, giver, None), taker, obj, taker_mode,
                                   np.linalg.inv(pr.taker.T_obj_tcp))
            grip_g = [(o, k) for o in self.carried(s, obj) for k in self.gripper(giver)]
            r_ret, t_ret = self._line(s_new, giver, backed_off(pr.T_world_obj, T_obj_gtcp,
                                                               self.retreat_dir(giver, T_obj_gtcp)), "release", grip_g)
            if not r_ret.ok:
                why[f"giver retreat: {r_ret.reason}"] += 1
                continue
            t_ret = replace(t_ret, events=({"kind": "open", "when": "before", "arm": giver},))
            return SkillResult(True, f"handed {obj} {giver}->{taker} ({taker_mode})", [t_give, t_app, t_take, t_ret],
                               self.with_arm(s_new, giver, r_ret.path[-1]))
        return self.fail("handover", "take", f"{giver}->{taker}", f"{obj}: {why or 'no handover pair'}", s)

    def engage(self, s: GeoState, arm: str, tool: str, part: str, T_tool_tip: np.ndarray, gap: float = 0.0,
               rise: float = 0.05, support: Iterable[str] = ()) -> SkillResult:
        """approach (motion above the part), engage (the tool tip, T_tool_tip in the held tool's
        frame, down onto the part's +z end, `gap` above it), lift (`rise` up, the part on the
        tip). The executor attaches the part when the tip reaches it."""
        h = s.held.get(arm)
        if not h or h[0] != tool:
            return self.fail("engage", "precondition", arm, f"does not hold {tool}", s)
        if part in s.attached:
            return self.fail("engage", "precondition", arm, f"{part} is attached to {s.attached[part][0]}", s)
        T_part = T_from_pose(s.object_pose[part])
        half = self.world.objects[part].size[2] / 2
        # the tool's yaw candidates turn with the part (a screw turned with its magazine keeps the
        # clearance to its neighbours that the square-on yaw was laid out for)
        T_end = make_T(rot_z(float(np.arctan2(T_part[1, 0], T_part[0, 0]))), T_part[:3, 3] + (0, 0, half + gap))
        T_tip_tcp = np.linalg.inv(T_from_pose(s.grasp[arm]) @ T_tool_tip)
        contact = [(tool, part)]
        why: Counter[str] = Counter()
        for k in YAW_ORDER:
            T_tcp = T_end @ make_T(rot_z(2 * np.pi * k / 8)) @ T_tip_tcp
            sc, _, al = self.scene(s, [arm], contact)
            q_e = self.solve_ik(s, arm, T_tcp, sc, al)
            if q_e is None:
                why["no collision-free IK with the tip on the part"] += 1
                continue
            s_e = self.with_arm(s, arm, q_e)
            T_up = make_T(None, (0, 0, rise)) @ T_tcp
            r_up, _ = self._line(s_e, arm, T_up, "engage", contact)
            if not r_up.ok:
                why[f"engage line: {r_up.reason}"] += 1
                continue
            r_app, t_app = self._goto(s, arm, r_up.path[-1], "approach")
            if not r_app.ok:
                why[f"approach: {r_app.reason}"] += 1
                continue
            _, snap, al = self.scene(self.with_arm(s, arm, r_up.path[-1]), [arm], contact)
            attach = {"kind": "attach", "when": "after", "part": part, "tool": tool, "T_tool_tip": T_tool_tip}
            t_eng = self.traj(arm, "engage", r_up.path[::-1], snap, [arm], al, tool, [attach])
            T_tool = T_from_pose(s_e.object_pose[tool])
            s_a = self.with_attached(s_e, part, tool, np.linalg.inv(T_tool) @ T_part)
            r_l, t_l = self._line(s_a, arm, T_up, "lift", [(part, f) for f in (*self.supports, *support)] + contact)
            if not r_l.ok:
                why[f"lift: {r_l.reason}"] += 1
                continue
            return SkillResult(True, f"{part} on the {tool}", [t_app, t_eng, t_l], self.with_arm(s_a, arm, r_l.path[-1]))
        return self.fail("engage", "engage", arm, f"{part}: {dict(why)}", s)

    def insert(self, s: GeoState, arm: str, part: str, into: str, T_target: np.ndarray, depth: float,
               clearance: float, contact: Iterable, before: Sequence[tuple[GeoState, str, np.ndarray, str]] = (),
               why: Counter | None = None, T_rel: np.ndarray | None = None):
        """transfer (the arm above the target), insert (the part on its tool `clearance` +
        `depth` along the target's z axis, down to half its length in), retreat (the tool back
        out, the part stays in `into`). `before`: motions (state, arm, joint goal, phase) that
        run first, e.g. a holder presenting the workpiece; `s` is the state after them.
        `T_rel`: target in `into`'s frame, for the executor (default from the poses).
        Returns the SkillResult, or None with the reason counted in `why`."""
        why = why if why is not None else Counter()
        contact = list(contact)
        tool = s.attached[part][0]
        T_tcp_part = T_from_pose(s.grasp[arm]) @ T_from_pose(s.attached[part][1])
        q_in = T_in = None
        for k in YAW_ORDER:
            R = T_target[:3, :3] @ rot_z(2 * np.pi * k / 8)
            T_in = make_T(R, T_target[:3, 3] - T_target[:3, 2] * (depth / 2)) @ np.linalg.inv(T_tcp_part)
            sc, _, al = self.scene(s, [arm], contact)
            q_in = self.solve_ik(s, arm, T_in, sc, al)
            if q_in is not None:
                break
        if q_in is None:
            why[f"{arm}: no collision-free IK with the part in the target"] += 1
            return None
        s_in = self.with_arm(s, arm, q_in)
        T_above = make_T(None, T_target[:3, 2] * (depth + clearance)) @ T_in
        r_up, _ = self._line(s_in, arm, T_above, "insert", contact)
        if not r_up.ok:
            why[f"insert line: {r_up.reason}"] += 1
            return None
        trajs = []
        for s_b, arm_b, q_b, phase in before:
            r_b, t_b = self._goto(s_b, arm_b, q_b, phase)
            if not r_b.ok:
                why[f"{phase} motion: {r_b.reason}"] += 1
                return None
            trajs.append(t_b)
        r_tr, t_tr = self._goto(s, arm, r_up.path[-1], "transfer")
        if not r_tr.ok:
            why[f"transfer: {r_tr.reason}"] += 1
            return None
        T_into = T_from_pose(s.object_pose[into])
        T_rel = np.linalg.inv(T_into) @ T_target if T_rel is None else T_rel
        _, snap, al = self.scene(self.with_arm(s, arm, r_up.path[-1]), [arm], contact)
        ev = {"kind": "insert", "when": "during", "part": part, "into": into, "T_into_target": T_rel}
        t_ins = self.traj(arm, "insert", r_up.path[::-1], snap, [arm], al, tool, [ev])
        T_part_w = T_from_pose(s_in.object_pose[part])
        s_done = self.with_attached(s_in, part, into, np.linalg.inv(T_into) @ T_part_w)
        r_r, t_r = self._line(s_done, arm, T_above, "retreat", contact)
        if not r_r.ok:
            why[f"retreat: {r_r.reason}"] += 1
            return None
        return SkillResult(True, f"{part} into {into}", trajs + [t_tr, t_ins, t_r],
                           self.with_arm(s_done, arm, r_r.path[-1]))

    def view(self, s: GeoState, arm: str, obj: str, height: float = VIEW_HEIGHT) -> SkillResult:
        """view: the wrist camera (along the tool axis) `height` above the object, looking down."""
        T_obj = T_from_pose(s.object_pose[obj])
        why: Counter[str] = Counter()
        for yaw in self.choose("view", (0.0, np.pi / 2, -np.pi / 2, np.pi)):
            T = make_T(rot_z(yaw) @ np.diag([1.0, -1.0, -1.0]), T_obj[:3, 3] + (0, 0, height))
            sc, _, al = self.scene(s, [arm])
            q = self.solve_ik(s, arm, T, sc, al)
            if q is None:
                why["no collision-free IK"] += 1
                continue
            r, t = self._goto(s, arm, q, "view")
            if r.ok:
                t = replace(t, events=({"kind": "localize", "when": "before", "object": obj, "arm": arm},))
                return SkillResult(True, f"viewing {obj}", [t], self.with_arm(s, arm, q))
            why[r.reason] += 1
        return self.fail("localize_view", "view", arm, f"{obj}: {dict(why)}", s)

    # ------------------------------------------------------------ description
    def describe(self, s: GeoState, colors: Mapping[str, str] | None = None,
                 fixed: Iterable[str] = ()) -> dict:
        """The world as JSON: arms (URDF file, package dirs, base pose, joint order, tcp frame,
        finger joints) and objects (shape, full size, world pose, fixed or not, colour)."""
        def T_list(T) -> list:
            return [[round(float(v), 6) for v in row] for row in np.asarray(T, float)]

        arms = [{"name": n, "model": m.spec.model, "urdf": m.spec.urdf, "srdf": m.spec.srdf,
                 "package_dirs": [m.spec.package_dir], "base": T_list(m.T_base), "joints": list(m.spec.arm_joints),
                 "q": [round(float(v), 6) for v in s.arm_q[n]], "tcp": m.spec.tcp_frame,
                 "fixed": {j: m.spec.finger_open for j in m.spec.finger_joints}} for n, m in self.mounts.items()]
        fixed = set(fixed) | set(self.supports)
        objects = []
        for name, spec in self.world.objects.items():
            if name not in s.object_pose:
                continue
            o = {"name": name, "shape": "box", "size": [float(v) for v in spec.size],
                 "pose": T_list(T_from_pose(s.object_pose[name])), "fixed": name in fixed}
            if colors and name in colors:
                o["color"] = colors[name]
            objects.append(o)
        held = {a: [h[0], T_list(T_from_pose(s.grasp[a]))] for a, h in s.held.items() if h}
        attached = {c: [p, T_list(T_from_pose(T))] for c, (p, T) in s.attached.items()}
        return {"arms": arms, "objects": objects, "held": held, "attached": attached}
