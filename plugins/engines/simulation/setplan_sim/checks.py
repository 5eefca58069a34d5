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
PART_POINTS = 3          # fewer labelled points of a part (or of its body) than this: not judged
PART_AWAY_M = 0.03       # a part seen this far beyond the box of its body's points came out


def beyond(part: np.ndarray, body: np.ndarray) -> float | None:
    """How far the centre of a part's points lies beyond the box of its body's points plus
    PART_AWAY_M (None: within it, or too few points of either to judge)."""
    if len(part) < PART_POINTS or len(body) < PART_POINTS:
        return None
    c = part.mean(axis=0)
    gap = float(np.linalg.norm(np.maximum(body.min(axis=0) - PART_AWAY_M - c, c - body.max(axis=0) - PART_AWAY_M)
                               .clip(0)))
    return gap if gap > 0 else None


def _labelled(cloud, names: set[str]) -> np.ndarray:
    """The points of a depth picture that its instance labels give to `names`."""
    ids = [i for i, n in cloud.label_names.items() if n in names]
    return np.asarray(cloud.points, float)[np.isin(cloud.entity_ids, ids)]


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

    def parts_in_place(self, name: str, state: State, done: list, inserted: list[tuple[str, str]]) -> None:
        """After a step that inserted parts: each is looked for in a depth picture by its
        instance label (a small part gives a handful of points). Seen only away from the body
        it went into (and what is seated on it), it came out: as for a part lost from the
        tool, the feeder presents a new one and the planner gets the state from before that
        part was taken, so it is taken and inserted again. Not seen at all says nothing (an
        arm over it hides it)."""
        if not inserted:
            return
        cloud = self._quiet_picture()
        for part, into in inserted:
            gap = beyond(_labelled(cloud, {part}), _labelled(cloud, {into} | {c for (c, p) in self.cell.seats
                                                                               if p == into}))
            if gap is None:
                continue
            self.log.events.append(f"{name}: {part} is seen out of the {into} (its points {1000 * gap:.0f} mm "
                                   f"beyond it)")
            self.lost_part(name, state, done, part, "came out of the " + into)

    def _quiet_picture(self):
        """A depth picture that leaves the run as it was: the camera's noise generator where it
        stood (later pictures, so estimates and plans, are those of a run without this look),
        and not one of the pictures a camera fault counts (its drawn picture stays where it was)."""
        c = self.cell
        render = (c.__dict__.get("_cameras_unspoiled") or (c.render_static,))[0]
        rng = getattr(c, "rng", None)
        saved = rng.bit_generator.state if rng is not None else None
        try:
            return render()
        finally:
            if saved is not None:
                rng.bit_generator.state = saved

    def lost_part(self, name: str, state: State, done: list, part: str, how: str) -> None:
        """A part no longer where the plan has it: the feeder presents a new one where it
        stood and the step fails with the state from before that part was taken."""
        self.faults.noticed()
        c = self.cell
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
        self.recovery.fail(state, done, f"{name}: {part} {how}", geo=geo)

    def part_on_tool(self, name: str, state: State, done: list, e: dict) -> None:
        """Before an insertion: the tool's part sensor (the bit's) says whether the part is on
        its tip. A lost part: the feeder presents a new one where it stood, and the planner
        gets the state from before that part was taken (it takes it again)."""
        c, part = self.cell, e["part"]
        if c.part_on_tool(part):
            return
        self.log.events.append(f"{name}: the tool's part sensor: {part} is not on the tip")
        self.lost_part(name, state, done, part, "lost from the tool before insertion")
