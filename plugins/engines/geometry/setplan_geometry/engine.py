"""The geometric engine: IK, collision-free motions and generic manipulation skills.

`GeoEngine(arms, objects)` holds the expensive, reusable parts (each arm's kinematics and IK
from its supplier's `ArmSpec`, the python-fcl world, the IK/motion cache) and offers skills
that take an immutable GeoState and return a SkillResult: ok, a precise reason when not
(skill, phase, arm, what failed), the joint trajectories per phase, and the new state.
Infeasibility is never an exception; it comes out of IK and collision checking, not rules.

The engine is one class of one job per module: this one holds the parts and the run's
bookkeeping (start_run, the search's choice, describe); primitives.py the cached IK and
motions with the world views; updates.py the state updates; skills.py pick, handover and
view; placing.py place with its descent and who steps aside; tooling.py engage and insert.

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

import numpy as np

from .arms import ArmMount
from .cache import GeoCache
from .placing import APPROACH, Placing
from .primitives import Primitives
from .se3 import T_from_pose, pose_from_T
from .shapes import shape_json
from .skills import HandSkills
from .state import GeoState, SkillResult
from .tooling import ToolSkills
from .updates import StateUpdates
from .world import ArmsModel, CollisionWorld, ObjectSpec

__all__ = ["APPROACH", "PLAN_CHECKS", "TRY_CHECKS", "GeoEngine"]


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


class GeoEngine(HandSkills, ToolSkills, Placing, Primitives, StateUpdates):
    """Kinematics, IK solvers, collision world and cache of one world, plus its skills.

    Args:
        arms: the world's arms (a supplier's ArmSpec at a base pose each).
        objects: every body by name (movable objects, fixtures, the table) with its shape.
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
        self.skill_runs: dict = {}          # (state key, skill, ids, choice, direct) -> this run's (SkillResult, choice)
        self._steps = itertools.count(1)    # the salts of the L2 steps' keys in `results` (never reused)
        self.choice: tuple | None = None    # (kind or None, index): the L2 search's choice (choose)
        self.direct_first = False           # the next motion only as a straight joint line (move)
        self.path_first = False             # the next motion's path is taken at once: not deferred
        self.motion_log: list = []          # (tag, how solved, seconds) per computed motion
        self.refuted: dict | None = None    # the running skill's refuted configuration (refute)
        self.subproblem = None              # the planner's sub-problem the history belongs to
        self.deferral = None                # deferral.py: searched motions planned by other processes
        self._pose_Ts: dict = {}            # pose -> its (read-only) matrix, shared by snapshots

    def gripper(self, arm: str) -> tuple[str, ...]:
        return self.arms.gripper(arm)

    def forget(self) -> None:
        """Drop what earlier queries taught (cache, experience, recent IK solutions, results):
        a benchmark's next run starts as a fresh engine would, without rebuilding it."""
        self.start_run()
        self.results.clear()

    def start_run(self) -> None:
        """What a new domain's planning starts from: no cached IK solutions or motions, no
        experience, so that it plans as a fresh process would (the L2
        networks' memory belongs to the run's world instance: network.NetworkMemory). The
        SkillResults behind earlier plans' worlds stay readable."""
        self.cache.clear()
        self.skill_runs.clear()
        self.motion_log.clear()
        self.begin_subproblem(None)

    def begin_subproblem(self, key) -> None:
        """A new sub-problem of the planner starts (`key`, its serial): recent IK solutions
        and via points learned from earlier motions are dropped, so that what a sub-problem
        finds depends on its start state, the run's seed and its own queries only - not on
        which sub-problems this process solved before (a worker's answer is the planner's).
        The cache stays: every entry's key holds all its value depends on (primitives.py)."""
        self.subproblem = key
        self.experience.clear()
        for mem in self.ik_memory.values():
            mem.clear()

    def history(self) -> tuple:
        """What the current sub-problem's queries taught (recent IK solutions, via points),
        to put back with `restore` after a run that must not teach (a probe)."""
        return ({a: list(m) for a, m in self.ik_memory.items()}, {t: list(v) for t, v in self.experience.items()})

    def restore(self, history: tuple) -> None:
        ik_memory, experience = history
        self.ik_memory = {a: list(m) for a, m in ik_memory.items()}
        self.experience = {t: list(v) for t, v in experience.items()}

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

    # ------------------------------------------------------------ the search's choice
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

    def refute(self, arm: str, what: str, q=None, pairs: Iterable = (), tcp: np.ndarray | None = None) -> None:
        """Note where a skill's candidate failed: the arm's joints `q` at the refuted pose (a
        colliding IK solution, a tcp line's first colliding state) with the colliding pairs,
        or, where no configuration exists (out of reach), the tcp target. The first
        configuration since `refuted` was cleared is kept (the first candidate tried), a
        target only until a configuration comes; the caller (network.py) clears it before a
        skill runs and hands it on with the skill's failure (OperatorFailure.detail)."""
        if self.refuted is not None and (self.refuted.get("q") is not None or q is None):
            return
        out: dict = {"arm": arm, "what": what}
        if q is not None:
            out["q"] = [round(float(v), 5) for v in np.asarray(q, float)]
            out["pairs"] = [list(p) for p in list(pairs)[:4]]
        if tcp is not None:
            out["tcp"] = [[round(float(v), 5) for v in row] for row in np.asarray(tcp, float)]
        self.refuted = out

    def no_ik(self, why: Counter, arm: str, what: str, tcp: np.ndarray, counted: str | None = None) -> None:
        """A candidate without collision-free IK at `tcp`: counted in the skill's reasons
        (under `counted`, else `what`) and noted as refuted at that target."""
        why[counted or what] += 1
        self.refute(arm, what, tcp=tcp)

    def refute_line(self, s: GeoState, arm: str, r, what: str) -> None:
        """`refute` at a failed tcp line's first colliding state (MotionResult.blocked_at)."""
        if r.blocked_at is not None:
            self.refute(arm, what, r.blocked_at, r.blocked_by)

    def carried(self, s: GeoState, obj: str) -> list[str]:
        """The object and everything attached to it (they move together)."""
        return [obj, *s.children(obj)]

    # ------------------------------------------------------------ description
    def describe(self, s: GeoState, colors: Mapping[str, str] | None = None,
                 fixed: Iterable[str] = ()) -> dict:
        """The world as JSON: arms (URDF file, package dirs, base pose, joint order, tcp frame,
        finger joints) and objects (shape: shapes.shape_json, world pose, fixed or not, colour)."""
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
            o = {"name": name, **shape_json(spec.body), "pose": T_list(T_from_pose(s.object_pose[name])),
                 "fixed": name in fixed}
            if colors and name in colors:
                o["color"] = colors[name]
            objects.append(o)
        held = {a: [h[0], T_list(T_from_pose(s.grasp[a]))] for a, h in s.held.items() if h}
        attached = {c: [p, T_list(T_from_pose(T))] for c, (p, T) in s.attached.items()}
        return {"arms": arms, "objects": objects, "held": held, "attached": attached}
