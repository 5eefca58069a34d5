"""Faults injected into a simulated run: once, at an opportunity drawn from the seed.

Kinds (docs/execution.md):
  move-object       a free object is moved 2-9 cm right after its localization
  drop-grasp        a held object slips out of the gripper right after its pick
  lose-screw        the part on a tool's tip (a screw on the bit) falls off before insertion
  move-fixture      the fixture the parts stand in (a screw magazine) moves 2 cm
  bad-localization  one pose estimate of the depth camera is off by 10-40 cm

The injector acts on the simulated world only (it may read the simulator's truth, as the world
"knows" where things are); the executor has to notice what happened by sensing. Which bodies
each kind may touch is the cell's word (`FaultTargets`, in its SimSetup): the engine names no
object. Every opportunity of the chosen kind is counted as the run goes; the drawn one gets
the fault, so a run whose plan has fewer opportunities reports the fault as not injected.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .belief import Belief

# the kinds, by the names --fault and bench's --faults take (the executor counts their
# opportunities under these names)
MOVE_OBJECT, DROP_GRASP, LOSE_SCREW = "move-object", "drop-grasp", "lose-screw"
MOVE_FIXTURE, BAD_LOCALIZATION = "move-fixture", "bad-localization"
KINDS = {
    MOVE_OBJECT: "a free object is moved 2-9 cm after its localization",
    DROP_GRASP: "a held object slips out of the gripper after its pick",
    LOSE_SCREW: "the part taken onto the tool tip (the screw on the bit) falls off before insertion",
    MOVE_FIXTURE: "the fixture the parts stand in (the magazine) moves 2 cm",
    BAD_LOCALIZATION: "one pose estimate is off by 10-40 cm",
}
MOVE_RANGE_M = (0.02, 0.09)
FIXTURE_MOVE_M = 0.02
BAD_RANGE_M = (0.10, 0.40)
CLEARANCE_M = 0.02        # a moved body keeps this gap to the others' footprints


def check_kind(kind: str) -> str:
    """`kind` where it is a fault kind, else ValueError listing them."""
    if kind not in KINDS:
        raise ValueError(f"sim executor: unknown fault {kind!r}; its fault kinds: {', '.join(KINDS)}")
    return kind


@dataclass(frozen=True)
class FaultTargets:
    """What a cell lets each kind act on: bodies that may be moved on the table, bodies that
    may slip out of a hand, fixtures that may move (parts standing in them move along)."""

    movable: tuple[str, ...] = ()
    graspable: tuple[str, ...] = ()
    fixtures: tuple[str, ...] = ()


class FaultInjector:
    """One fault of `kind`, at the opportunity drawn from `seed`. `parts`: how many parts the
    run inserts (lose-screw, move-fixture); `estimates`: about how many depth estimates it makes."""

    def __init__(self, kind: str, seed: int, targets: FaultTargets, parts: int, estimates: int) -> None:
        self.kind = check_kind(kind)
        self.targets = targets
        self.rng = np.random.default_rng([int(seed), 16])
        n = {MOVE_OBJECT: len(targets.movable), DROP_GRASP: 1, LOSE_SCREW: parts,
             MOVE_FIXTURE: parts, BAD_LOCALIZATION: estimates}[kind]
        self.at = int(self.rng.integers(0, max(1, n)))
        self.seen = 0
        self.step: str | None = None          # where it was injected
        self.detail = ""
        self.detected = False

    def due(self, kind: str) -> bool:
        """Count an opportunity of `kind`; True (once) at the drawn one."""
        if kind != self.kind or self.step is not None:
            return False
        hit = self.seen == self.at
        self.seen += 1
        return hit

    def injected(self, step: str, detail: str) -> None:
        """The fault happened at `step` (what it did: `detail`)."""
        self.step, self.detail = step, detail

    def record(self, goal_in_sim: bool | None) -> dict:
        """The fault's entry in the run report: where, whether sensed, whether recovered from."""
        return {"kind": self.kind, "step": self.step, "detected": bool(self.step and self.detected),
                "recovered": bool(self.step and self.detected and goal_in_sim),
                "injected": self.step is not None, "opportunity": self.at, "detail": self.detail}

    # ------------------------------------------------------------------ what happens to the world
    def shift(self, lo: float, hi: float | None = None) -> np.ndarray:
        """A horizontal shift of length in [lo, hi] (exactly lo without hi) in a random direction."""
        d = lo if hi is None else float(self.rng.uniform(lo, hi))
        a = float(self.rng.uniform(0, 2 * np.pi))
        return np.array([d * np.cos(a), d * np.sin(a), 0.0])

    def clear_shift(self, cell, name: str, lo: float, hi: float | None = None, tries: int = 50):
        """A shift of `name` that keeps it on the table and clear of the other bodies resting
        there (the world's truth: the injector is the world), or None."""
        T = cell.ground_truth_pose(name)
        size = np.asarray(cell.specs[name].size, float)
        table = cell.specs[cell.world.table]
        c, half_t = np.asarray(table.pose[:3, 3], float), np.asarray(table.size, float) / 2
        r = np.linalg.norm(size[:2]) / 2
        top = c[2] + half_t[2]
        others = []          # the bodies resting on the table (not the ones in a hand above it)
        for o in cell.objects:
            T_o, size_o = cell.ground_truth_pose(o), np.asarray(cell.specs[o].size, float)
            if o != name and abs(T_o[2, 3] - top - size_o[2] / 2) < 0.03:
                others.append((T_o[:2, 3], np.linalg.norm(size_o[:2]) / 2))
        for _ in range(tries):
            v = self.shift(lo, hi)
            p = T[:2, 3] + v[:2]
            if np.any(np.abs(p - c[:2]) > half_t[:2] - r - 0.01):
                continue
            if all(np.linalg.norm(p - q) > r + ro + CLEARANCE_M for q, ro in others):
                return v
        return None

    def bad_estimate(self, T: np.ndarray) -> np.ndarray:
        """`T` shifted by 10-40 cm (BAD_RANGE_M): an estimate that cannot be right."""
        out = np.array(T, float)
        out[:3, 3] += self.shift(*BAD_RANGE_M)
        return out


class CellFaults:
    """The run's fault (`injector`; None: a run without one) acted out in the simulated cell at
    its opportunities as the executor meets them, and whether sensing noticed it. It acts on the
    world only: the executor learns of it by sensing, never from here."""

    def __init__(self, injector: FaultInjector | None, cell, belief: Belief) -> None:
        self.injector, self.cell, self.belief = injector, cell, belief

    def noticed(self) -> None:
        """Something unexpected was sensed: after an injection, that is the fault detected."""
        if self.injector is not None and self.injector.step is not None:
            self.injector.detected = True

    def records(self, goal_in_sim: bool | None) -> list[dict]:
        """The report's "faults": the one of this run, if any."""
        return [] if self.injector is None else [self.injector.record(goal_in_sim)]

    def bad_localization(self, phase: str, names, est: dict) -> None:
        """bad-localization: one depth estimate of a picture (in `est`, replaced there) is off."""
        fault = self.injector
        if fault is None:
            return
        for n in names:
            if n in est and fault.due(BAD_LOCALIZATION):
                e = est[n]
                est[n] = type(e)(fault.bad_estimate(e.pose), e.fitness, e.rmse, e.n_points, e.source)
                fault.injected(phase, f"estimate of {n} shifted by "
                                      f"{1000 * np.linalg.norm(est[n].pose[:3, 3] - e.pose[:3, 3]):.0f} mm")

    def before_step(self, label: str, trajs) -> None:
        """move-fixture: before a step takes a part from its fixture, the fixture moves."""
        fault, cell = self.injector, self.cell
        if fault is None:
            return
        fixtures = [cell.part_on(e["part"]) for t in trajs for e in t.get("events", ())
                    if e["kind"] == "attach" and e["part"] in cell.part_specs]
        for fx in fixtures:
            if fx in fault.targets.fixtures and fault.due(MOVE_FIXTURE):
                v = fault.clear_shift(cell, fx, FIXTURE_MOVE_M)
                if v is not None:
                    cell.move_object(fx, v)
                    fault.injected(label, f"{fx} moved {1000 * np.linalg.norm(v):.0f} mm")

    def after_step(self, label: str, name: str, trajs, geo0, attached_now: list[str]) -> None:
        """drop-grasp: right after a pick, the object slips out of the hand that closed on it;
        lose-screw: right after a part was taken onto a tool, it falls off (before insertion)."""
        fault, cell = self.injector, self.cell
        if fault is None:
            return
        if fault.kind == LOSE_SCREW:
            for part in attached_now:
                if fault.due(LOSE_SCREW):
                    where = cell.drop_part(part)
                    fault.injected(label, f"{part} fell off the tool onto the {where} after {name}")
            return
        if fault.kind != DROP_GRASP:
            return
        for t in trajs:
            for e in t.get("events", ()):
                if e["kind"] == "close" and e["object"] in fault.targets.graspable \
                        and self.belief.on_table(geo0, e["object"]) and fault.due(DROP_GRASP):
                    cell.open_gripper(e["arm"])          # the fingers lose it; it falls
                    cell.step(round(0.5 / cell.timestep))
                    fault.injected(label, f"{e['object']} slipped out of the {e['arm']} gripper")
                    return

    def after_localize(self, label: str, name: str, target: str, geo0) -> None:
        """move-object: right after its localization, a free body is moved 2-9 cm."""
        fault, cell = self.injector, self.cell
        if fault is None or target not in fault.targets.movable or not self.belief.on_table(geo0, target) \
                or name.endswith(".reach"):          # after the localization, not the motion to its view
            return
        if fault.due(MOVE_OBJECT):
            v = fault.clear_shift(cell, target, *MOVE_RANGE_M)
            v = fault.clear_shift(cell, target, MOVE_RANGE_M[0]) if v is None else v
            if v is not None:
                cell.move_object(target, v)
                fault.injected(label, f"{target} moved {1000 * np.linalg.norm(v):.0f} mm")
