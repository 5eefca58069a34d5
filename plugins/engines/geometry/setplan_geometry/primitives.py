"""The engine's cached primitives: what the skills are built of.

World views (a GeoState as a collision snapshot and a `Scene` of the moving arms), IK through
the cache (seeded with the current joints and recent solutions), joint motions (a straight
line, via points, RRT; through the cache, remembering good via points per phase) and straight
tcp lines, and the trajectories they make. A mixin of GeoEngine: it reads the engine's arms,
kinematics, IK solvers, collision world and cache (engine.py).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from .deferral import Ref
from .motion import NO_STRAIGHT, MotionResult, direct, plan, segment_valid, tcp_line
from .scene import Scene
from .se3 import T_from_pose
from .state import GeoState, Trajectory
from .world import WorldSnapshot

IK_MEMORY = 4            # recent IK solutions per arm used as extra seeds


class Primitives:
    """World views, cached IK and motions, straight lines, and trajectories of a GeoEngine."""

    # ------------------------------------------------------------ world views
    def snapshot(self, s: GeoState) -> WorldSnapshot:
        """The state as a collision snapshot: made once per (immutable) state, and read-only
        (its pose matrices are shared with other snapshots where a pose did not change)."""
        memo = s.__dict__.get("_snap_memo")
        if memo is not None and memo[0] == id(self):
            return memo[1]
        snap = self._snapshot(s)
        object.__setattr__(s, "_snap_memo", (id(self), snap))
        return snap

    def _pose_T(self, p) -> np.ndarray:
        T = self._pose_Ts.get(p)
        if T is None:
            if len(self._pose_Ts) > 50_000:
                self._pose_Ts.clear()
            T = self._pose_Ts[p] = T_from_pose(p)
            T.flags.writeable = False
        return T

    def _snapshot(self, s: GeoState) -> WorldSnapshot:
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
                             {n: self._pose_T(p) for n, p in s.object_pose.items()}, held, finger)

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
        # the key holds every seed: the answer is a function of the key (and the run's seed)
        memory = tuple(np.asarray(e) for e in self.ik_memory[arm])
        key = ("ik", arm, T, s.key(), allowed, tuple(np.asarray(e) for e in extra_seeds), memory)

        def compute():
            # the current joints first, then recent solutions (near-identical targets recur in
            # a loop over like parts), then ready and its wrist-turned variants, then random restarts
            seeds = self.spec[arm].ik_seeds(self.kin[arm], [s.arm_q[arm], *extra_seeds, *memory])
            return self.ik[arm].solve(T, seeds=seeds, accept=scene.valid)

        q = self.cache.get_or_compute("ik", key, compute)
        if q is not None:           # remembered whether computed or cached: the same history either way
            mem = self.ik_memory[arm]
            mem.insert(0, q)
            del mem[IK_MEMORY:]
        return q

    def vias(self, tag, scene: Scene, q0, q1) -> list[list]:
        """Via-point candidates for a joint motion, tried before RRT: earlier solutions of the
        same phase (a loop over like parts repeats near-identical motions; a `Ref` to one
        still being planned elsewhere: deferral.py), then retracted postures (ready, and
        start/goal pulled half-way towards ready). Each is collision-checked."""
        out = [[v] if isinstance(v, Ref) else list(v) for v in self.experience.get(tag, ())]
        if len(scene.moving) == 1:
            r = self.kin[scene.moving[0]].q_ready
            q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
            out += [[r], [0.5 * (q0 + r), 0.5 * (q1 + r)], [0.5 * (0.5 * (q0 + q1) + r)]]
        return out

    def remember(self, tag, r: MotionResult) -> None:
        """A searched motion's interior waypoints as the phase's next via points (its job's
        `Ref` while it is planned elsewhere)."""
        if tag is None or not r.ok or r.straight:
            return
        if r.pending is not None:
            entry = Ref(r.pending)
        elif len(r.path) >= 3:
            entry = np.array(r.path[1:-1])
        else:
            return
        lst = self.experience.setdefault(tag, [])
        lst.insert(0, entry)
        del lst[self.n_experience:]

    def move(self, s: GeoState, scene: Scene, allowed: frozenset, q0, q1, tag=None) -> MotionResult:
        if self.direct_first:               # the L2 search asked for a direct reach: this motion
            self.direct_first = False       # is a straight joint line or nothing (network.py)
            q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
            if self.deferral is not None:   # the line's fine states checked elsewhere (deferral.py)
                return self.deferral.straight(scene, allowed, q0, q1)
            if scene.valid(q0) and scene.valid(q1) and segment_valid(scene, q0, q1):
                return MotionResult(True, np.stack([q0, q1]), "straight line", 0.0, True)
            return MotionResult(False, None, NO_STRAIGHT)
        vias = self.vias(tag, scene, q0, q1)         # in the key: the answer depends on them
        now, self.path_first = self.path_first, False
        if self.deferral is not None and now:        # its path is needed now: the via points it names too
            vias = self.deferral.resolved(vias)
        key = ("motion", scene.moving, s.key(), allowed, np.asarray(q0), np.asarray(q1), vias)

        def compute() -> MotionResult:
            r = plan(scene, q0, q1, self.plan_time, self.seed + 1, vias=vias,
                     try_time=self.try_time, max_checks=self.plan_checks, try_checks=self.try_checks)
            self.motion_log.append((tag, r.reason if r.ok else "failed", r.t_plan))
            return r

        if self.deferral is not None and not now:   # searched elsewhere (deferral.py), answered here where it need not be
            r = self.cache.peek("motion", key)
            if r is None:
                r = direct(scene, np.asarray(q0, float), np.asarray(q1, float))
                if r is not None:
                    self.cache.put("motion", key, r)
                else:
                    r = self.deferral.move(scene, allowed, q0, q1, vias, key, tag)
        else:
            r = self.cache.get_or_compute("motion", key, compute)
        r = _exact_ends(r, q0, q1)
        self.remember(tag, r)               # as for IK: computed or cached, the same history
        return r

    def line(self, arm: str, scene: Scene, q0, T0, T1, n: int = 8) -> MotionResult:
        return tcp_line(self.ik[arm], scene, np.asarray(q0, float), T0, T1, n)

    # ------------------------------------------------------------ building blocks
    def traj(self, arm, phase, path, snap, moving, allowed, attached=None, events=()) -> Trajectory:
        return Trajectory(arm, phase, np.asarray(path, float), attached, snap, tuple(moving), allowed, tuple(events))

    def _goto(self, s: GeoState, arm: str, q_goal, phase: str, allowed=()) -> tuple[MotionResult, Trajectory | None]:
        sc, snap, al = self.scene(s, [arm], allowed)
        held = s.held.get(arm)
        r = self.move(s, sc, al, np.asarray(s.arm_q[arm]), q_goal, (arm, phase, held[0] if held else None))
        if not r.ok:
            return r, None
        t = self.traj(arm, phase, r.path, snap, [arm], al, held[0] if held else None)
        if r.pending is not None:           # its path comes from the motion's job
            self.deferral.awaiting(r.pending, t)
        return r, t

    def _line(self, s: GeoState, arm: str, T_goal: np.ndarray, phase: str, allowed=()):
        sc, snap, al = self.scene(s, [arm], allowed)
        r = self.line(arm, sc, s.arm_q[arm], self.tcp(s, arm), T_goal)
        held = s.held.get(arm)
        return r, (self.traj(arm, phase, r.path, snap, [arm], al, held[0] if held else None) if r.ok else None)


def _exact_ends(r: MotionResult, q0, q1) -> MotionResult:
    """A cached motion for this query (its key rounds the joints to 1e-4 rad) from exactly q0 to
    exactly q1: the trajectories of a plan join where the arms are, not a rounding away."""
    if not r.ok or r.path is None:
        return r
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    if np.array_equal(r.path[0], q0) and np.array_equal(r.path[-1], q1):
        return r
    path = np.array(r.path, float)
    path[0], path[-1] = q0, q1
    return replace(r, path=path)
