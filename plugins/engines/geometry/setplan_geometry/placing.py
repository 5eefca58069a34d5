"""Putting a held object down, with who is in the way: `place` and its descent `lower_onto`.

Where every placement fails and another arm's body blocked a release pose or the descent (an
arm that has just handed the object over stands next to it), that arm steps aside to its
ready posture and the placements are tried again (`in_the_way` says which arms block). A
mixin of GeoEngine: it uses the engine's primitives (primitives.py) and state updates.
"""
from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import replace

import numpy as np

from .scene import Scene
from .se3 import T_from_pose, make_T
from .state import GeoState, SkillResult

APPROACH = 0.08          # m: pre-grasp distance along the tool axis, lift height


def backed_off(T_obj: np.ndarray, T_obj_tcp: np.ndarray, retreat: np.ndarray, dist: float = APPROACH) -> np.ndarray:
    """tcp pose `dist` away from the grasp T_obj @ T_obj_tcp along `retreat` (object frame)."""
    T = (T_obj @ T_obj_tcp).copy()
    T[:3, 3] += T_obj[:3, :3] @ retreat * dist
    return T


class Placing:
    """place (with a blocking arm stepping aside), lower_onto, in_the_way of a GeoEngine."""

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
                    pairs = sc.colliding_pairs(n_any)
                    k = f"release pose in collision ({pairs[:2]})"
                    in_the_way.update(arms)
                    self.refute(arm, "release pose in collision", n_any, pairs)
                else:
                    k = "release pose out of reach (no IK)"
                    self.refute(arm, "release pose out of reach (no IK)", tcp=T_tcp)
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
                self.refute_line(s_free, arm, r_ret, "retreat in collision")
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
            self.refute_line(s_t, arm, r_up, f"{phase} line in collision")
            if in_the_way is not None and r_up.blocked_at is not None:
                in_the_way.update(self.scene(s_t, [arm], allowed)[0].colliding_arms(r_up.blocked_at))
            return None
        r_tr, t_tr = self._goto(s, arm, r_up.path[-1], "transfer")
        if not r_tr.ok:
            why[f"transfer: {r_tr.reason}"] += 1
            return None
        _, snap, al = self.scene(self.with_arm(s, arm, r_up.path[-1]), [arm], allowed)
        return s_t, t_tr, self.traj(arm, phase, r_up.path[::-1], snap, [arm], al, obj, events)

    def in_the_way(self, s: GeoState, arm: str, T: np.ndarray, scene: Scene) -> tuple[np.ndarray | None, set[str]]:
        """Why `arm` has no collision-free IK at T: a solution that ignores collisions (None:
        out of reach) and the other arms it collides with there (which could step aside)."""
        q = self.ik[arm].solve(T, seeds=self.spec[arm].ik_seeds(self.kin[arm], [s.arm_q[arm]]))
        return q, (scene.colliding_arms(q) if q is not None else set())
