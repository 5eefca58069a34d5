"""The tool skills: a held tool's tip onto a part (`engage`), a part on the tool into its target (`insert`).

A mixin of GeoEngine: the tool's yaw about the part's or target's axis is tried in YAW_ORDER;
each returns a SkillResult (insert: or None with the reason counted), never raising on
infeasibility.
"""
from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence

import numpy as np

from .se3 import T_from_pose, make_T, rot_z
from .state import GeoState, SkillResult

# Tool yaw candidates about an insertion axis (k * 45 deg): square-on first.
YAW_ORDER = (0, 2, 4, 6, 1, 3, 5, 7)


class ToolSkills:
    """engage and insert of a GeoEngine."""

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
        # the tool's yaw candidates turn with the part (a part turned with its tray keeps the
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
                self.no_ik(why, arm, "no collision-free IK with the tip on the part", T_tcp)
                continue
            s_e = self.with_arm(s, arm, q_e)
            T_up = make_T(None, (0, 0, rise)) @ T_tcp
            r_up, _ = self._line(s_e, arm, T_up, "engage", contact)
            if not r_up.ok:
                why[f"engage line: {r_up.reason}"] += 1
                self.refute_line(s_e, arm, r_up, "engage line in collision")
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
                self.refute_line(s_a, arm, r_l, "lift in collision")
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
            self.no_ik(why, arm, "no collision-free IK with the part in the target", T_in, counted=f"{arm}: no collision-free IK with the part in the target")
            return None
        s_in = self.with_arm(s, arm, q_in)
        T_above = make_T(None, T_target[:3, 2] * (depth + clearance)) @ T_in
        r_up, _ = self._line(s_in, arm, T_above, "insert", contact)
        if not r_up.ok:
            why[f"insert line: {r_up.reason}"] += 1
            self.refute_line(s_in, arm, r_up, "insert line in collision")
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
            self.refute_line(s_done, arm, r_r, "retreat in collision")
            return None
        return SkillResult(True, f"{part} into {into}", trajs + [t_tr, t_ins, t_r],
                           self.with_arm(s_done, arm, r_r.path[-1]))
