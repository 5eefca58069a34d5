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

import numpy as np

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
        self.step, self.detail = step, detail

    def record(self, goal_in_sim: bool | None) -> dict:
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
        out = np.array(T, float)
        out[:3, 3] += self.shift(*BAD_RANGE_M)
        return out
