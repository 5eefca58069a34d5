"""The hand skills: pick an object, hand it from one arm to the other, view one with a wrist camera.

A mixin of GeoEngine: each skill tries the caller's candidates in order (or the one the
geometric level's search chose, `GeoEngine.choose`) and returns a SkillResult, never raising
on infeasibility.
"""
from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import replace

import numpy as np

from .placing import APPROACH, backed_off
from .se3 import T_from_pose, make_T, rot_z
from .state import GeoState, SkillResult

VIEW_HEIGHT = 0.30       # m: wrist camera above the object


class HandSkills:
    """pick, handover and view of a GeoEngine."""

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
                self.no_ik(why, arm, "no collision-free IK at the grasp pose", T_g)
                continue
            s_g = self.with_arm(s, arm, q_g)
            r_back, _ = self._line(s_g, arm, T_pre, "approach", grip)       # grasp -> pre, reversed below
            if not r_back.ok:
                why[f"approach line: {r_back.reason}"] += 1
                self.refute_line(s_g, arm, r_back, "approach line in collision")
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
                self.refute_line(s_held, arm, r_lift, "lift in collision")
                continue
            return SkillResult(True, f"picked {obj} ({g.label})", [t_app, t_grasp, t_lift],
                               self.with_arm(s_held, arm, r_lift.path[-1]))
        return self.fail("pick", "grasp", arm, f"{obj} mode {mode!r}: all {len(grasps)} grasps failed: {dict(why)}", s)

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
                self.no_ik(why, giver, "no collision-free IK at the handover pose", T_g, counted="giver: no collision-free IK at the handover pose")
                continue
            s_g = self.with_arm(s, giver, q_g)
            grip_t = [(o, k) for o in self.carried(s, obj) for k in self.gripper(taker)]
            T_t = pr.T_world_obj @ pr.taker.T_obj_tcp
            sc_t, _, al_t = self.scene(s_g, [taker], grip_t)
            q_t = self.solve_ik(s_g, taker, T_t, sc_t, al_t)
            if q_t is None:
                self.no_ik(why, taker, "no collision-free IK at the handover grasp", T_t, counted="taker: no collision-free IK at the grasp")
                continue
            back = backed_off(pr.T_world_obj, pr.taker.T_obj_tcp, self.retreat_dir(taker, pr.taker.T_obj_tcp))
            r_back, _ = self._line(self.with_arm(s_g, taker, q_t), taker, back, "take", grip_t)
            if not r_back.ok:
                why[f"taker approach line: {r_back.reason}"] += 1
                self.refute_line(s_g, taker, r_back, "approach line in collision")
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
                self.refute_line(s_new, giver, r_ret, "retreat in collision")
                continue
            t_ret = replace(t_ret, events=({"kind": "open", "when": "before", "arm": giver},))
            return SkillResult(True, f"handed {obj} {giver}->{taker} ({taker_mode})", [t_give, t_app, t_take, t_ret],
                               self.with_arm(s_new, giver, r_ret.path[-1]))
        return self.fail("handover", "take", f"{giver}->{taker}", f"{obj}: {why or 'no handover pair'}", s)

    def view(self, s: GeoState, arm: str, obj: str, height: float = VIEW_HEIGHT) -> SkillResult:
        """view: the wrist camera (along the tool axis) `height` above the object, looking down."""
        T_obj = T_from_pose(s.object_pose[obj])
        why: Counter[str] = Counter()
        for yaw in self.choose("view", (0.0, np.pi / 2, -np.pi / 2, np.pi)):
            T = make_T(rot_z(yaw) @ np.diag([1.0, -1.0, -1.0]), T_obj[:3, 3] + (0, 0, height))
            sc, _, al = self.scene(s, [arm])
            q = self.solve_ik(s, arm, T, sc, al)
            if q is None:
                self.no_ik(why, arm, "no collision-free IK at the view pose", T, counted="no collision-free IK")
                continue
            r, t = self._goto(s, arm, q, "view")
            if r.ok:
                t = replace(t, events=({"kind": "localize", "when": "before", "object": obj, "arm": arm},))
                return SkillResult(True, f"viewing {obj}", [t], self.with_arm(s, arm, q))
            why[r.reason] += 1
        return self.fail("localize_view", "view", arm, f"{obj}: {dict(why)}", s)
