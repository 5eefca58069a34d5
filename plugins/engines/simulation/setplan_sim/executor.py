"""The "sim" executor: geometric (L2) steps run in a SAPIEN scene (L3), perception closes the loop.

Any cell whose geometric model offers `simulation()` (a SimSetup: how to build its SimScene,
which bodies the depth camera localizes, which parts follow which body) can run here. The
executor is driven by the trajectories' events (setplan_geometry.state): it closes and opens
grippers, attaches parts to tool tips, inserts parts into targets and waits for seats where
the geometric skills say so, and judges each on the simulator's own poses.

`observe` renders the stationary depth camera, localizes every loose body and writes the
ESTIMATED poses into the world's GeoState; the planner never sees SAPIEN's ground truth
(`ground_truth_pose` is read here only to log localization errors for the report). A failed
grasp, attach or insertion backs the arm(s) off along the executed trajectories, re-localizes
what lies on the table and raises OperatorFailure with the observed state, so the planner
re-plans from there.

Faults and recovery (docs/execution.md): a seeded `fault` (faults.py) may be injected once;
the executor notices by sensing, never by reading the truth: every depth estimate is checked
against its prior, the body's model (resting on the table) and, when it surprises, a second
picture; a body a step will touch is looked at again before the step moves; after each step
the grippers' openings say whether each hand still holds what it should, and the tool's part
sensor whether a part is still on its tip. The goal is judged in the cell at the end
(`goal_in_sim`, `goal_holds()`), and the planner's success follows it.
"""
from __future__ import annotations

import atexit
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from setplan import Executor, OperatorFailure, State
from setplan.progress import current as progress

from .faults import (
    BAD_LOCALIZATION,
    DROP_GRASP,
    FIXTURE_MOVE_M,
    LOSE_SCREW,
    MOVE_FIXTURE,
    MOVE_OBJECT,
    MOVE_RANGE_M,
    FaultInjector,
    FaultTargets,
    check_kind,
)

L2 = "L2"
SEAT_WAIT_S = 0.6        # [s] a joined part may take this long to come to rest in its seat
MIN_FITNESS = 0.5        # registration inlier fraction below which an object counts as not found
PRIOR_MARGIN_M = 0.10    # an estimate farther than the prior's radius plus this is implausible
SURPRISE_M = 0.02        # farther than this from the prior: confirmed by a second picture
AGREE_M = 0.015          # two pictures agree within this
REST_TOL_M = 0.015       # a body on the table: its centre this close to its resting height
TILT_TOL_DEG = 10.0
MOVED_M = 0.015          # a body checked before a step, farther than this from the belief: moved
GRIP_TOL_M = 0.004       # gripper opening within this of the grasp width: still holding
PICTURES = 3             # at most this many depth pictures for one estimate


def planned_world(world) -> dict[str, np.ndarray] | None:
    """{name: 4x4 pose} of the world instance's sampled initial world (None where its model
    samples none): where the simulated bodies start."""
    if world.get("truth") is None:
        return None
    from setplan_geometry.sampling import true_poses
    return true_poses(world)


VIDEO_SIZE = (320, 240)     # an MP4 recording (record="*.mp4") is rendered at this size,
VIDEO_FPS = 10.0            # plays at this rate and
VIDEO_SPEED = 4.0           # this many times faster than simulated time (a frame per 0.4 s):
                            # every frame is a CPU render, and a demo's runs simulate ~10 minutes
REPORT_SUFFIX = ".execution.json"    # the report beside a recording: run.mp4 -> run.execution.json
RECORDINGS = (".gif", ".mp4")
PERCEPTION = "perception"   # the service the parts are localized with (a sensor supplier registers it)


def _refuse_foreign_file(path: Path) -> None:
    """The report is rewritten after every step: refuse to start where `path` holds something
    else than an earlier execution report (a plan file, anything a user named so)."""
    if not path.exists():
        return
    try:
        data = json.loads(path.read_text())
        ours = isinstance(data, dict) and {"steps", "render", "goal_check"} <= set(data)
    except (OSError, ValueError):
        ours = False
    if not ours:
        raise ValueError(f"sim executor: {path} exists and is not an execution report; it is not overwritten "
                         f"(move it, or record to another name)")


def _sensor_error(exc: Exception) -> str:
    """A sensor library's exception in one plain line (open3d's carry ANSI colours and C++
    signatures)."""
    import re
    text = re.sub(r"\x1b\[[0-9;]*m", "", str(exc)).strip()
    text = text.split(": ")[-1] if "[Open3D" in text else text
    return f"{type(exc).__name__}: {' '.join(text.split())[:200]}"


@dataclass
class SimSetup:
    """What a cell tells the executor. build(noise, seed) -> SimScene; localizable: the loose
    bodies the depth camera finds (name -> (size, colour)); followers: parts that stand in a
    body at fixed poses and follow its estimate (body -> {part: T_body_part}); goal(scene) ->
    dict, the cell's own check of the goal in the simulator ("holds": its verdict);
    fault_targets: what each fault kind may touch (faults.py); recheck: the bodies looked at
    again before an arm reaches for them."""

    build: Callable
    localizable: Mapping[str, tuple]
    followers: Mapping[str, Mapping[str, np.ndarray]] = field(default_factory=dict)
    goal: Callable | None = None
    perception: object = None
    fault_targets: FaultTargets = field(default_factory=FaultTargets)
    recheck: tuple[str, ...] = ()

    def make(self, noise: float, seed: int, initial: Mapping[str, np.ndarray] | None = None):
        """build(noise, seed, initial=...) where the cell's build takes the planned world's
        poses, else build(noise, seed) (the scene then draws its own)."""
        import inspect
        try:
            takes = "initial" in inspect.signature(self.build).parameters
        except (TypeError, ValueError):
            takes = False
        return self.build(noise, seed, initial=initial) if takes else self.build(noise, seed)

    def vision(self, services: Mapping | None = None):
        """The perception functions (localize, refine_with_wrist, Estimate, ObjectSpec,
        symmetric_pose_error): the cell's own, else the domain's registered service
        "perception" (the vision supplier's, with setplan-vision[perception]). The engine
        reaches a sensor through the registry and imports no supplier."""
        if self.perception is None:
            service = (services or {}).get(PERCEPTION)
            if service is None:
                raise RuntimeError(f"sim executor: no {PERCEPTION!r} service is registered to localize the "
                                   f"parts with (install setplan-vision[perception])")
            self.perception = service.get()
        return self.perception


class SimExecutor(Executor):
    """Runs bottom-level (L2) steps in the simulated cell.

    Args:
        domain: the composed domain (its "world" instance gives the screw count).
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
        fault: inject one fault of this kind (faults.KINDS) at an opportunity drawn from `seed`.
    """

    def __init__(self, domain, seed: int = 0, noise: float = 0.05, record: str | None = None,
                 cell=None, wrist: str | bool = "verify", fps: float = 5.0, fault: str | None = None) -> None:
        if fault is not None:
            check_kind(fault)
        if record and Path(record).suffix.lower() not in RECORDINGS:
            raise ValueError(f"sim executor: cannot record to {record}: a recording is a "
                             f"{' or '.join(RECORDINGS)} file")
        if record:
            _refuse_foreign_file(Path(record).with_suffix(REPORT_SUFFIX))
        world = domain.initial.get("world")
        if world is None:
            raise ValueError("the sim executor needs the geometric level L2 (no 'world' instance)")
        model = world["geo"].model
        if not hasattr(model, "simulation"):
            raise ValueError(f"cell {world.get('cell')!r} has no simulation (its geometric model offers no "
                             f"simulation())")
        self.domain = domain
        self.setup: SimSetup = model.simulation()
        self.n_screws = int(world.get("screws") or 0)
        t0 = time.perf_counter()
        # execution runs in the world the planner sampled and planned in (its true poses)
        initial = planned_world(world)
        if cell is None:
            cell = self.setup.make(noise, seed, initial)
        else:
            cell.reset(seed, initial=initial)
        self.cell = cell
        # parts standing in a body follow its estimate: where the scene put them (a reused
        # scene may hold more parts than this domain, laid out for its own count)
        self.followers = dict(self.setup.followers)
        for p in getattr(cell, "part_specs", {}).values():
            self.followers.setdefault(p.parent, {})[p.name] = p.T_parent
        self.build_s = time.perf_counter() - t0
        self.seed, self.noise, self.record, self.wrist = seed, noise, record, wrist
        self.steps: list[dict] = []
        self.localization: list[dict] = []
        self.events: list[str] = []
        self.wrist_render_s: list[float] = []
        self.wrist_checks: list[dict] = []
        self._static_render_s: list[float] = []
        self._finished = False
        self._t_start = time.perf_counter()
        self._frame0 = 0
        if record:
            video = str(record).lower().endswith(".mp4")
            cell.start_recording(VIDEO_FPS if video else fps, size=VIDEO_SIZE if video else None,
                                 speed=VIDEO_SPEED if video else 1.0, path=record if video else None)
            atexit.register(self.finish)
        self.vision = self.setup.vision(domain.services)
        self.objects = tuple(self.setup.localizable)
        self.specs = {n: self.vision.ObjectSpec(n, size, color) for n, (size, color) in self.setup.localizable.items()}
        self.fault = None if fault is None else FaultInjector(fault, seed, self.setup.fault_targets,
                                                              max(1, self.n_screws), 2 * len(self.objects))
        self.rejected: list[dict] = []        # estimates the checks refused (with their true error)
        self.pre_checks: list[dict] = []      # looks before a step touches a body (errors logged)
        self._grip: dict[str, tuple[str, float]] = {}      # arm -> (object, grasp width) at its close
        self._attached_by: dict[str, tuple[State, list[str]]] = {}   # part -> (state before, ids changed)
        self._attached_now: list[str] = []
        self._label = ""
        self._reached = False            # the last step was a free-space motion to a contact

    # ------------------------------------------------------------------ geometry helpers
    @staticmethod
    def _geo(state: State):
        return state["world"]["geo"].state

    @staticmethod
    def _with_geo(state: State, geo) -> State:
        world = state["world"]
        return state.replaced([], [world.with_roles(geo=world["geo"].with_state(geo))])

    def _poses_with(self, geo, estimates: dict[str, np.ndarray]):
        """GeoState with new object poses; the parts standing in a body follow its estimate."""
        from dataclasses import replace

        from setplan_geometry.se3 import pose_from_T
        poses = dict(geo.object_pose)
        for n, T in estimates.items():
            poses[n] = pose_from_T(T)
        for body, parts in self.followers.items():
            if body not in estimates:
                continue
            for g, T in parts.items():
                if g in poses and g not in geo.attached and not geo.holder_of(g):
                    poses[g] = pose_from_T(estimates[body] @ T)
        return replace(geo, object_pose=poses)

    def _free_objects(self, geo) -> list[str]:
        """Objects resting on the table: not held, not attached to anything held or carried."""
        carried = set()
        for h in geo.held.values():
            if h:
                carried.add(h[0])
                carried.update(geo.children(h[0]))
        carried.update(geo.attached)
        carried.update(p for p, _ in geo.attached.values())
        return [n for n in self.objects if n not in carried]

    # ------------------------------------------------------------------ perception
    def _picture(self, geo, names, phase: str, specs: Mapping | None = None,
                 priors: Mapping | None = None) -> tuple[dict, float, float]:
        """One depth picture + open3d registration of `names`, by default as their own bodies
        with the GeoState's poses as priors (`specs`, `priors` override them per name: a body
        with others seated on it is registered as their joint box): ({name: Estimate}, render
        time, registration time per object)."""
        from setplan_geometry.se3 import T_from_pose
        c = self.cell
        specs, priors = specs or {}, priors or {}
        priors = {n: priors[n] if n in priors else T_from_pose(geo.object_pose[n]) for n in names}
        t0 = time.perf_counter()
        t1 = t0
        try:
            cloud = c.render_static()
            t1 = time.perf_counter()
            est = dict(self.vision.localize(cloud.points, [specs.get(n) or self.specs[n] for n in names], priors,
                                            c.workspace_bounds, cloud.camera_position))
        except Exception as exc:  # noqa: BLE001 - a failed picture is sensed like one that found nothing
            self.events.append(f"{phase}: the depth picture failed ({_sensor_error(exc)}): nothing found in it")
            est = {}
        t_render = t1 - t0
        self._static_render_s.append(t_render)
        t_loc = (time.perf_counter() - t1) / max(1, len(names))
        if self.fault is not None:
            for n in names:
                if n in est and self.fault.due(BAD_LOCALIZATION):
                    e = est[n]
                    est[n] = type(e)(self.fault.bad_estimate(e.pose), e.fitness, e.rmse, e.n_points, e.source)
                    self.fault.injected(phase, f"estimate of {n} shifted by "
                                               f"{1000 * np.linalg.norm(est[n].pose[:3, 3] - e.pose[:3, 3]):.0f} mm")
        return est, t_render, t_loc

    def _implausible(self, geo, name: str, e, radius: float, prior: np.ndarray | None = None,
                     resting_size=None) -> str:
        """Why an estimate cannot be right ('' if it may): not found well enough, too far from
        its prior (default: the belief about `name`), or not resting upright on the table the
        way the body can (checked for a body on the table, or at `resting_size` where given:
        a body with others seated on it, registered as their joint box)."""
        from setplan_geometry.se3 import T_from_pose
        if e is None:
            return "not found in the depth picture"
        if e.fitness < MIN_FITNESS:
            return f"registration fitness {e.fitness:.2f} < {MIN_FITNESS}"
        prior = T_from_pose(geo.object_pose[name]) if prior is None else prior
        d = float(np.linalg.norm(e.pose[:2, 3] - prior[:2, 3]))
        if d > radius + PRIOR_MARGIN_M:
            return f"{1000 * d:.0f} mm from its prior (at most {1000 * (radius + PRIOR_MARGIN_M):.0f} mm)"
        if resting_size is None and self._on_table(geo, name):
            resting_size = self.specs[name].size
        if resting_size is not None:
            table = self.cell.specs[self.cell.world.table]
            rest = float(table.pose[2, 3] + table.size[2] / 2 + resting_size[2] / 2)
            if abs(float(e.pose[2, 3]) - rest) > REST_TOL_M:
                return f"not resting upright on the table: centre {1000 * (e.pose[2, 3] - rest):.0f} mm off its resting height"
            if abs(float(e.pose[2, 2])) < np.cos(np.radians(TILT_TOL_DEG)):
                return "not resting upright on the table: tilted"
        return ""

    @staticmethod
    def _confirmed(pose: np.ndarray, prior: np.ndarray, seen: list[np.ndarray], near_counts: bool) -> bool:
        """A plausible estimate is taken where it lies near its prior (SURPRISE_M; only where
        `near_counts`) or another picture agrees with it (AGREE_M)."""
        return ((near_counts and np.linalg.norm(pose[:2, 3] - prior[:2, 3]) <= SURPRISE_M)
                or any(np.linalg.norm(p[:3, 3] - pose[:3, 3]) <= AGREE_M for p in seen))

    def _on_table(self, geo, name: str) -> bool:
        return self._simple(geo, name) and not geo.holder_of(name)

    def _localize_static(self, geo, names, phase: str, radius: float | None = None,
                         wrist_arms=()) -> dict[str, np.ndarray]:
        """Estimates of `names` that pass the checks: plausible against the prior and the
        model; one that surprises (farther than SURPRISE_M from its prior, or a picture that
        disagrees) is accepted only when a second picture agrees with it. Where the depth
        camera gives none (an arm over the body hides part of it), the wrist camera of an arm
        in `wrist_arms` (it stands where it looked from) may, under the same checks. A body
        without an accepted estimate keeps its prior (reported in the events)."""
        from setplan_geometry.se3 import T_from_pose
        names = [n for n in names if n in self.specs]
        if not names:
            return {}
        radius = max(self.noise, 0.01) if radius is None else radius
        out: dict[str, np.ndarray] = {}
        seen: dict[str, list] = {n: [] for n in names}
        wrist: dict[str, tuple] = {}       # the second view: an arm's wrist camera where it stands
        for n in names:
            for arm in wrist_arms:
                w = self._wrist_estimate(geo, arm, n, phase, radius)
                if w is not None:
                    wrist[n] = w
                    break
        for n, (T, t_loc, t_render) in wrist.items():
            if np.linalg.norm(T[:2, 3] - T_from_pose(geo.object_pose[n])[:2, 3]) <= SURPRISE_M:
                out[n] = T
                self._log_error(phase, n, T, "wrist", t_loc, t_render)
        todo = [n for n in names if n not in out]
        for k in range(PICTURES):
            if not todo:
                break
            est, t_render, t_loc = self._picture(geo, todo, phase if k == 0 else f"{phase} (picture {k + 1})")
            for n in list(todo):
                e = est.get(n)
                why = self._implausible(geo, n, e, radius)
                if why:
                    self._reject(phase, n, e, why)
                    continue
                prior = T_from_pose(geo.object_pose[n])
                if n in wrist and np.linalg.norm(wrist[n][0][:3, 3] - e.pose[:3, 3]) > 2 * AGREE_M:
                    self._reject(phase, n, e, f"{1000 * np.linalg.norm(wrist[n][0][:3, 3] - e.pose[:3, 3]):.0f} mm "
                                              f"from the wrist camera's estimate")
                    continue
                if self._confirmed(e.pose, prior, [p.pose for p in seen[n]], near_counts=k == 0):
                    out[n] = e.pose
                    self._log_error(phase, n, e.pose, "pointcloud", t_loc, t_render, e.fitness)
                    todo.remove(n)
                    continue
                if seen[n]:
                    self._reject(phase, n, seen[n][-1], f"a second picture disagrees by "
                                 f"{1000 * np.linalg.norm(seen[n][-1].pose[:3, 3] - e.pose[:3, 3]):.0f} mm")
                seen[n].append(e)
        for n in list(todo):
            if n in wrist:
                T, t_loc, t_render = wrist[n]
                out[n] = T
                self._log_error(phase, n, T, "wrist", t_loc, t_render)
                todo.remove(n)
        for n in todo:
            self.events.append(f"{phase}: no estimate of {n} passed the checks; kept its prior")
        return out

    def _assembly(self, geo, target: str):
        """The target with the localizable bodies attached to it (a lid seated on a box) as one
        box for the depth registration: (its ObjectSpec, its centre in the target's frame), or
        None where nothing localizable is attached."""
        from setplan_geometry.se3 import T_from_pose
        kids = [c for c in geo.children(target) if c in self.specs and geo.attached[c][0] == target]
        if not kids:
            return None
        pts = []
        for name, T in [(target, np.eye(4))] + [(c, T_from_pose(geo.attached[c][1])) for c in kids]:
            half = np.asarray(self.specs[name].size, float) / 2
            corners = np.array([[x, y, z, 1.0] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * [*half, 1.0]
            pts.append((T @ corners.T).T[:, :3])
        pts = np.vstack(pts)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        spec = self.vision.ObjectSpec(target, tuple(float(v) for v in hi - lo), self.specs[target].color)
        return spec, (lo + hi) / 2

    def _localize_assembly(self, geo, target: str, phase: str, radius: float | None = None) -> dict[str, np.ndarray]:
        """The pose of a body with others seated on it (a box with its lid), registered against
        their joint box in up to PICTURES depth pictures. An estimate counts where it is
        plausible (found, within `radius` + PRIOR_MARGIN_M of its prior, upright at its resting
        height) and either near its prior (SURPRISE_M) or confirmed by a second picture; the
        registration is randomized, so one implausible answer is not the end of it. Without
        one the prior is kept (in the events)."""
        from setplan_geometry.se3 import T_from_pose, make_T
        joint = self._assembly(geo, target)
        if joint is None:
            return {}
        spec, centre = joint
        radius = max(self.noise, 0.01) if radius is None else radius
        offset = make_T(None, centre)
        prior = T_from_pose(geo.object_pose[target]) @ offset
        seen: list[np.ndarray] = []
        for k in range(PICTURES):
            est, t_render, t_loc = self._picture(geo, [target], phase if k == 0 else f"{phase} (picture {k + 1})",
                                                 specs={target: spec}, priors={target: prior})
            est = est.get(target)
            why = self._implausible(geo, target, est, radius, prior=prior, resting_size=spec.size)
            if why:
                self._reject(phase if k == 0 else f"{phase} (picture {k + 1})", target, est, why)
            elif self._confirmed(est.pose, prior, seen, near_counts=True):
                T = est.pose @ np.linalg.inv(offset)   # the registration picked the symmetry nearest the prior
                self._log_error(phase, target, T, "pointcloud (with what sits on it)", t_loc, t_render, est.fitness)
                return {target: T}
            else:
                seen.append(est.pose)
        self.events.append(f"{phase}: no estimate of {target} (with what sits on it) passed the checks; kept its prior")
        return {}

    def _resting_assemblies(self, geo) -> list[str]:
        """Bodies with others seated on them that rest on the table (not held, not attached):
        what `_free_objects` leaves out but the depth camera can still look at as one."""
        return [n for n in self.objects if n not in geo.attached and not geo.holder_of(n)
                and self._assembly(geo, n) is not None]

    def _wrist_estimate(self, geo, arm: str, name: str, phase: str, radius: float):
        """The wrist camera's estimate of `name` (silhouette corners + pycolmap absolute pose
        from the belief) if it passes the checks: (pose, registration time, render time)."""
        from setplan_geometry.se3 import T_from_pose
        vis = self.vision
        t0 = time.perf_counter()
        try:
            img = self.cell.render_wrist(arm)
            t_render = time.perf_counter() - t0
            t1 = time.perf_counter()
            est, info = vis.refine_with_wrist(img.rgb, img.K, img.T_world_cam, self.specs[name],
                                              vis.Estimate(T_from_pose(geo.object_pose[name]), 1.0, 0.0))
        except Exception as exc:  # noqa: BLE001 - a failed wrist picture found nothing
            self.events.append(f"{phase} (wrist, {arm}): the picture failed ({_sensor_error(exc)})")
            return None
        self.wrist_render_s.append(t_render)
        if info.pose is None or not info.reprojection_px < 2.0:
            return None
        why = self._implausible(geo, name, est, radius)
        if why:
            self._reject(f"{phase} (wrist)", name, est, why)
            return None
        return est.pose, time.perf_counter() - t1, t_render

    def _reject(self, phase: str, name: str, e, why: str) -> None:
        """An estimate refused: reported (with its true error, for evaluation) and counted as
        a detection of whatever fault is in play."""
        entry = {"phase": phase, "object": name, "reason": why}
        if e is not None:
            T_true = self.cell.ground_truth_pose(name)          # EVALUATION ONLY: the report
            et, _ = self.vision.symmetric_pose_error(e.pose, T_true, self.specs[name].size)
            entry["error_mm"] = round(1000 * et, 1)
        self.rejected.append(entry)
        self.events.append(f"{phase}: estimate of {name} rejected: {why}")
        self._noticed()

    def _noticed(self) -> None:
        """Something unexpected was sensed: after an injection, that is the fault detected."""
        if self.fault is not None and self.fault.step is not None:
            self.fault.detected = True

    def _log_error(self, phase, name, T_est, source, t_loc, t_render, fitness=None):
        T_true = self.cell.ground_truth_pose(name)          # EVALUATION ONLY: logged, never planned with
        et, er = self.vision.symmetric_pose_error(T_est, T_true, self.specs[name].size)
        self.localization.append({"phase": phase, "object": name, "source": source,
                                  "error_mm": round(1000 * et, 2), "error_deg": round(float(np.degrees(er)), 2),
                                  "time_s": round(t_loc, 3), "render_s": round(t_render, 3),
                                  # world poses (4x4) for `setplan view`: the estimate beside the truth
                                  "estimate": np.round(np.asarray(T_est, float), 5).tolist(),
                                  "truth": np.round(np.asarray(T_true, float), 5).tolist(),
                                  **({"fitness": round(float(fitness), 3)} if fitness is not None else {})})

    def _refine_wrist(self, arm: str, name: str, T_prior: np.ndarray) -> np.ndarray:
        Estimate, refine_with_wrist = self.vision.Estimate, self.vision.refine_with_wrist
        t0 = time.perf_counter()
        try:
            img = self.cell.render_wrist(arm)
            t_render = time.perf_counter() - t0
            t1 = time.perf_counter()
            est, info = refine_with_wrist(img.rgb, img.K, img.T_world_cam, self.specs[name],
                                          Estimate(T_prior, 1.0, 0.0))
        except Exception as exc:  # noqa: BLE001 - a failed wrist picture: the prior stands
            self.events.append(f"wrist refinement of {name}: the picture failed ({_sensor_error(exc)})")
            return T_prior
        self.wrist_render_s.append(t_render)
        t_loc = time.perf_counter() - t1
        if info.pose is None or not info.reprojection_px < 2.0:
            self.events.append(f"wrist refinement of {name}: {info.reason or 'reprojection error too large'}")
            return T_prior
        T = est.pose.copy()
        self._log_error("wrist", name, T, "wrist", t_loc, t_render)
        return T

    def _verify_with_wrist(self, arm: str, name: str, T_depth: np.ndarray) -> None:
        """Before the interaction, the wrist camera checks the depth estimate independently
        (pycolmap absolute pose from the object's corners in the wrist image). The depth
        estimate stays the one planned with (it is the more accurate one from the view
        pose); a disagreement beyond 2 cm is reported as a sign the object was disturbed."""
        Estimate, refine_with_wrist = self.vision.Estimate, self.vision.refine_with_wrist
        symmetric_pose_error = self.vision.symmetric_pose_error
        t0 = time.perf_counter()
        try:
            img = self.cell.render_wrist(arm)
            self.wrist_render_s.append(time.perf_counter() - t0)
            t1 = time.perf_counter()
            est, info = refine_with_wrist(img.rgb, img.K, img.T_world_cam, self.specs[name],
                                          Estimate(T_depth, 1.0, 0.0))
        except Exception as exc:  # noqa: BLE001 - a failed wrist picture checks nothing
            self.wrist_checks.append({"object": name, "arm": arm, "ok": False, "reason": _sensor_error(exc)})
            return
        entry = {"object": name, "arm": arm, "time_s": round(time.perf_counter() - t1, 3),
                 "ok": info.pose is not None, "reason": info.reason or ""}
        if info.pose is not None:
            gap_t, gap_r = symmetric_pose_error(est.pose, T_depth, self.specs[name].size)
            err_t, err_r = symmetric_pose_error(est.pose, self.cell.ground_truth_pose(name), self.specs[name].size)
            entry.update(gap_to_depth_mm=round(1000 * gap_t, 2), gap_to_depth_deg=round(float(np.degrees(gap_r)), 2),
                         error_mm=round(1000 * err_t, 2), error_deg=round(float(np.degrees(err_r)), 2))
            if gap_t > 0.02:
                self.events.append(f"wrist check of {name}: {1000 * gap_t:.0f} mm from the depth estimate")
        self.wrist_checks.append(entry)

    def observe(self, state: State) -> State:
        """The world as sensed before planning: every object localized in the depth picture."""
        geo = self._geo(state)
        est = self._localize_static(geo, list(self.objects), "observe")
        missing = [n for n in self.objects if n not in est]
        if missing:
            self.events.append(f"observe: kept the nominal pose of {missing}")
        progress().note(f"sensed the cell: {len(est)} of {len(self.objects)} bodies localized in the depth picture")
        return self._with_geo(state, self._poses_with(geo, est))

    # ------------------------------------------------------------------ execution
    def _run(self, traj: dict, done: list) -> None:
        q = np.asarray(traj["q"], float)
        if len(q) == 0:
            return
        start = self.cell.arms[traj["arm"]].q_cmd.copy()
        out = self.cell.execute(traj["arm"], q)
        done.append((traj["arm"], start, q))
        if not out.ok:
            self.events.append(f"{traj['phase']} ({traj['arm']}): joint error {out.joint_error:.4f} rad")

    def _back_off(self, done: list) -> None:
        """Undo the motions of a failed step, last first (the arms end where the step started)."""
        for arm, start, q in reversed(done):
            self.cell.execute(arm, np.vstack([q[::-1], start]))

    def _fail(self, state: State, done: list, reason: str, open_arm: str | None = None, back_off: bool = True,
              geo=None):
        """Stop the step: the arms back off along what ran (or, where backing off would run
        into what fell, stay and report their measured joints), what lies free is looked at
        again (the radius of a disturbed body), and the planner gets the observed state."""
        self._noticed()
        if open_arm is not None:
            self.cell.open_gripper(open_arm)
            self._grip.pop(open_arm, None)
        geo = self._geo(state) if geo is None else geo
        if back_off:
            self._back_off(done)
        cleared = self._clear_view({a for a, _, _ in done})
        geo = self._measured_joints(geo, cleared | (set() if back_off else {a for a, _, _ in done}))
        arms = [a for a in dict.fromkeys(a for a, _, _ in done) if a not in cleared]
        est = self._localize_static(geo, self._free_objects(geo), "recover", radius=PRIOR_MARGIN_M, wrist_arms=arms)
        for body in self._resting_assemblies(geo):
            est.update(self._localize_assembly(geo, body, "recover", radius=PRIOR_MARGIN_M))
        observed = self._with_geo(state, self._poses_with(geo, est))
        raise OperatorFailure(reason, observed=observed)

    def _clear_view(self, involved=()) -> set[str]:
        """Before the world is looked at again, the empty arms and the ones of the failed step
        (with what they hold) go to their ready pose: an arm at a view or approach pose hangs
        over what it worked on and hides it from the depth camera in part."""
        c, moved = self.cell, set()
        for a, arm in c.arms.items():
            if (c.held.get(a) is None or a in involved) and np.abs(arm.q_cmd - arm.q_ready).max() > 1e-3:
                c.execute(a, np.vstack([arm.q_cmd, arm.q_ready]))
                moved.add(a)
        return moved

    def _measured_joints(self, geo, arms):
        from dataclasses import replace
        q = dict(geo.arm_q)
        for a in arms:
            q[a] = tuple(float(v) for v in self.cell.arms[a].q_cmd)
        return replace(geo, arm_q=q)

    def execute(self, step, state: State, predicted) -> State:
        consumed = [step.binding[r.name].id for r in step.operator.inputs if r.consumed]
        after = state.replaced(list(consumed) + list(predicted.removed), predicted.instances())
        if step.operator.level != L2 or "world" not in state:
            return after
        t0 = time.perf_counter()
        c = self.cell
        sim0, frames0 = c.n_steps, c.n_frames
        name, b = step.operator.name, step.binding
        trajs = list(predicted.info.get("trajectories", []))
        geo_after = self._geo(after)
        done: list = []
        rec = {"step": step.label(), "skill": name}
        self._label = step.label()
        try:
            result = self._execute(name, b, state, geo_after, trajs, done)
        except OperatorFailure as exc:
            rec.update(ok=False, failure=exc.reason)
            self.events.append(f"{step.label()}: {exc.reason}")
            raise
        finally:
            rec.update(wall_s=round(time.perf_counter() - t0, 3), sim_s=round((c.n_steps - sim0) * c.timestep, 2),
                       physics_steps=c.n_steps - sim0, frames=c.n_frames - frames0)
            self.steps.append(rec)
            self._write_report()
            progress().step(self._shown(step), ok="failure" not in rec,
                            detail=f"{rec['sim_s']:.1f} s simulated" + (f"; {rec['failure']}" if "failure" in rec else ""))
        rec["ok"] = True
        changed = [i.id for i in predicted.instances() if i.id != "world"]
        for part in self._attached_now:
            self._attached_by[part] = (state, changed)
        observed = self._with_geo(after, result)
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

    def _execute(self, name, b, state, geo_after, trajs, done):
        """Run the step's trajectories, doing what their events say before, during, after."""
        geo0 = self._geo(state)
        estimate: dict[str, np.ndarray] = {}
        self._attached_now = []
        self._check_before(name, b, state, geo0, trajs)
        self._reached = name.endswith(".reach")
        for t in trajs:
            events = t.get("events", ())
            for e in events:
                if e["when"] == "before":
                    self._before(e, geo0, estimate)
            inserts = [e for e in events if e["kind"] == "insert"]
            if inserts:
                self._check_part_on_tool(name, state, done, inserts[0])
                r = self._insert(t, inserts[0], done)
                if not r.ok:
                    self._fail(state, done, f"{name} {inserts[0]['part']}: {r.reason} ({1000 * r.error:.1f} mm)")
            else:
                self._run(t, done)
            for e in events:
                if e["when"] == "after":
                    self._after(name, e, state, done)
        self._inject_after(name, trajs, geo0)
        self._check_holds(name, state, done, geo_after)
        self._check_attached(name, state, done)
        target = next((e["object"] for t in trajs for e in t.get("events", ()) if e["kind"] == "localize"), None)
        if target is None:
            return geo_after
        T = estimate.get(target)
        arm = next(e["arm"] for t in trajs for e in t.get("events", ()) if e["kind"] == "localize")
        simple = self._simple(geo0, target)
        if self.wrist == "verify" and arm and simple and T is not None:
            self._verify_with_wrist(arm, target, T)
        elif self.wrist and arm and target in self.objects and (self.wrist == "always" or (simple and T is None)):
            from setplan_geometry.se3 import T_from_pose
            T = self._refine_wrist(arm, target, T if T is not None else T_from_pose(geo0.object_pose[target]))
        out = self._poses_with(geo_after, {target: T}) if T is not None else geo_after
        self._inject_moved(name, target, geo0)
        return out

    # ------------------------------------------------------------------ sensing step outcomes
    def _touched(self, geo, name: str, b, trajs) -> list[str]:
        """The free bodies a step reaches for: where the geometric level splits a skill into its
        free-space motion (".reach") and its contact phases, the bodies of the reach's binding
        that the cell has re-checked (SimSetup.recheck); else the ones the step closes a gripper
        on. (Looked at before the arm is over them: a hand at its pre-grasp pose hides part of
        the body from the depth camera.)"""
        if name.endswith(".reach"):
            ids = [i.id for i in b.values()]
            return [n for n in dict.fromkeys(ids) if n in self.setup.recheck and self._on_table(geo, n)]
        if any(e["kind"] == "close" for t in trajs for e in t.get("events", ())) and self._reached:
            return []                     # looked at before its reach
        out = []
        for t in trajs:
            for e in t.get("events", ()):
                n = e.get("object") if e["kind"] == "close" else None
                if n and n in self.objects and self._on_table(geo, n) and n not in out:
                    out.append(n)
        return out

    def _check_before(self, name: str, b, state, geo0, trajs) -> None:
        """Look again at the free bodies the step will touch (before anything moves): one
        that is not where it was believed fails the step with its new estimate."""
        from setplan_geometry.se3 import T_from_pose
        if self.fault is not None:
            fixtures = [self.cell.part_on(e["part"]) for t in trajs for e in t.get("events", ())
                        if e["kind"] == "attach" and e["part"] in self.cell.part_specs]
            for fx in fixtures:
                if fx in self.fault.targets.fixtures and self.fault.due(MOVE_FIXTURE):
                    v = self.fault.clear_shift(self.cell, fx, FIXTURE_MOVE_M)
                    if v is not None:
                        self.cell.move_object(fx, v)
                        self.fault.injected(self._label, f"{fx} moved {1000 * np.linalg.norm(v):.0f} mm")
        touched = self._touched(geo0, name, b, trajs)
        if not touched:
            return
        arms = list(dict.fromkeys([t["arm"] for t in trajs if t.get("arm") in self.cell.arms] +
                                  [e["arm"] for t in trajs for e in t.get("events", ()) if e["kind"] == "close"]))
        n_logged = len(self.localization)
        est = self._localize_static(geo0, touched, f"check before {name}", radius=PRIOR_MARGIN_M, wrist_arms=arms)
        looks = self.localization[n_logged:]
        del self.localization[n_logged:]
        self.pre_checks += looks
        moved = {n: float(np.linalg.norm(T[:3, 3] - T_from_pose(geo0.object_pose[n])[:3, 3])) for n, T in est.items()}
        moved = {n: d for n, d in moved.items() if d > MOVED_M}
        unseen = [n for n in touched if n not in est]
        if unseen:                  # not confirmed where it should be: look again from a clear view
            self._fail(state, [], f"{name}: {', '.join(unseen)} not confirmed where it was localized")
        if moved:
            self._noticed()
            what = ", ".join(f"{n} {1000 * d:.0f} mm" for n, d in moved.items())
            self.localization += [r for r in looks if r["object"] in moved]     # the planner sees these
            observed = self._with_geo(state, self._poses_with(geo0, est))
            raise OperatorFailure(f"{name}: moved since it was localized ({what})", observed=observed)

    def _check_holds(self, name: str, state, done, geo_after) -> None:
        """After the step: every hand that should hold something still does (its opening at
        the grasp width). A hand that lost its object fails the step where it stands."""
        c = self.cell
        for arm, h in geo_after.held.items():
            if not h or arm not in self._grip:
                continue
            obj, width = self._grip[arm]
            opening = c.gripper_opening(arm)
            if abs(opening - width) > GRIP_TOL_M:
                self.events.append(f"{name}: the {arm} gripper opens {1000 * opening:.0f} mm, "
                                   f"{1000 * width:.0f} mm expected: {obj} is not in the hand")
                c.open_gripper(arm)
                self._grip.pop(arm, None)
                self._fail(state, done, f"{name}: {obj} slipped out of the {arm} gripper", back_off=False)

    def _check_attached(self, name: str, state, done) -> None:
        """After a step that put parts on a tool's tip: the tool's part sensor says whether
        they are still there. A lost part: the feeder presents a new one where it stood and the
        step failed (the state before it holds again)."""
        for part in self._attached_now:
            if self.cell.part_on_tool(part):
                continue
            self.events.append(f"{name}: the tool's part sensor: {part} is not on the tip")
            self.cell.refeed_part(part)
            self._fail(state, done, f"{name}: {part} is not on the tool after it was taken")

    def _check_part_on_tool(self, name: str, state, done, e: dict) -> None:
        """Before an insertion: the tool's part sensor (the bit's) says whether the part is on
        its tip. A lost part: the feeder presents a new one where it stood, and the planner
        gets the state from before that part was taken (it takes it again)."""
        from dataclasses import replace

        from setplan_geometry.se3 import pose_from_T
        c, part = self.cell, e["part"]
        if c.part_on_tool(part):
            return
        self.events.append(f"{name}: the tool's part sensor: {part} is not on the tip")
        self._noticed()
        before = self._attached_by.get(part)
        body = c.refeed_part(part)
        geo = self._geo(state)
        attached = {k: v for k, v in geo.attached.items() if k != part}
        poses = dict(geo.object_pose)
        T_slot = self.followers.get(body, {}).get(part)
        if T_slot is not None and body in poses:
            from setplan_geometry.se3 import T_from_pose
            poses[part] = pose_from_T(T_from_pose(poses[body]) @ T_slot)
        geo = replace(geo, attached=attached, object_pose=poses)
        if before is not None:
            prior, ids = before
            back = [prior.get(i) for i in ids if prior.get(i) is not None]
            state = state.replaced([i.id for i in back], back)
        self._fail(state, done, f"{name}: {part} lost from the tool before insertion", geo=geo)

    # ------------------------------------------------------------------ faults in the world
    def _inject_after(self, name: str, trajs, geo0) -> None:
        """drop-grasp: right after a pick, the object slips out of the hand that closed on it;
        lose-screw: right after a part was taken onto a tool, it falls off (before insertion)."""
        if self.fault is None:
            return
        if self.fault.kind == LOSE_SCREW:
            for part in self._attached_now:
                if self.fault.due(LOSE_SCREW):
                    where = self.cell.drop_part(part)
                    self.fault.injected(self._label, f"{part} fell off the tool onto the {where} after {name}")
            return
        if self.fault.kind != DROP_GRASP:
            return
        for t in trajs:
            for e in t.get("events", ()):
                if e["kind"] == "close" and e["object"] in self.fault.targets.graspable \
                        and self._on_table(geo0, e["object"]) and self.fault.due(DROP_GRASP):
                    self.cell.open_gripper(e["arm"])          # the fingers lose it; it falls
                    self.cell.step(round(0.5 / self.cell.timestep))
                    self.fault.injected(self._label, f"{e['object']} slipped out of the {e['arm']} gripper")
                    return

    def _inject_moved(self, name: str, target: str, geo0) -> None:
        """move-object: right after its localization, a free body is moved 2-9 cm."""
        if self.fault is None or target not in self.fault.targets.movable or not self._on_table(geo0, target) \
                or name.endswith(".reach"):          # after the localization, not the motion to its view
            return
        if self.fault.due(MOVE_OBJECT):
            v = self.fault.clear_shift(self.cell, target, *MOVE_RANGE_M)
            v = self.fault.clear_shift(self.cell, target, MOVE_RANGE_M[0]) if v is None else v
            if v is not None:
                self.cell.move_object(target, v)
                self.fault.injected(self._label, f"{target} moved {1000 * np.linalg.norm(v):.0f} mm")

    def _simple(self, geo, target: str) -> bool:
        """A loose body as the depth registration knows it (a box with its lid on is not)."""
        return target in self.objects and not geo.children(target) and target not in geo.attached

    def _before(self, e: dict, geo0, estimate: dict) -> None:
        if e["kind"] == "open":
            self.cell.open_gripper(e["arm"])
            self._grip.pop(e["arm"], None)
        elif e["kind"] == "localize":
            target = e["object"]
            if self._simple(geo0, target):
                estimate.update(self._localize_static(geo0, [target], f"localize {target}"))
            elif target in self._resting_assemblies(geo0):
                estimate.update(self._localize_assembly(geo0, target, f"localize {target}"))

    def _after(self, name: str, e: dict, state, done) -> None:
        c = self.cell
        kind = e["kind"]
        if kind == "close":
            got = c.close_gripper(e["arm"], self.specs[e["object"]].size[1] if e["object"] in self.specs
                                  else e["width"])
            if got != "holding":
                self._fail(state, done, f"{name} {e['object']}: grasp {got} (the object is not where it was "
                                        f"estimated)", open_arm=e["arm"])
            self._grip[e["arm"]] = (e["object"], c.gripper_opening(e["arm"]))
        elif kind == "open":
            c.open_gripper(e["arm"])
            self._grip.pop(e["arm"], None)
        elif kind == "attach":
            r = c.attach_part(e["part"], e["tool"], np.asarray(e["T_tool_tip"], float))
            if not r.ok:
                self._fail(state, done, f"{name} {e['part']}: {r.reason} ({1000 * r.error:.1f} mm)")
            self._attached_now.append(e["part"])
        elif kind == "seat":
            for _ in range(int(SEAT_WAIT_S / (5 * c.timestep))):
                c.check_seats()
                if c.seated(e["child"], e["parent"]):
                    break
                c.step(5)
            if not c.seated(e["child"], e["parent"]):
                d, ang, v = c.seat_offset(e["child"], e["parent"])      # EVALUATION ONLY: the event log
                self.events.append(f"{name} (evaluation): {e['child']} {1000 * np.linalg.norm(d):.1f} mm "
                                   f"{np.round(1000 * d, 1).tolist()}, {np.degrees(ang):.1f} deg off its seat, "
                                   f"relative speed {v:.3f} m/s")
                self._fail(state, done, f"{name}: the {e['child']} did not seat on the {e['parent']}")

    def _insert(self, traj, e: dict, done):
        """Drive the insert motion; the part goes in when its tip passes the target within
        tolerance (the simulator judges, on its own poses)."""
        from .parts import INSERT_TOL, PartOutcome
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
            self._run(traj, done)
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

    # ------------------------------------------------------------------ report
    def report(self) -> dict:
        c = self.cell
        n_frames = c.n_frames
        errs = [r for r in self.localization]
        check = self.check_goal()
        goal = self._goal_in_sim(check)
        return {
            "seed": self.seed, "noise_m": self.noise, "screws": self.n_screws,
            "cell_build_s": round(self.build_s, 3),
            "run_wall_s": round(time.perf_counter() - self._t_start, 2),
            "steps": self.steps,
            "execution_wall_s": round(sum(s["wall_s"] for s in self.steps), 2),
            "render": {
                "static_mean_s": round(float(np.mean(self._static_render_s)), 4) if self._static_render_s else None,
                "static_n": len(self._static_render_s),
                "wrist_mean_s": round(float(np.mean(self.wrist_render_s)), 4) if self.wrist_render_s else None,
                "wrist_n": len(self.wrist_render_s),
                "frames": n_frames,
            },
            "physics_s": round(c.physics_time, 2), "physics_steps": c.n_steps,
            "localization": errs,
            "localization_max_error_mm": max((r["error_mm"] for r in errs), default=None),
            "localization_max_error_deg": max((r["error_deg"] for r in errs), default=None),
            "wrist_checks": self.wrist_checks,
            "rejected_estimates": self.rejected,
            "pre_checks": self.pre_checks,
            "events": self.events,
            "goal_in_sim": goal,
            "goal_check": check,
            "faults": [] if self.fault is None else [self.fault.record(goal)],
            "max_step_retries": self.max_step_retries(),
            "summary": self.summary_lines(errs),
            "files": self.files(),
        }

    def max_step_retries(self) -> int:
        """The most times one step (the same skill on the same identities, whatever its
        geometric choice) ran again after failing, before it succeeded: what the planner's
        retry budget counts (setplan.planning.retries)."""
        from setplan.planning.retries import most_retries, without_params
        return most_retries((without_params(s["step"]), bool(s.get("ok"))) for s in self.steps)

    def goal_holds(self) -> bool:
        """The goal judged in the cell (the simulator's own check), for the planner's success."""
        return self._goal_in_sim(self.check_goal())

    def _goal_in_sim(self, check: dict) -> bool:
        """The cell's verdict ("holds" in its goal check), else: every seat made and every part
        inserted."""
        if "holds" in check:
            return bool(check["holds"])
        return all(check["seated"].values()) and len(self.cell.inserted) == len(self.cell.part_names)

    def summary_lines(self, errs: list[dict]) -> list[str]:
        """A readable table for people (`setplan demo` prints it): per object the largest
        error of the estimates the planner saw, against the simulator's truth."""
        worst: dict[str, tuple[float, float, int, float]] = {}
        for e in errs:
            mm, deg, n, t = worst.get(e["object"], (0.0, 0.0, 0, 0.0))
            worst[e["object"]] = (max(mm, e["error_mm"]), max(deg, e["error_deg"]), n + 1,
                                  t + (e.get("time_s") or 0.0))
        if not worst:
            return []
        lines = ["localization (estimates the planner saw vs. simulator truth):",
                 f"  {'object':<14}{'estimates':>10}{'max error [mm]':>16}{'max error [deg]':>17}{'mean time [s]':>15}"]
        lines += [f"  {name:<14}{n:>10}{mm:>16.2f}{deg:>17.2f}{t / n:>15.2f}"
                  for name, (mm, deg, n, t) in sorted(worst.items())]
        seen = [c for c in self.wrist_checks if c.get("ok")]
        if self.wrist_checks:
            gap = max((c["gap_to_depth_mm"] for c in seen), default=0.0)
            lines.append(f"  wrist-camera checks (pycolmap absolute pose): {len(seen)} of {len(self.wrist_checks)} "
                         f"found the object, largest gap to the depth estimate {gap:.1f} mm")
        return lines

    def check_goal(self) -> dict:
        """The goal checked in the cell, on the simulator's own state: every seat, what each
        part is on, and the cell's own check (`goal_in_sim` and `goal_holds()` read it)."""
        c = self.cell
        out = {"seated": {f"{k[0]}@{k[1]}": c.seated(*k) for k in c.seats},
               "parts_on": {p: c.part_on(p) for p in c.part_names}}
        if self.setup.goal is not None:
            out.update(self.setup.goal(c))
        return out

    def report_path(self) -> Path | None:
        """Where the report goes: next to the recording, same stem, REPORT_SUFFIX (None
        without `record`)."""
        return Path(self.record).with_suffix(REPORT_SUFFIX) if self.record else None

    def files(self) -> dict[str, str]:
        """The files this executor writes ({what: path}), for the command to print."""
        if not self.record:
            return {}
        return {"recording": str(self.record), "execution report": str(self.report_path())}

    def _write_report(self, rep: dict | None = None) -> None:
        if self.record:
            self.report_path().write_text(json.dumps(rep or self.report(), indent=1, default=str))

    def finish(self) -> dict:
        """Write the GIF and the report (once); returns the report."""
        rep = self.report()
        if self.record and not self._finished:
            self._finished = True
            self.cell.stop_recording()
            t0 = time.perf_counter()
            if self.cell.n_frames:
                self.cell.save_recording(self.record)
            rep["gif_s"] = round(time.perf_counter() - t0, 2)
            self._write_report(rep)
        return rep
