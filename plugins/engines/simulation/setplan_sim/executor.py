"""The "sim" executor: geometric (L2) steps run in a SAPIEN scene (L3), perception closes the loop.

Any cell whose geometric model offers `simulation()` (a SimSetup: how to build its SimScene,
which bodies the depth camera localizes, which parts follow which body) can run here. The
executor is driven by the trajectories' events (setplan_geometry.state): it closes and opens
grippers, attaches parts to tool tips, inserts parts into targets and waits for seats where
the geometric skills say so, and judges each on the simulator's own poses.

`observe` renders the stationary depth camera, localizes every loose body and writes the
ESTIMATED poses into the world's GeoState; the planner never sees SAPIEN's ground truth
(`ground_truth_pose` is read only to log localization errors for the report). A failed
grasp, attach or insertion backs the arm(s) off along the executed trajectories, re-localizes
what lies on the table and raises OperatorFailure with the observed state, so the planner
re-plans from there.

Faults and recovery (docs/execution.md): a seeded `fault` (faults.py) may be injected once;
the executor notices by sensing, never by reading the truth (checks.py). The goal is judged in
the cell at the end (goal.py: `goal_in_sim`, `goal_holds()`), and the planner's success follows it.

SimExecutor composes one part per job, all sharing the run's RunLog: Perception
(perception.py), CellFaults (faults.py), StepChecks (checks.py), Recovery (recovery.py), the
StepRunner (steps.py), the goal check (goal.py) and the RunReport (report.py).
"""
from __future__ import annotations

import atexit
import os
import time

from setplan import Executor, OperatorFailure, State
from setplan.progress import current as progress

from .belief import Belief, Holding, geo_of, with_geo
from .checks import StepChecks
from .fault_file import load_fault_file
from .faults import CellFaults, Fault, check_kind, faults_of
from .goal import check_goal, goal_in_sim
from .held import HeldLook
from .observe import Reachability
from .perception import Perception
from .recovery import Recovery
from .report import (
    REPORT_SUFFIX,
    RunLog,
    RunReport,
    check_recording,
    max_step_retries,
    start_recording,
    summary_lines,
)
from .setup import PERCEPTION, SimSetup, planned_world
from .steps import StepRunner

__all__ = ["PERCEPTION", "REPORT_SUFFIX", "SimExecutor", "SimSetup", "planned_world"]

L2 = "L2"


def rss_mb() -> float | None:
    """The process's resident memory now [MB] (Linux /proc; None elsewhere): each step record
    carries it, so a run whose memory grows with its length shows where."""
    try:
        with open("/proc/self/statm") as fh:
            return round(int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20, 1)
    except (OSError, ValueError, IndexError):
        return None


def _logged(name: str, doc: str) -> property:
    """A read-only view of one of the run log's lists (the executor's attribute of old)."""
    return property(lambda self: getattr(self.log, name), doc=doc)


class SimExecutor(Executor):
    """Runs bottom-level (L2) steps in the simulated cell.

    Args:
        domain: the composed domain (its "world" instance: the geometric world planned in).
        seed, noise: the cell's initial-placement noise (seeded) [m].
        record: GIF path, or an .mp4 path for a VIDEO_SIZE H.264 video (VIDEO_FPS, a time-lapse
            at VIDEO_SPEED; streamed, so memory does not grow). The report (`report()`) is
            written next to it after every executed step (same stem, REPORT_SUFFIX: never the
            plan file's `run.json`); the recording when the goal holds in the observed state,
            on `finish()`, or at process exit.
        cell: an existing SimCell to reuse (tests); it is reset with `seed`.
        wrist: what the wrist camera (pycolmap absolute pose) does at localize steps: "verify"
            (default: an independent check of the depth estimate before the interaction,
            reported in `wrist_checks`), "fallback" (estimate only when the depth camera did
            not find the target), "always" (replace the depth estimate), or False. Seen
            straight down from the L2 view pose the wrist estimate is worse than the depth one
            (3-8 mm against < 1 mm in the runs measured), so it checks rather than replaces.
        fps: GIF frames per simulated second (an MP4 takes VIDEO_FPS and VIDEO_SPEED).
        fault: inject one fault of this kind (fault_kinds.KINDS) at an opportunity drawn from `seed`.
        fault_file: a fault file (docs/execution.md): its faults are injected too.
    """

    steps = _logged("steps", "one record per executed step")
    localization = _logged("localization", "the estimates the planner saw, with their true error")
    events = _logged("events", "what happened, in order, as people read it")
    wrist_render_s = _logged("wrist_render_s", "wrist-camera render times [s]")
    wrist_checks = _logged("wrist_checks", "the wrist camera's checks of depth estimates")
    rejected = _logged("rejected", "estimates the checks refused (with their true error)")
    pre_checks = _logged("pre_checks", "looks before a step touches a body (errors logged)")

    def __init__(self, domain, seed: int = 0, noise: float = 0.05, record: str | None = None,
                 cell=None, wrist: str | bool = "verify", fps: float = 5.0, fault: str | None = None,
                 fault_file: str | None = None) -> None:
        if fault is not None:
            check_kind(fault)
        specs = load_fault_file(fault_file) if fault_file else []
        check_recording(record)
        world = domain.initial.get("world")
        if world is None:
            raise ValueError("the sim executor needs the geometric level L2 (no 'world' instance)")
        model = world["geo"].model
        if not hasattr(model, "simulation"):
            raise ValueError(f"cell {world.get('cell')!r} has no simulation (its geometric model offers no "
                             f"simulation())")
        self.domain = domain
        self.setup: SimSetup = model.simulation()
        self.log = RunLog()
        self.run_report = RunReport(self.log, seed, noise, 0, record)
        t0 = time.perf_counter()
        # execution runs in the world the planner sampled and planned in (its true poses)
        initial = planned_world(world)
        if cell is None:
            cell = self.setup.make(noise, seed, initial)
        else:
            cell.reset(seed, initial=initial)
        self.cell = cell
        # the parts this run inserts: the scene's that the planned world holds (a reused scene
        # may hold more)
        self.n_parts = sum(p in geo_of(domain.initial).object_pose for p in getattr(cell, "part_names", ()))
        self.run_report.parts = self.n_parts
        # parts standing in a body follow its estimate: where the scene put them (a reused
        # scene may hold more parts than this domain, laid out for its own count)
        self.followers = dict(self.setup.followers)
        for p in getattr(cell, "part_specs", {}).values():
            self.followers.setdefault(p.parent, {})[p.name] = p.T_parent
        self.run_report.build_s = time.perf_counter() - t0
        self.seed, self.noise, self.record, self.wrist = seed, noise, record, wrist
        self._finished = False
        self.run_report.t_start = time.perf_counter()
        if record:
            start_recording(cell, record, fps)
            atexit.register(self.finish)
        vision = self.setup.vision(domain.services)
        self.objects = tuple(self.setup.localizable)
        self.specs = {n: vision.ObjectSpec(n, size, color) for n, (size, color) in self.setup.localizable.items()}
        faults = faults_of(fault, specs, seed, self.setup.fault_targets, cell, max(1, self.n_parts),
                           2 * len(self.objects))
        self.belief = Belief(self.objects, self.followers)
        self.holding = Holding()
        self.faults = CellFaults(faults, cell, self.belief, self.setup.fault_targets)
        self.perception = Perception(cell, vision, self.specs, self.belief, noise, self.faults, self.log)
        self.reachability = Reachability(cell, getattr(model, "engine", None),
                                         {n: size for n, (size, _) in self.setup.localizable.items()})
        engine = getattr(model, "engine", None)
        self.held = HeldLook(cell, self.perception, engine) if engine is not None else None
        self.recovery = Recovery(cell, self.perception, self.belief, self.faults, self.holding, self.reachability,
                                 self.held)
        self.checks = StepChecks(cell, self.perception, self.belief, self.faults, self.holding, self.recovery,
                                 self.log, tuple(self.setup.recheck))
        self.runner = StepRunner(cell, self.perception, self.checks, self.recovery, self.faults, self.belief,
                                 self.holding, self.log, wrist)

    # ------------------------------------------------------------------ what its parts hold
    @property
    def vision(self):
        """The perception functions localization runs with (a test may wrap them)."""
        return self.perception.vision

    @vision.setter
    def vision(self, value) -> None:
        self.perception.vision = value

    @property
    def fault(self) -> Fault | None:
        """The run's (first) fault (None: no fault)."""
        return self.faults.injector

    @property
    def build_s(self) -> float:
        """How long the cell took to build or reset [s]."""
        return self.run_report.build_s

    _geo = staticmethod(geo_of)
    _with_geo = staticmethod(with_geo)

    def _fail(self, state: State, done: list, reason: str, **how):
        """End a step as failed in the cell (Recovery.fail: back off, look again, raise)."""
        return self.recovery.fail(state, done, reason, **how)

    # ------------------------------------------------------------------ the Executor contract
    def observe(self, state: State) -> State:
        """The world as sensed before planning: every object localized in the depth picture."""
        geo = geo_of(state)
        est = self.perception.localize_static(geo, list(self.objects), "observe")
        missing = [n for n in self.objects if n not in est]
        if missing:
            self.log.events.append(f"observe: kept the nominal pose of {missing}")
        progress().note(f"sensed the cell: {len(est)} of {len(self.objects)} bodies localized in the depth picture")
        return with_geo(state, self.belief.poses_with(geo, est))

    def execute(self, step, state: State, predicted) -> State:
        """Run an L2 step in the cell (other levels' steps only change the state); the report
        is rewritten after it, and the recording saved once the goal holds in the observation."""
        consumed = [step.binding[r.name].id for r in step.operator.inputs if r.consumed]
        after = state.replaced(list(consumed) + list(predicted.removed), predicted.instances())
        if step.operator.level != L2 or "world" not in state:
            return after
        t0 = time.perf_counter()
        c = self.cell
        sim0, frames0 = c.n_steps, c.n_frames
        name, b = step.operator.name, step.binding
        trajs = list(predicted.info.get("trajectories", []))
        geo_after = geo_of(after)
        done: list = []
        rec = {"step": step.label(), "skill": name}
        try:
            result = self.runner.run_step(step.label(), name, b, state, geo_after, trajs, done)
        except OperatorFailure as exc:
            rec.update(ok=False, failure=exc.reason)
            self.log.events.append(f"{step.label()}: {exc.reason}")
            raise
        finally:
            rec.update(wall_s=round(time.perf_counter() - t0, 3), sim_s=round((c.n_steps - sim0) * c.timestep, 2),
                       physics_steps=c.n_steps - sim0, frames=c.n_frames - frames0, rss_mb=rss_mb())
            self.log.steps.append(rec)
            self._write_report()
            progress().step(self._shown(step), ok="failure" not in rec,
                            detail=f"{rec['sim_s']:.1f} s simulated" + (f"; {rec['failure']}" if "failure" in rec else ""))
        rec["ok"] = True
        changed = [i.id for i in predicted.instances() if i.id != "world"]
        for part in self.holding.attached_now:
            self.holding.attached_by[part] = (state, changed)
        for seat in self.holding.seated_now:       # what to undo should the seat come apart
            self.holding.seated_by[seat] = (state, changed + consumed)
        observed = with_geo(after, result)
        if self.domain.goal_holds(observed):
            self.finish()
        return observed

    def _shown(self, step) -> str:
        """A step as a person reads it: in the original domain's ids where the domain was
        harmonized (`pick(arm=left, ...)`, not `arm=∅.left.holds`), without the geometric world
        every L2 step binds."""
        op, binding, params = step.operator.name, {r: i.id for r, i in step.binding.items()}, dict(step.params)
        translation = getattr(self.domain, "translation", None)
        if translation is not None:
            try:
                ref = translation.plan([step])[0]
                op, binding, params = ref.operator, dict(ref.bindings), dict(ref.params)
            except Exception:  # noqa: BLE001 - only a progress label: the harmonized one stands
                pass
        args = ", ".join(f"{r}={v}" for r, v in binding.items() if r != "world")
        extra = ", ".join(f"{k}={v}" for k, v in params.items())
        return f"{op}({args}{'; ' + extra if extra else ''})"

    def goal_holds(self) -> bool:
        """The goal judged in the cell (the simulator's own check), for the planner's success."""
        return goal_in_sim(self.cell, self.check_goal())

    def why_unreachable(self, state: State) -> str:
        """Why the cell, as its sensors show it, cannot reach the goal ('' where they show no
        reason): asked when re-planning from the observed state found no plan, so that a body
        gone, out of reach, off the table or tipped is named instead of a bare 'no plan'."""
        judge = self.reachability
        try:
            geo = geo_of(state)
        except (KeyError, AttributeError):        # a state without the world's geometry
            return ""
        for name in (n for n in self.belief.free_objects(geo) if n in judge.sizes):
            why = judge.why_unreachable(name)
            if why:
                return why
        for name in (h[0] for h in geo.held.values() if h and h[0] in judge.sizes):
            if judge.seen(name) is None:           # in a hand: only its absence is certain
                return f"{name} is gone: the depth camera sees it nowhere in the cell"
        return ""

    def check_goal(self) -> dict:
        """The goal checked in the cell, on the simulator's own state: every seat, what each
        part is on, and the cell's own check (`goal_in_sim` and `goal_holds()` read it)."""
        return check_goal(self.cell, self.setup.goal)

    # ------------------------------------------------------------------ report
    def report(self) -> dict:
        """The run report (the plan file's `extras.execution`)."""
        check = self.check_goal()
        goal = goal_in_sim(self.cell, check)
        return self.run_report.build(self.cell, check, goal, self.faults.records(goal))

    def max_step_retries(self) -> int:
        """The most times one step ran again after failing, before it succeeded: what the
        planner's retry budget counts (report.max_step_retries)."""
        return max_step_retries(self.log.steps)

    def summary_lines(self, errs: list[dict]) -> list[str]:
        """A readable table of the localization errors `errs` for people (report.py)."""
        return summary_lines(errs, self.log.wrist_checks)

    def report_path(self):
        """Where the report goes: next to the recording (None without `record`)."""
        return self.run_report.path()

    def files(self) -> dict[str, str]:
        """The files this executor writes ({what: path}), for the command to print."""
        return self.run_report.files()

    def _write_report(self, rep: dict | None = None) -> None:
        if self.record:
            self.run_report.write(rep or self.report())

    def finish(self) -> dict:
        """Write the recording and the report (once); returns the report."""
        rep = self.report()
        atexit.unregister(self.finish)    # held by atexit, the executor and its cell would outlive the run
        if self.record and not self._finished:
            self._finished = True
            self.cell.stop_recording()
            t0 = time.perf_counter()
            if self.cell.n_frames:
                self.cell.save_recording(self.record)
            rep["gif_s"] = round(time.perf_counter() - t0, 2)
            self._write_report(rep)
        return rep
