"""Step outcome checks: what the executor senses before and after a step to know that the
world is as the plan believes (docs/execution.md, faults and recovery).

A body a step will touch is looked at again before the step moves; after it, the grippers'
openings say whether each hand still holds what it should, and the tool's part sensor whether
a part is still on its tip. Nothing here reads the simulator's truth to decide.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from setplan_geometry.se3 import T_from_pose, pose_from_T

from setplan import OperatorFailure, State

from .belief import Belief, Holding, geo_of, with_geo
from .faults import CellFaults
from .perception import PRIOR_MARGIN_M, Perception
from .recovery import Recovery
from .report import RunLog

MOVED_M = 0.015          # a body checked before a step, farther than this from the belief: moved
GRIP_TOL_M = 0.004       # gripper opening within this of the grasp width: still holding


class StepChecks:
    """The checks around one step; a failed one ends the step through `recovery`.
    `recheck`: the bodies the cell wants looked at again before an arm reaches for them."""

    def __init__(self, cell, perception: Perception, belief: Belief, faults: CellFaults, holding: Holding,
                 recovery: Recovery, log: RunLog, recheck: tuple[str, ...]) -> None:
        self.cell, self.perception, self.belief, self.faults = cell, perception, belief, faults
        self.holding, self.recovery, self.log, self.recheck = holding, recovery, log, recheck

    def touched(self, geo, name: str, b, trajs, reached: bool) -> list[str]:
        """The free bodies a step reaches for: where the geometric level splits a skill into its
        free-space motion (".reach") and its contact phases, the bodies of the reach's binding
        that the cell has re-checked (SimSetup.recheck); else the ones the step closes a gripper
        on (none where the last step was its reach: `reached`). (Looked at before the arm is
        over them: a hand at its pre-grasp pose hides part of the body from the depth camera.)"""
        if name.endswith(".reach"):
            ids = [i.id for i in b.values()]
            return [n for n in dict.fromkeys(ids) if n in self.recheck and self.belief.on_table(geo, n)]
        if any(e["kind"] == "close" for t in trajs for e in t.get("events", ())) and reached:
            return []                     # looked at before its reach
        out = []
        for t in trajs:
            for e in t.get("events", ()):
                n = e.get("object") if e["kind"] == "close" else None
                if n and n in self.belief.objects and self.belief.on_table(geo, n) and n not in out:
                    out.append(n)
        return out

    def before(self, label: str, name: str, b, state: State, geo0, trajs, reached: bool) -> None:
        """Look again at the free bodies the step will touch (before anything moves): one
        that is not where it was believed fails the step with its new estimate."""
        self.faults.before(label, name, [i.id for i in b.values()], trajs, geo0)
        touched = self.touched(geo0, name, b, trajs, reached)
        if not touched:
            return
        arms = list(dict.fromkeys([t["arm"] for t in trajs if t.get("arm") in self.cell.arms] +
                                  [e["arm"] for t in trajs for e in t.get("events", ()) if e["kind"] == "close"]))
        log = self.log
        n_logged = len(log.localization)
        est = self.perception.localize_static(geo0, touched, f"check before {name}", radius=PRIOR_MARGIN_M,
                                              wrist_arms=arms)
        looks = log.localization[n_logged:]
        del log.localization[n_logged:]
        log.pre_checks.extend(looks)
        moved = {n: float(np.linalg.norm(T[:3, 3] - T_from_pose(geo0.object_pose[n])[:3, 3])) for n, T in est.items()}
        moved = {n: d for n, d in moved.items() if d > MOVED_M}
        unseen = [n for n in touched if n not in est]
        if unseen:                  # not confirmed where it should be: look again from a clear view
            self.recovery.fail(state, [], f"{name}: {', '.join(unseen)} not confirmed where it was localized")
        if moved:
            self.faults.noticed()
            what = ", ".join(f"{n} {1000 * d:.0f} mm" for n, d in moved.items())
            log.localization.extend(r for r in looks if r["object"] in moved)     # the planner sees these
            observed = with_geo(state, self.belief.poses_with(geo0, est))
            raise OperatorFailure(f"{name}: moved since it was localized ({what})", observed=observed)

    def holds(self, name: str, state: State, done: list, geo_after) -> None:
        """After the step: every hand that should hold something still does (its opening at
        the grasp width). A hand that lost its object fails the step where it stands."""
        c, grip = self.cell, self.holding.grip
        for arm, h in geo_after.held.items():
            if not h or arm not in grip:
                continue
            obj, width = grip[arm]
            opening = c.gripper_opening(arm)
            if abs(opening - width) > GRIP_TOL_M:
                self.log.events.append(f"{name}: the {arm} gripper opens {1000 * opening:.0f} mm, "
                                       f"{1000 * width:.0f} mm expected: {obj} is not in the hand")
                c.open_gripper(arm)
                grip.pop(arm, None)
                self.recovery.fail(state, done, f"{name}: {obj} slipped out of the {arm} gripper", back_off=False)

    def attached(self, name: str, state: State, done: list) -> None:
        """After a step that put parts on a tool's tip: the tool's part sensor says whether
        they are still there. A lost part: the feeder presents a new one where it stood and the
        step failed (the state before it holds again)."""
        for part in self.holding.attached_now:
            if self.cell.part_on_tool(part):
                continue
            self.log.events.append(f"{name}: the tool's part sensor: {part} is not on the tip")
            self.cell.refeed_part(part)
            self.recovery.fail(state, done, f"{name}: {part} is not on the tool after it was taken")

    def part_on_tool(self, name: str, state: State, done: list, e: dict) -> None:
        """Before an insertion: the tool's part sensor (the bit's) says whether the part is on
        its tip. A lost part: the feeder presents a new one where it stood, and the planner
        gets the state from before that part was taken (it takes it again)."""
        c, part = self.cell, e["part"]
        if c.part_on_tool(part):
            return
        self.log.events.append(f"{name}: the tool's part sensor: {part} is not on the tip")
        self.faults.noticed()
        before = self.holding.attached_by.get(part)
        body = c.refeed_part(part)
        geo = geo_of(state)
        attached = {k: v for k, v in geo.attached.items() if k != part}
        poses = dict(geo.object_pose)
        T_slot = self.belief.followers.get(body, {}).get(part)
        if T_slot is not None and body in poses:
            poses[part] = pose_from_T(T_from_pose(poses[body]) @ T_slot)
        geo = replace(geo, attached=attached, object_pose=poses)
        if before is not None:
            prior, ids = before
            back = [prior.get(i) for i in ids if prior.get(i) is not None]
            state = state.replaced([i.id for i in back], back)
        self.recovery.fail(state, done, f"{name}: {part} lost from the tool before insertion", geo=geo)
