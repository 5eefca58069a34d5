"""One geometric (L2) step run in the cell, driven by its trajectories' events
(setplan_geometry.state): grippers close and open, parts attach to tool tips, insert into
their targets and seat where the geometric skills say so, each judged on the simulator's own
poses. A failure ends the step through `Recovery`.
"""
from __future__ import annotations

import numpy as np

from setplan import State

from .belief import Belief, Holding, geo_of
from .checks import StepChecks
from .faults import CellFaults
from .parts import INSERT_TOL, PartOutcome
from .perception import Perception
from .recovery import Recovery
from .report import RunLog

SEAT_WAIT_S = 0.6        # [s] a joined part may take this long to come to rest in its seat


class StepRunner:
    """Runs the steps' trajectories and their events. `wrist`: what the wrist camera does at a
    localize step (SimExecutor's `wrist`). `reached`: the last step was a free-space motion to
    a contact (its bodies were looked at before it)."""

    def __init__(self, cell, perception: Perception, checks: StepChecks, recovery: Recovery, faults: CellFaults,
                 belief: Belief, holding: Holding, log: RunLog, wrist: str | bool) -> None:
        self.cell, self.perception, self.checks, self.recovery = cell, perception, checks, recovery
        self.faults, self.belief, self.holding, self.log, self.wrist = faults, belief, holding, log, wrist
        self.reached = False

    def run_step(self, label: str, name: str, b, state: State, geo_after, trajs, done: list):
        """Run the step's trajectories, doing what their events say before, during, after;
        returns the GeoState observed after it."""
        geo0 = geo_of(state)
        estimate: dict[str, np.ndarray] = {}
        self.holding.attached_now = []
        self.holding.seated_now = []
        self.checks.before(label, name, b, state, geo0, trajs, self.reached)
        self.reached = name.endswith(".reach")
        inserted: list[tuple[str, str]] = []
        for t in trajs:
            events = t.get("events", ())
            for e in events:
                if e["when"] == "before":
                    self.before(e, geo0, estimate)
            inserts = [e for e in events if e["kind"] == "insert"]
            if inserts:
                self.checks.part_on_tool(name, state, done, inserts[0])
                r = self.insert(t, inserts[0], done)
                if not r.ok:
                    self.recovery.fail(state, done, f"{name} {inserts[0]['part']}: {r.reason} "
                                                    f"({1000 * r.error:.1f} mm)")
                inserted.append((inserts[0]["part"], inserts[0]["into"]))
            else:
                self.run(t, done)
            for e in events:
                if e["when"] == "after":
                    self.after(name, e, state, done)
        ids = [i.id for i in b.values()]
        self.faults.end(label, name, ids, trajs, geo0, self.holding.attached_now)
        self.checks.parts_in_place(name, state, done, inserted)
        self.checks.holds(name, state, done, geo_after)
        self.checks.attached(name, state, done)
        target = next((e["object"] for t in trajs for e in t.get("events", ()) if e["kind"] == "localize"), None)
        out = geo_after
        if target is not None:
            arm = next(e["arm"] for t in trajs for e in t.get("events", ()) if e["kind"] == "localize")
            T = self.perception.wrist_look(self.wrist, arm, target, estimate.get(target), geo0)
            out = self.belief.poses_with(geo_after, {target: T}) if T is not None else geo_after
        self.faults.after(label, name, ids, trajs, geo0)
        return out

    def run(self, traj: dict, done: list) -> None:
        """Drive one arm along `traj`; what ran is appended to `done` (to back off along)."""
        q = np.asarray(traj["q"], float)
        if len(q) == 0:
            return
        start = self.cell.arms[traj["arm"]].q_cmd.copy()
        out = self.cell.execute(traj["arm"], q)
        done.append((traj["arm"], start, q))
        if not out.ok:
            self.log.events.append(f"{traj['phase']} ({traj['arm']}): joint error {out.joint_error:.4f} rad")

    def before(self, e: dict, geo0, estimate: dict) -> None:
        """An event before its trajectory: open a gripper, or localize the target (the estimate
        lands in `estimate`)."""
        if e["kind"] == "open":
            self.cell.open_gripper(e["arm"])
            self.holding.grip.pop(e["arm"], None)
        elif e["kind"] == "localize":
            target, look = e["object"], self.perception
            if self.belief.simple(geo0, target):
                estimate.update(look.localize_static(geo0, [target], f"localize {target}"))
            elif target in look.resting_assemblies(geo0):
                estimate.update(look.localize_assembly(geo0, target, f"localize {target}"))

    def after(self, name: str, e: dict, state: State, done: list) -> None:
        """An event after its trajectory: close (a grasp), open, attach a part to a tool, or
        wait for a seat; each judged in the simulator."""
        c, fail = self.cell, self.recovery.fail
        kind = e["kind"]
        if kind == "close":
            got = c.close_gripper(e["arm"], self.perception.specs[e["object"]].size[1]
                                  if e["object"] in self.perception.specs else e["width"])
            if got != "holding":
                fail(state, done, f"{name} {e['object']}: grasp {got} (the object is not where it was "
                                  f"estimated)", open_arm=e["arm"])
            self.holding.grip[e["arm"]] = (e["object"], c.gripper_opening(e["arm"]))
        elif kind == "open":
            c.open_gripper(e["arm"])
            self.holding.grip.pop(e["arm"], None)
        elif kind == "attach":
            r = c.attach_part(e["part"], e["tool"], np.asarray(e["T_tool_tip"], float))
            if not r.ok:
                fail(state, done, f"{name} {e['part']}: {r.reason} ({1000 * r.error:.1f} mm)")
            self.holding.attached_now.append(e["part"])
        elif kind == "seat":
            for _ in range(int(SEAT_WAIT_S / (5 * c.timestep))):
                c.check_seats()
                if c.seated(e["child"], e["parent"]):
                    break
                c.step(5)
            if not c.seated(e["child"], e["parent"]):
                d, ang, v = c.seat_offset(e["child"], e["parent"])      # EVALUATION ONLY: the event log
                self.log.events.append(f"{name} (evaluation): {e['child']} {1000 * np.linalg.norm(d):.1f} mm "
                                       f"{np.round(1000 * d, 1).tolist()}, {np.degrees(ang):.1f} deg off its seat, "
                                       f"relative speed {v:.3f} m/s")
                fail(state, done, f"{name}: the {e['child']} did not seat on the {e['parent']}")
            self.holding.seated_now.append((e["child"], e["parent"]))

    def insert(self, traj: dict, e: dict, done: list) -> PartOutcome:
        """Drive the insert motion; the part goes in when its tip passes the target within
        tolerance (the simulator judges, on its own poses)."""
        c = self.cell
        part, into, T = e["part"], e["into"], np.asarray(e["T_into_target"], float)
        needs = tuple(k for k in c.seats if k[1] == into)
        best = {"err": np.inf, "r": None}

        def hook():
            if best["r"] is not None and best["r"].ok:
                return
            if not isinstance(c.part_parent[part][0], tuple) or not all(c.seated(*k) for k in needs):
                return
            err = c.target_error(part, into, T)
            best["err"] = min(best["err"], err)
            if err <= INSERT_TOL:
                best["r"] = c.insert_part(part, into, T, needs_seated=needs)

        c._step_hooks.append(hook)
        try:
            self.run(traj, done)
        finally:
            c._step_hooks.remove(hook)
        if best["r"] is not None and best["r"].ok:
            return best["r"]
        missing = [k for k in needs if not c.seated(*k)]
        if missing:
            return PartOutcome(False, float("nan"), f"{missing[0][0]} not seated on the {missing[0][1]}")
        if not isinstance(c.part_parent[part][0], tuple):
            return PartOutcome(False, float("nan"), f"{part} not on a tool")
        return PartOutcome(False, best["err"], f"{part} tip passed too far from the target")
