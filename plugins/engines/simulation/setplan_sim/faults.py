"""Faults acted out in a simulated run, as data (fault_file.FaultSpec): when, what, to which
object, how much. The named kinds of `--fault` are presets of that format (PRESETS); a cell may
keep older names for them (`alias`).

The injector acts on the simulated world only (it may read the simulator's truth, as the world
"knows" where things are); the executor has to notice what happened by sensing. Which objects
a kind of target means is the cell's word (`FaultTargets`, in its SimSetup): the engine names
no object. Every opportunity of a fault is counted as the run goes; the one its `when` names
(or the one drawn from the seed among the first N) gets it, so a run whose plan has fewer
opportunities reports the fault as not injected.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from .fault_file import FaultSpec, parse_faults
from .fault_kinds import check_kind
from .fault_world import act

if TYPE_CHECKING:
    from .belief import Belief

MOVE_RANGE_M = (0.02, 0.09)
FIXTURE_MOVE_M = 0.02
BAD_RANGE_M = (0.10, 0.40)

@dataclass(frozen=True)
class FaultTargets:
    """What a cell lets faults act on, by kind: bodies that may be moved on the table
    (`movable`), that may slip out of a hand (`graspable`), fixtures that may move (parts
    standing in them move along), and further kinds of its own (`kinds`: name -> objects).
    "part" (the scene's parts) and "body" (its loose bodies) are known without being said."""

    movable: tuple[str, ...] = ()
    graspable: tuple[str, ...] = ()
    fixtures: tuple[str, ...] = ()
    kinds: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    def names(self, kind: str, cell=None) -> tuple[str, ...]:
        """The objects of `kind` in `cell`; ValueError for a kind the cell does not declare."""
        table = {"movable": self.movable, "graspable": self.graspable, "fixture": self.fixtures, **self.kinds}
        if cell is not None:
            table.setdefault("part", tuple(getattr(cell, "part_names", ())))
            table.setdefault("body", tuple(cell.objects))
        if kind not in table:
            raise ValueError(f"sim executor: no objects of kind {kind!r} in this cell; its kinds: "
                             f"{', '.join(table)}")
        return tuple(table[kind])


def preset(name: str, targets: FaultTargets, parts: int, estimates: int) -> FaultSpec:
    """The named kind as a fault of the format (its opportunity drawn from the seed), under
    the name it was asked by (a cell's alias stays the name in the report)."""
    kind = check_kind(name)
    entry = {
        "move-object": {"when": {"after_event": "localize", "occurrence": {"among": max(1, len(targets.movable))}},
                        "do": "move", "target": {"kind": "movable"}, "distance_m": list(MOVE_RANGE_M)},
        "drop-grasp": {"when": {"after_event": "close"}, "do": "detach", "from": "gripper",
                       "target": {"kind": "graspable"}},
        "lose-part": {"when": {"after_event": "attach", "occurrence": {"among": max(1, parts)}}, "do": "detach",
                      "from": "tool", "target": {"kind": "part"}},
        "move-fixture": {"when": {"before_event": "attach", "occurrence": {"among": max(1, parts)}}, "do": "move",
                         "target": {"kind": "fixture"}, "distance_m": FIXTURE_MOVE_M},
        "bad-localization": {"when": {"picture": {"among": max(1, estimates)}}, "do": "spoil-camera",
                             "camera": "depth", "mode": "offset", "offset_m": list(BAD_RANGE_M)},
    }[kind]
    return parse_faults([{"name": name, **entry}], f"fault kind {name}")[0]


class Fault:
    """One fault of a run: its spec, its seeded draws, and what became of it."""

    def __init__(self, spec: FaultSpec, seed: int, index: int = 0) -> None:
        self.spec = spec
        self.rng = np.random.default_rng([int(seed), 16] if index == 0 else [int(seed), 16, index])
        w = spec.when
        self.at = int(self.rng.integers(0, w.among)) if w.among else w.occurrence - 1   # the opportunity (0-based)
        self.seen = 0
        self.step: str | None = None          # where it was injected
        self.detail = ""
        self.detected = False
        self.pictures_left = 0                # a camera fault: spoiled pictures still to come

    @property
    def kind(self) -> str:
        return self.spec.name

    def due(self) -> bool:
        """Count an opportunity; True (once) at the chosen one."""
        if self.step is not None:
            return False
        hit = self.seen == self.at
        self.seen += 1
        return hit

    def injected(self, step: str, detail: str) -> None:
        """The fault happened at `step` (what it did: `detail`)."""
        self.step, self.detail = step, detail

    def record(self, goal_in_sim: bool | None) -> dict:
        """The fault's entry in the run report: where, whether sensed, whether recovered from."""
        s = self.spec
        return {"kind": self.kind, "action": s.action, "target": s.target or (s.kind and f"kind {s.kind}"),
                "step": self.step, "detected": bool(self.step and self.detected),
                "recovered": bool(self.step and self.detected and goal_in_sim),
                "injected": self.step is not None, "opportunity": self.at, "detail": self.detail}

    def draw(self, pair: tuple[float, float]) -> float:
        lo, hi = pair
        return lo if hi <= lo else float(self.rng.uniform(lo, hi))

    def shift(self, lo: float, hi: float | None = None) -> np.ndarray:
        """A horizontal shift of length in [lo, hi] (exactly lo without hi) in a random direction."""
        d = self.draw((lo, lo if hi is None else hi))
        a = float(self.rng.uniform(0, 2 * np.pi))
        return np.array([d * np.cos(a), d * np.sin(a), 0.0])


class CellFaults:
    """The run's faults acted out in the simulated cell at their opportunities as the executor
    meets them, and whether sensing noticed them. They act on the world only: the executor
    learns of them by sensing, never from here. Hooks: `before` a step, at its `end` (its
    motions ran: what slips from a hand or a tool), `after` it (its localization included),
    and each depth picture (`bad_localization`, after the camera's `render_static`)."""

    def __init__(self, faults: list[Fault], cell, belief: Belief, targets: FaultTargets | None = None) -> None:
        self.faults, self.cell, self.belief = list(faults), cell, belief
        self.targets = targets or FaultTargets()
        self.n_step = 0
        self._picture: list[Fault] = []        # the camera faults spoiling the current picture
        self._wrap_cameras(any(f.spec.action == "spoil-camera" for f in self.faults))

    @property
    def injector(self) -> Fault | None:
        """The run's first fault (None: a run without one)."""
        return self.faults[0] if self.faults else None

    def noticed(self) -> None:
        """Something unexpected was sensed: after an injection, that is the fault detected."""
        for f in self.faults:
            if f.step is not None:
                f.detected = True

    def records(self, goal_in_sim: bool | None) -> list[dict]:
        """The report's "faults": one entry per fault of the run."""
        return [f.record(goal_in_sim) for f in self.faults]

    # ------------------------------------------------------------------ opportunities
    def candidates(self, f: Fault) -> tuple[str, ...]:
        s = f.spec
        return (s.target,) if s.target else self.targets.names(s.kind, self.cell)

    def eligible(self, f: Fault, name: str) -> bool:
        """Whether the world lets `f` act on `name` now (truth: the injector is the world)."""
        c, action = self.cell, f.spec.action
        if action == "detach":
            frm = f.spec.detach_from
            if frm == "gripper":
                return name in c.held.values()
            if frm == "tool":
                return name in getattr(c, "part_names", ()) and c.part_on_tool(name)
            return any(k[0] == name and c.seated(*k) for k in c.seats) or name in getattr(c, "inserted", {})
        if action == "shift-in-hand":
            return name in c.held.values()
        if name not in c.objects:
            return False
        return action == "remove" or (name not in c.held.values() and not any(
            k[0] == name and c.seated(*k) for k in c.seats))

    def involved(self, f: Fault, moment: str, name: str, ids, trajs, geo0, attached_now) -> list[str]:
        """The candidates of `f` this moment of the step is an opportunity for."""
        w, cands = f.spec.when, self.candidates(f)
        events = [e for t in trajs for e in t.get("events", ())]
        if w.event == "close":
            hit = [e["object"] for e in events if e["kind"] == "close" and self.belief.on_table(geo0, e["object"])]
        elif w.event == "attach":
            parts = [e["part"] for e in events if e["kind"] == "attach"] if moment == "before" else attached_now
            hit = [p for p in parts] + [self.cell.part_on(p) for p in parts if p in self.cell.part_specs]
        elif w.event == "localize":
            hit = [] if name.endswith(".reach") else [e["object"] for e in events if e["kind"] == "localize"
                                                      and self.belief.on_table(geo0, e["object"])]
        elif w.skill is not None:
            hit = list(ids) + [e.get(k) for e in events for k in ("object", "part", "child", "parent")]
        else:
            hit = list(cands)
        return [n for n in dict.fromkeys(hit) if n in cands and self.eligible(f, n)]

    def _moment(self, moment: str, label: str, name: str, ids, trajs, geo0, attached_now=(), actions=None) -> None:
        for f in self.faults:
            w = f.spec.when
            if f.step is not None or w.moment != moment or (actions is not None and f.spec.action not in actions) \
                    or (actions is None and moment == "after" and f.spec.action == "detach"):
                continue
            if (w.step is not None and self.n_step != w.step) or (w.skill is not None and name != w.skill):
                continue
            if f.spec.action == "spoil-camera":
                if f.due():
                    f.pictures_left = f.spec.pictures
                    f.injected(label, f"the next {f.spec.pictures} {f.spec.camera} picture(s): {f.spec.mode}")
                continue
            for target in self.involved(f, moment, name, ids, trajs, geo0, attached_now):
                if f.due():
                    detail = act(self.cell, f, target)
                    if detail:
                        f.injected(label, detail)
                    break

    def before(self, label: str, name: str, ids, trajs, geo0) -> None:
        """Before a step moves: faults whose `when` is before it."""
        self.n_step += 1
        self._moment("before", label, name, ids, trajs, geo0)

    def end(self, label: str, name: str, ids, trajs, geo0, attached_now) -> None:
        """The step's motions ran (before the executor's checks): what slips from a hand, a tool
        or a seat."""
        self._moment("after", label, name, ids, trajs, geo0, attached_now, actions=("detach",))

    def after(self, label: str, name: str, ids, trajs, geo0) -> None:
        """The step is done, its localization included: what moves in the world."""
        self._moment("after", label, name, ids, trajs, geo0)

    # ------------------------------------------------------------------ cameras
    def _wrap_cameras(self, spoil: bool) -> None:
        """The camera faults spoil pictures where they are taken: the scene's render methods
        of this cell, wrapped (the world's sensor, not the executor's reading of it). A cell
        reused by a later run gets its own cameras back, or this run's wrapping of them."""
        c = self.cell
        unspoiled = c.__dict__.get("_cameras_unspoiled")
        if unspoiled is None and not spoil:
            return
        if unspoiled is None:
            unspoiled = c._cameras_unspoiled = (c.render_static, c.render_wrist)
        depth, wrist = unspoiled
        if not spoil:
            c.render_static, c.render_wrist = depth, wrist
            return

        def render_static():
            cloud = depth()
            self._picture = []
            for f in self.faults:
                if f.spec.action != "spoil-camera" or f.spec.camera != "depth":
                    continue
                if f.spec.when.moment == "picture" and f.step is None and f.due():
                    f.pictures_left = f.spec.pictures
                    f.injected(f"depth picture {f.seen}", "")
                if f.pictures_left > 0:
                    f.pictures_left -= 1
                    cloud = self._spoil_cloud(f, cloud)
            return cloud

        def render_wrist(arm: str):
            image = wrist(arm)
            for f in self.faults:
                if f.spec.action == "spoil-camera" and f.spec.camera == "wrist" and f.pictures_left > 0 \
                        and f.spec.mode != "offset":
                    f.pictures_left -= 1
                    rgb = np.zeros_like(image.rgb) if f.spec.mode == "empty" else \
                        f.rng.integers(0, 256, image.rgb.shape, dtype=np.uint8)
                    image = replace(image, rgb=rgb)
                    f.detail = f.detail or f"a wrist picture of the {arm} arm: {f.spec.mode}"
            return image

        c.render_static, c.render_wrist = render_static, render_wrist

    def _spoil_cloud(self, f: Fault, cloud):
        """A depth picture without points, or of uniform noise in the workspace; an offset one is
        spoiled where its estimates are made (`bad_localization`)."""
        if f.spec.mode == "offset":
            self._picture.append(f)
            return cloud
        pts = np.asarray(cloud.points, float)
        if f.spec.mode == "empty":
            new = pts[:0]
        else:
            lo, hi = self.cell.workspace_bounds
            new = f.rng.uniform(lo, hi, (max(len(pts), 1000), 3))
        f.detail = f.detail or f"a depth picture: {f.spec.mode} ({len(new)} points)"
        return replace(cloud, points=new, entity_ids=np.full(len(new), -1, dtype=np.int64))

    def bad_localization(self, phase: str, names, est: dict) -> None:
        """A picture spoiled with an offset: every estimate made from it is off by one shift."""
        for f in self._picture:
            v = f.shift(*f.spec.offset_m)
            for n in names:
                if n in est:
                    e = est[n]
                    T = np.array(e.pose, float)
                    T[:3, 3] += v
                    est[n] = type(e)(T, e.fitness, e.rmse, e.n_points, e.source)
            f.detail = f.detail or f"{phase}: the estimates of {', '.join(n for n in names if n in est)} " \
                                   f"shifted by {1000 * np.linalg.norm(v):.0f} mm"
            if f.step and f.step.startswith("depth picture"):
                f.step = phase
        self._picture = []


def faults_of(kind: str | None, specs: list[FaultSpec], seed: int, targets: FaultTargets, cell, parts: int,
              estimates: int) -> list[Fault]:
    """The run's faults: the named kind's preset (if any) first, then a fault file's; each
    target and kind checked against the cell (ValueError naming the fault's source)."""
    specs = ([preset(kind, targets, parts, estimates)] if kind else []) + list(specs)
    objects = set(cell.objects) | set(getattr(cell, "part_names", ()))
    for s in specs:
        if s.target is not None and s.target not in objects:
            raise ValueError(f"{s.source}: no object {s.target!r} in this cell; its objects: "
                             f"{', '.join(sorted(objects))}")
        if s.kind is not None:
            try:
                targets.names(s.kind, cell)
            except ValueError as exc:
                raise ValueError(f"{s.source}: {str(exc).removeprefix('sim executor: ')}") from None
    return [Fault(s, seed, i) for i, s in enumerate(specs)]
