"""How a failed step ends: the arms back off, what lies free is looked at again, and the planner
gets the observed state (OperatorFailure) to re-plan from, or, where what it sees cannot reach
the goal any more (observe.py), the run ends as failed with the reason.

What ran cannot be undone; the planner re-plans from what the cameras see afterwards, so a
failure must leave the arms clear of the bodies and the belief fresh.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from setplan_geometry.se3 import T_from_pose, pose_from_T

from setplan import OperatorFailure, State

from .belief import Belief, Holding, geo_of, with_geo
from .faults import CellFaults
from .held import HeldLook
from .observe import Reachability
from .perception import PRIOR_MARGIN_M, Perception

UNSEATED_M = 0.03         # a seated child seen this far beyond its parent's footprint: it came off


def fallen_prior(T_was: np.ndarray, pts: np.ndarray, height: float) -> np.ndarray:
    """Where a body that came off its seat lies, as a prior: at its seen points, upright (it
    rests on the table; the seat's pose may be tilted in a hand), its heading kept."""
    T = np.eye(4)
    yaw = float(np.arctan2(T_was[1, 0], T_was[0, 0]))
    T[:3, :3] = [[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]]
    T[:2, 3] = pts.mean(axis=0)[:2]
    T[2, 3] = float(pts[:, 2].max()) - height / 2
    return T


class Recovery:
    """Stops a failed step in the cell and raises with the state observed after it."""

    def __init__(self, cell, perception: Perception, belief: Belief, faults: CellFaults, holding: Holding,
                 reachability: Reachability | None = None, held: HeldLook | None = None) -> None:
        self.cell, self.perception, self.belief = cell, perception, belief
        self.faults, self.holding, self.reachability, self.held = faults, holding, reachability, held

    def back_off(self, done: list) -> None:
        """Undo the motions of a failed step, last first (the arms end where the step started)."""
        for arm, start, q in reversed(done):
            self.cell.execute(arm, np.vstack([q[::-1], start]))

    def fail(self, state: State, done: list, reason: str, open_arm: str | None = None, back_off: bool = True,
             geo=None):
        """Stop the step: the arms back off along what ran (or, where backing off would run
        into what fell, stay and report their measured joints), what lies free is looked at
        again (the radius of a disturbed body), and the planner gets the observed state."""
        self.faults.noticed()
        if open_arm is not None:
            self.cell.open_gripper(open_arm)
            self.holding.grip.pop(open_arm, None)
        geo = geo_of(state) if geo is None else geo
        if back_off:
            self.back_off(done)
        cleared = self.clear_view({a for a, _, _ in done})
        geo = self.measured_joints(geo, cleared | (set() if back_off else {a for a, _, _ in done}))
        state, geo = self.undone_seats(state, geo)
        if self.held is not None:             # what slid in a hand is planned with where it is seen
            geo = self.held.seen_grasps(geo)
        arms = [a for a in dict.fromkeys(a for a, _, _ in done) if a not in cleared]
        look = self.perception
        est = look.localize_static(geo, self.belief.free_objects(geo), "recover", radius=PRIOR_MARGIN_M,
                                   wrist_arms=arms)
        for body in look.resting_assemblies(geo):
            est.update(look.localize_assembly(geo, body, "recover", radius=PRIOR_MARGIN_M))
        if self.reachability is not None:     # a body not found again: gone, out of reach, tipped?
            self.reachability.check([n for n in self.belief.free_objects(geo) if n not in est])
        observed = with_geo(state, self.belief.poses_with(geo, est))
        raise OperatorFailure(reason, observed=observed)

    def undone_seats(self, state: State, geo):
        """Seats the belief holds whose child the depth camera sees off its parent (knocked off):
        the effect is undone, so the instances the seating step changed or consumed are taken
        back from before it (its operator comes back into the plan) and the child is a free
        body again, its prior where it is seen (it is localized with the others)."""
        judge = self.reachability
        if judge is None:
            return state, geo
        for (child, parent), (prior, ids) in list(self.holding.seated_by.items()):
            held = geo.attached.get(child)
            if held is None or held[0] != parent or child not in judge.sizes or parent not in judge.sizes:
                continue
            # both as the camera sees them (a held parent's pose in the belief is where it was
            # taken): the child's points away from the parent's footprint have come off it
            pts, under = judge.seen(child), judge.seen(parent)
            if pts is None or under is None or np.linalg.norm(pts.mean(axis=0)[:2] - under.mean(axis=0)[:2]) \
                    < np.linalg.norm(judge.sizes[parent][:2]) / 2 + UNSEATED_M:
                continue
            self.faults.noticed()
            poses = dict(geo.object_pose)
            poses[child] = pose_from_T(fallen_prior(T_from_pose(geo.object_pose[parent]) @ T_from_pose(held[1]),
                                                    pts, float(judge.sizes[child][2])))
            geo = replace(geo, attached={k: v for k, v in geo.attached.items() if k != child}, object_pose=poses)
            back = [prior.get(i) for i in ids if prior.get(i) is not None]
            state = state.replaced([i.id for i in back], back)
            del self.holding.seated_by[(child, parent)]
            self.cell.check_seats()
        return state, geo

    def clear_view(self, involved=()) -> set[str]:
        """Before the world is looked at again, the empty arms and the ones of the failed step
        (with what they hold) go to their ready pose: an arm at a view or approach pose hangs
        over what it worked on and hides it from the depth camera in part."""
        c, moved = self.cell, set()
        for a, arm in c.arms.items():
            if (c.held.get(a) is None or a in involved) and np.abs(arm.q_cmd - arm.q_ready).max() > 1e-3:
                c.execute(a, np.vstack([arm.q_cmd, arm.q_ready]))
                moved.add(a)
        return moved

    def measured_joints(self, geo, arms):
        """GeoState with the joints of `arms` where the cell commands them."""
        q = dict(geo.arm_q)
        for a in arms:
            q[a] = tuple(float(v) for v in self.cell.arms[a].q_cmd)
        return replace(geo, arm_q=q)
