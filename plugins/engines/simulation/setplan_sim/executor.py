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
"""
from __future__ import annotations

import atexit
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from setplan import OperatorFailure, State

L2 = "L2"
SEAT_WAIT_S = 0.6        # [s] a joined part may take this long to come to rest in its seat


@dataclass
class SimSetup:
    """What a cell tells the executor. build(noise, seed) -> SimScene; localizable: the loose
    bodies the depth camera finds (name -> (size, colour)); followers: parts that stand in a
    body at fixed poses and follow its estimate (body -> {part: T_body_part}); goal(scene) ->
    dict, the cell's own check of the goal on the simulator's truth (evaluation only)."""

    build: Callable
    localizable: Mapping[str, tuple]
    followers: Mapping[str, Mapping[str, np.ndarray]] = field(default_factory=dict)
    goal: Callable | None = None
    perception: object = None

    def vision(self):
        """The perception functions (localize, refine_with_wrist, Estimate, ObjectSpec,
        symmetric_pose_error); default: the vision supplier's."""
        if self.perception is None:
            from types import SimpleNamespace

            from setplan_vision import localizer
            from setplan_vision import pointcloud_localization as pc
            self.perception = SimpleNamespace(localize=localizer.localize, refine_with_wrist=localizer.refine_with_wrist,
                                              Estimate=pc.Estimate, ObjectSpec=pc.ObjectSpec,
                                              symmetric_pose_error=pc.symmetric_pose_error)
        return self.perception


class SimExecutor:
    """Runs bottom-level (L2) steps in the simulated cell.

    Args:
        domain: the composed domain (its "world" instance gives the screw count).
        seed, noise: the cell's initial-placement noise (seeded) [m].
        record: GIF path. The report (`report()`) is written next to it as JSON (same stem,
            ".json") after every executed step; the GIF when the goal holds in the observed
            state, on `finish()`, or at process exit.
        cell: an existing SimCell to reuse (tests); it is reset with `seed`.
        wrist: what the wrist camera (pycolmap absolute pose) does at localize steps: "verify"
            (default: an independent check of the depth estimate before the interaction,
            reported in `wrist_checks`), "fallback" (estimate only when the depth camera did
            not find the target), "always" (replace the depth estimate), or False. Seen
            straight down from the L2 view pose the wrist estimate is worse than the depth one
            (3-8 mm against < 1 mm in the runs measured), so it checks rather than replaces.
        fps: GIF frames per simulated second.
    """

    def __init__(self, domain, seed: int = 0, noise: float = 0.05, record: str | None = None,
                 cell=None, wrist: str | bool = "verify", fps: float = 5.0) -> None:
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
        if cell is None:
            cell = self.setup.build(noise, seed)
        else:
            cell.reset(seed)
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
            cell.start_recording(fps)
            atexit.register(self.finish)
        self.vision = self.setup.vision()
        self.objects = tuple(self.setup.localizable)
        self.specs = {n: self.vision.ObjectSpec(n, size, color) for n, (size, color) in self.setup.localizable.items()}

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
    def _localize_static(self, geo, names, phase: str) -> dict[str, np.ndarray]:
        """Depth picture + open3d registration of `names`, the GeoState's poses as priors."""
        from setplan_geometry.se3 import T_from_pose
        if not names:
            return {}
        c = self.cell
        t0 = time.perf_counter()
        cloud = c.render_static()
        t_render = time.perf_counter() - t0
        self._static_render_s.append(t_render)
        priors = {n: T_from_pose(geo.object_pose[n]) for n in names}
        t1 = time.perf_counter()
        est = self.vision.localize(cloud.points, [self.specs[n] for n in names], priors, c.workspace_bounds,
                       cloud.camera_position)
        t_loc = time.perf_counter() - t1
        out = {}
        for n in names:
            e = est.get(n)
            if e is None or e.fitness < 0.5:
                self.events.append(f"{phase}: {n} not found in the depth picture")
                continue
            out[n] = e.pose
            self._log_error(phase, n, e.pose, "pointcloud", t_loc / len(names), t_render, e.fitness)
        return out

    def _log_error(self, phase, name, T_est, source, t_loc, t_render, fitness=None):
        T_true = self.cell.ground_truth_pose(name)          # EVALUATION ONLY: logged, never planned with
        et, er = self.vision.symmetric_pose_error(T_est, T_true, self.specs[name].size)
        self.localization.append({"phase": phase, "object": name, "source": source,
                                  "error_mm": round(1000 * et, 2), "error_deg": round(float(np.degrees(er)), 2),
                                  "time_s": round(t_loc, 3), "render_s": round(t_render, 3),
                                  **({"fitness": round(float(fitness), 3)} if fitness is not None else {})})

    def _refine_wrist(self, arm: str, name: str, T_prior: np.ndarray) -> np.ndarray:
        Estimate, refine_with_wrist = self.vision.Estimate, self.vision.refine_with_wrist
        t0 = time.perf_counter()
        img = self.cell.render_wrist(arm)
        t_render = time.perf_counter() - t0
        self.wrist_render_s.append(t_render)
        t1 = time.perf_counter()
        est, info = refine_with_wrist(img.rgb, img.K, img.T_world_cam, self.specs[name], Estimate(T_prior, 1.0, 0.0))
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
        img = self.cell.render_wrist(arm)
        self.wrist_render_s.append(time.perf_counter() - t0)
        t1 = time.perf_counter()
        est, info = refine_with_wrist(img.rgb, img.K, img.T_world_cam, self.specs[name], Estimate(T_depth, 1.0, 0.0))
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

    def _fail(self, state: State, done: list, reason: str, open_arm: str | None = None):
        if open_arm is not None:
            self.cell.open_gripper(open_arm)
        self._back_off(done)
        geo = self._geo(state)
        est = self._localize_static(geo, self._free_objects(geo), "recover")
        observed = self._with_geo(state, self._poses_with(geo, est))
        raise OperatorFailure(reason, observed=observed)

    def execute(self, step, state: State, predicted) -> State:
        consumed = [step.binding[r.name].id for r in step.operator.inputs if r.consumed]
        after = state.replaced(list(consumed) + list(predicted.removed), predicted.instances())
        if step.operator.level != L2 or "world" not in state:
            return after
        t0 = time.perf_counter()
        c = self.cell
        sim0, frames0 = c.n_steps, len(c.frames)
        name, b = step.operator.name, step.binding
        trajs = list(predicted.info.get("trajectories", []))
        geo_after = self._geo(after)
        done: list = []
        rec = {"step": step.label(), "skill": name}
        try:
            result = self._execute(name, b, state, geo_after, trajs, done)
        except OperatorFailure as exc:
            rec.update(ok=False, failure=exc.reason)
            self.events.append(f"{step.label()}: {exc.reason}")
            raise
        finally:
            rec.update(wall_s=round(time.perf_counter() - t0, 3), sim_s=round((c.n_steps - sim0) * c.timestep, 2),
                       physics_steps=c.n_steps - sim0, frames=len(c.frames) - frames0)
            self.steps.append(rec)
            self._write_report()
        rec["ok"] = True
        observed = self._with_geo(after, result)
        if self.domain.goal_holds(observed):
            self.finish()
        return observed

    def _execute(self, name, b, state, geo_after, trajs, done):
        """Run the step's trajectories, doing what their events say before, during, after."""
        geo0 = self._geo(state)
        estimate: dict[str, np.ndarray] = {}
        for t in trajs:
            events = t.get("events", ())
            for e in events:
                if e["when"] == "before":
                    self._before(e, geo0, estimate)
            inserts = [e for e in events if e["kind"] == "insert"]
            if inserts:
                r = self._insert(t, inserts[0], done)
                if not r.ok:
                    self._fail(state, done, f"{name} {inserts[0]['part']}: {r.reason} ({1000 * r.error:.1f} mm)")
            else:
                self._run(t, done)
            for e in events:
                if e["when"] == "after":
                    self._after(name, e, state, done)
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
        return self._poses_with(geo_after, {target: T}) if T is not None else geo_after

    def _simple(self, geo, target: str) -> bool:
        """A loose body as the depth registration knows it (a box with its lid on is not)."""
        return target in self.objects and not geo.children(target) and target not in geo.attached

    def _before(self, e: dict, geo0, estimate: dict) -> None:
        if e["kind"] == "open":
            self.cell.open_gripper(e["arm"])
        elif e["kind"] == "localize":
            target = e["object"]
            if self._simple(geo0, target):
                estimate.update(self._localize_static(geo0, [target], f"localize {target}"))

    def _after(self, name: str, e: dict, state, done) -> None:
        c = self.cell
        kind = e["kind"]
        if kind == "close":
            got = c.close_gripper(e["arm"], self.specs[e["object"]].size[1] if e["object"] in self.specs
                                  else e["width"])
            if got != "holding":
                self._fail(state, done, f"{name} {e['object']}: grasp {got} (the object is not where it was "
                                        f"estimated)", open_arm=e["arm"])
        elif kind == "open":
            c.open_gripper(e["arm"])
        elif kind == "attach":
            r = c.attach_part(e["part"], e["tool"], np.asarray(e["T_tool_tip"], float))
            if not r.ok:
                self._fail(state, done, f"{name} {e['part']}: {r.reason} ({1000 * r.error:.1f} mm)")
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
        n_frames = len(c.frames)
        errs = [r for r in self.localization]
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
            "events": self.events,
            "goal_in_sim": self.check_goal(),
            "summary": self.summary_lines(errs),
        }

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
        """EVALUATION ONLY: the goal checked on the simulator's ground truth: every seat, what
        each part is on, and the cell's own check."""
        c = self.cell
        out = {"seated": {f"{k[0]}@{k[1]}": c.seated(*k) for k in c.seats},
               "parts_on": {p: c.part_on(p) for p in c.part_names}}
        if self.setup.goal is not None:
            out.update(self.setup.goal(c))
        return out

    def report_path(self) -> Path | None:
        """Where the report goes: next to the GIF, same stem, ".json" (None without `record`)."""
        return Path(self.record).with_suffix(".json") if self.record else None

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
            if self.cell.frames:
                self.cell.save_gif(self.record)
            rep["gif_s"] = round(time.perf_counter() - t0, 2)
            self._write_report(rep)
        return rep
