"""Perception in the simulated cell: depth pictures, registration, wrist-camera looks, and the
checks an estimate has to pass before the planner may see it.

The sensor functions come from the registered "perception" service (`SimSetup.vision`); the
engine imports no supplier. Every depth estimate is checked against its prior, the body's
model (resting upright on the table) and, when it surprises, a second picture. Ground truth
is read here only to log each estimate's error for the report (EVALUATION ONLY).
"""
from __future__ import annotations

import re
import time
from collections.abc import Mapping
from dataclasses import replace

import numpy as np
from setplan_geometry.se3 import T_from_pose, make_T, rot_z

from .belief import Belief
from .faults import CellFaults
from .report import RunLog

MIN_FITNESS = 0.5        # registration inlier fraction below which an object counts as not found
PRIOR_MARGIN_M = 0.10    # an estimate farther than the prior's radius plus this is implausible
SURPRISE_M = 0.02        # farther than this from the prior: confirmed by a second picture
AGREE_M = 0.015          # two pictures agree within this
REST_TOL_M = 0.015       # a body on the table: its centre this close to its resting height
TILT_TOL_DEG = 10.0
TURNED_PRIORS_DEG = (30.0, 30.0, -30.0, -30.0)   # where no picture placed a body: its heading guessed
PICTURES = 3             # at most this many depth pictures for one estimate


def sensor_error(exc: Exception) -> str:
    """A sensor library's exception in one plain line (open3d's carry ANSI colours and C++
    signatures)."""
    text = re.sub(r"\x1b\[[0-9;]*m", "", str(exc)).strip()
    text = text.split(": ")[-1] if "[Open3D" in text else text
    return f"{type(exc).__name__}: {' '.join(text.split())[:200]}"


def confirmed(pose: np.ndarray, prior: np.ndarray, seen: list[np.ndarray], near_counts: bool) -> bool:
    """A plausible estimate is taken where it lies near its prior (SURPRISE_M; only where
    `near_counts`) or another picture agrees with it (AGREE_M)."""
    return ((near_counts and np.linalg.norm(pose[:2, 3] - prior[:2, 3]) <= SURPRISE_M)
            or any(np.linalg.norm(p[:3, 3] - pose[:3, 3]) <= AGREE_M for p in seen))


def with_shapes(specs: dict, cell) -> dict:
    """The localizer's ObjectSpecs with each body's shape as the scene built it (a localizer's
    spec without a `shape` field is left as it is: it registers boxes)."""
    out = {}
    for n, spec in specs.items():
        shape = getattr(getattr(cell, "specs", {}).get(n), "shape", None)
        out[n] = replace(spec, shape=shape) if shape is not None and hasattr(spec, "shape") else spec
    return out


def form_of(spec):
    """What a localizer's symmetric_pose_error takes of a spec: its shape, else its size."""
    return getattr(spec, "shape", None) or spec.size


class Perception:
    """Localizes the cell's loose bodies for the planner. `vision`: the sensor functions
    (localize, refine_with_wrist, Estimate, ObjectSpec, symmetric_pose_error); `specs`: each
    localizable body's ObjectSpec; `noise`: the placement noise, the default prior radius [m].
    What it sees and refuses goes to `log`; a refused estimate counts as a sensed fault."""

    def __init__(self, cell, vision, specs: dict, belief: Belief, noise: float, faults: CellFaults,
                 log: RunLog) -> None:
        self.cell, self.vision, self.specs, self.belief = cell, vision, with_shapes(specs, cell), belief
        self.noise, self.faults, self.log = noise, faults, log

    # ------------------------------------------------------------------ depth pictures
    def picture(self, geo, names, phase: str, specs: Mapping | None = None,
                priors: Mapping | None = None) -> tuple[dict, float, float]:
        """One depth picture + open3d registration of `names`, by default as their own bodies
        with the GeoState's poses as priors (`specs`, `priors` override them per name: a body
        with others seated on it is registered as their joint box): ({name: Estimate}, render
        time, registration time per object)."""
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
            self.log.events.append(f"{phase}: the depth picture failed ({sensor_error(exc)}): nothing found in it")
            est = {}
        t_render = t1 - t0
        self.log.static_render_s.append(t_render)
        t_loc = (time.perf_counter() - t1) / max(1, len(names))
        self.faults.bad_localization(phase, names, est)
        return est, t_render, t_loc

    def implausible(self, geo, name: str, e, radius: float, prior: np.ndarray | None = None,
                    resting_size=None) -> str:
        """Why an estimate cannot be right ('' if it may): not found well enough, too far from
        its prior (default: the belief about `name`), or not resting upright on the table the
        way the body can (checked for a body on the table, or at `resting_size` where given:
        a body with others seated on it, registered as their joint box)."""
        if e is None:
            return "not found in the depth picture"
        if e.fitness < MIN_FITNESS:
            return f"registration fitness {e.fitness:.2f} < {MIN_FITNESS}"
        prior = T_from_pose(geo.object_pose[name]) if prior is None else prior
        d = float(np.linalg.norm(e.pose[:2, 3] - prior[:2, 3]))
        if d > radius + PRIOR_MARGIN_M:
            return f"{1000 * d:.0f} mm from its prior (at most {1000 * (radius + PRIOR_MARGIN_M):.0f} mm)"
        if resting_size is None and self.belief.on_table(geo, name):
            resting_size = self.specs[name].size
        if resting_size is not None:
            table = self.cell.specs[self.cell.world.table]
            rest = float(table.pose[2, 3] + table.size[2] / 2 + resting_size[2] / 2)
            if abs(float(e.pose[2, 3]) - rest) > REST_TOL_M:
                return f"not resting upright on the table: centre {1000 * (e.pose[2, 3] - rest):.0f} mm off its resting height"
            if abs(float(e.pose[2, 2])) < np.cos(np.radians(TILT_TOL_DEG)):
                return "not resting upright on the table: tilted"
        return ""

    def localize_static(self, geo, names, phase: str, radius: float | None = None,
                        wrist_arms=()) -> dict[str, np.ndarray]:
        """Estimates of `names` that pass the checks: plausible against the prior and the
        model; one that surprises (farther than SURPRISE_M from its prior, or a picture that
        disagrees) is accepted only when a second picture agrees with it. Where the depth
        camera gives none (an arm over the body hides part of it), the wrist camera of an arm
        in `wrist_arms` (it stands where it looked from) may, under the same checks. A body
        without an accepted estimate keeps its prior (reported in the events)."""
        names = [n for n in names if n in self.specs]
        if not names:
            return {}
        radius = max(self.noise, 0.01) if radius is None else radius
        out: dict[str, np.ndarray] = {}
        seen: dict[str, list] = {n: [] for n in names}
        wrist: dict[str, tuple] = {}       # the second view: an arm's wrist camera where it stands
        for n in names:
            for arm in wrist_arms:
                w = self.wrist_estimate(geo, arm, n, phase, radius)
                if w is not None:
                    wrist[n] = w
                    break
        for n, (T, t_loc, t_render) in wrist.items():
            if np.linalg.norm(T[:2, 3] - T_from_pose(geo.object_pose[n])[:2, 3]) <= SURPRISE_M:
                out[n] = T
                self.log_error(phase, n, T, "wrist", t_loc, t_render)
        todo = [n for n in names if n not in out]
        placed: set[str] = set()           # registered somewhere (not only refused as not found)
        for k in range(PICTURES):
            if not todo:
                break
            est, t_render, t_loc = self.picture(geo, todo, phase if k == 0 else f"{phase} (picture {k + 1})")
            for n in list(todo):
                e = est.get(n)
                if e is not None:
                    placed.add(n)
                why = self.implausible(geo, n, e, radius)
                if why:
                    self.reject(phase, n, e, why)
                    continue
                prior = T_from_pose(geo.object_pose[n])
                if n in wrist and np.linalg.norm(wrist[n][0][:3, 3] - e.pose[:3, 3]) > 2 * AGREE_M:
                    self.reject(phase, n, e, f"{1000 * np.linalg.norm(wrist[n][0][:3, 3] - e.pose[:3, 3]):.0f} mm "
                                             f"from the wrist camera's estimate")
                    continue
                if confirmed(e.pose, prior, [p.pose for p in seen[n]], near_counts=k == 0):
                    out[n] = e.pose
                    self.log_error(phase, n, e.pose, "pointcloud", t_loc, t_render, e.fitness)
                    todo.remove(n)
                    continue
                if seen[n]:
                    self.reject(phase, n, seen[n][-1], f"a second picture disagrees by "
                                f"{1000 * np.linalg.norm(seen[n][-1].pose[:3, 3] - e.pose[:3, 3]):.0f} mm")
                seen[n].append(e)
        self.turned_priors(geo, [n for n in todo if n not in wrist and n in placed], phase, radius, seen, out)
        todo = [n for n in todo if n not in out]
        for n in list(todo):
            if n in wrist:
                T, t_loc, t_render = wrist[n]
                out[n] = T
                self.log_error(phase, n, T, "wrist", t_loc, t_render)
                todo.remove(n)
        for n in todo:
            self.log.events.append(f"{phase}: no estimate of {n} passed the checks; kept its prior")
        return out

    def turned_priors(self, geo, names, phase: str, radius: float, seen: dict, out: dict) -> None:
        """Bodies the pictures registered only implausibly (lying down, tilted, off their resting
        height; not a body found nowhere): registered again from their believed pose turned about the
        vertical (TURNED_PRIORS_DEG): a body turned on the table sends the registration from the
        believed heading into a wrong minimum (lying down, tilted). An estimate counts only
        where another picture agrees with it (the turn is a guess); accepted ones go to `out`."""
        todo = list(names)
        for turn in TURNED_PRIORS_DEG:
            if not todo:
                return
            priors = {n: T_from_pose(geo.object_pose[n]) @ make_T(rot_z(np.radians(turn)), (0.0, 0.0, 0.0))
                      for n in todo}
            where = f"{phase} (prior turned {turn:+.0f} deg)"
            est, t_render, t_loc = self.picture(geo, todo, where, priors=priors)
            for n in list(todo):
                e = est.get(n)
                why = self.implausible(geo, n, e, radius)
                if why:
                    self.reject(where, n, e, why)
                    continue
                if confirmed(e.pose, priors[n], [p.pose for p in seen[n]], near_counts=False):
                    out[n] = e.pose
                    self.log_error(where, n, e.pose, "pointcloud", t_loc, t_render, e.fitness)
                    todo.remove(n)
                    continue
                seen[n].append(e)

    # ------------------------------------------------------------------ bodies with others seated on them
    def assembly(self, geo, target: str):
        """The target with the localizable bodies attached to it (a cover seated on it) as one
        box for the depth registration: (its ObjectSpec, its centre in the target's frame), or
        None where nothing localizable is attached."""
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

    def localize_assembly(self, geo, target: str, phase: str, radius: float | None = None) -> dict[str, np.ndarray]:
        """The pose of a body with others seated on it (a housing with its cover), registered against
        their joint box in up to PICTURES depth pictures. An estimate counts where it is
        plausible (found, within `radius` + PRIOR_MARGIN_M of its prior, upright at its resting
        height) and either near its prior (SURPRISE_M) or confirmed by a second picture; the
        registration is randomized, so one implausible answer is not the end of it. Without
        one the prior is kept (in the events)."""
        joint = self.assembly(geo, target)
        if joint is None:
            return {}
        spec, centre = joint
        radius = max(self.noise, 0.01) if radius is None else radius
        offset = make_T(None, centre)
        prior = T_from_pose(geo.object_pose[target]) @ offset
        seen: list[np.ndarray] = []
        for k in range(PICTURES):
            est, t_render, t_loc = self.picture(geo, [target], phase if k == 0 else f"{phase} (picture {k + 1})",
                                                specs={target: spec}, priors={target: prior})
            est = est.get(target)
            why = self.implausible(geo, target, est, radius, prior=prior, resting_size=spec.size)
            if why:
                self.reject(phase if k == 0 else f"{phase} (picture {k + 1})", target, est, why)
            elif confirmed(est.pose, prior, seen, near_counts=True):
                T = est.pose @ np.linalg.inv(offset)   # the registration picked the symmetry nearest the prior
                self.log_error(phase, target, T, "pointcloud (with what sits on it)", t_loc, t_render, est.fitness)
                return {target: T}
            else:
                seen.append(est.pose)
        self.log.events.append(f"{phase}: no estimate of {target} (with what sits on it) passed the checks; "
                               f"kept its prior")
        return {}

    def resting_assemblies(self, geo) -> list[str]:
        """Bodies with others seated on them that rest on the table (not held, not attached):
        what `Belief.free_objects` leaves out but the depth camera can still look at as one."""
        return [n for n in self.belief.objects if n not in geo.attached and not geo.holder_of(n)
                and self.assembly(geo, n) is not None]

    # ------------------------------------------------------------------ what is logged
    def reject(self, phase: str, name: str, e, why: str) -> None:
        """An estimate refused: reported (with its true error, for evaluation) and counted as
        a detection of whatever fault is in play."""
        entry = {"phase": phase, "object": name, "reason": why}
        if e is not None:
            T_true = self.cell.ground_truth_pose(name)          # EVALUATION ONLY: the report
            et, _ = self.vision.symmetric_pose_error(e.pose, T_true, form_of(self.specs[name]))
            entry["error_mm"] = round(1000 * et, 1)
        self.log.rejected.append(entry)
        self.log.events.append(f"{phase}: estimate of {name} rejected: {why}")
        self.faults.noticed()

    def log_error(self, phase: str, name: str, T_est: np.ndarray, source: str, t_loc: float, t_render: float,
                  fitness: float | None = None) -> None:
        """An accepted estimate, with its error against the simulator's truth (EVALUATION ONLY:
        logged, never planned with)."""
        T_true = self.cell.ground_truth_pose(name)
        et, er = self.vision.symmetric_pose_error(T_est, T_true, form_of(self.specs[name]))
        self.log.localization.append({"phase": phase, "object": name, "source": source,
                                      "error_mm": round(1000 * et, 2), "error_deg": round(float(np.degrees(er)), 2),
                                      "time_s": round(t_loc, 3), "render_s": round(t_render, 3),
                                      # world poses (4x4) for `setplan view`: the estimate beside the truth
                                      "estimate": np.round(np.asarray(T_est, float), 5).tolist(),
                                      "truth": np.round(np.asarray(T_true, float), 5).tolist(),
                                      **({"fitness": round(float(fitness), 3)} if fitness is not None else {})})

    # ------------------------------------------------------------------ the wrist camera
    def wrist_estimate(self, geo, arm: str, name: str, phase: str, radius: float):
        """The wrist camera's estimate of `name` (silhouette corners + pycolmap absolute pose
        from the belief) if it passes the checks: (pose, registration time, render time)."""
        vis = self.vision
        t0 = time.perf_counter()
        try:
            img = self.cell.render_wrist(arm)
            t_render = time.perf_counter() - t0
            t1 = time.perf_counter()
            est, info = vis.refine_with_wrist(img.rgb, img.K, img.T_world_cam, self.specs[name],
                                              vis.Estimate(T_from_pose(geo.object_pose[name]), 1.0, 0.0))
        except Exception as exc:  # noqa: BLE001 - a failed wrist picture found nothing
            self.log.events.append(f"{phase} (wrist, {arm}): the picture failed ({sensor_error(exc)})")
            return None
        self.log.wrist_render_s.append(t_render)
        if info.pose is None or not info.reprojection_px < 2.0:
            return None
        why = self.implausible(geo, name, est, radius)
        if why:
            self.reject(f"{phase} (wrist)", name, est, why)
            return None
        return est.pose, time.perf_counter() - t1, t_render

    def wrist_look(self, mode: str | bool, arm, target: str, T: np.ndarray | None, geo0) -> np.ndarray | None:
        """After a localize step, what the wrist camera does (`mode`, SimExecutor's `wrist`):
        "verify" checks the depth estimate `T`; "fallback" estimates where the depth camera
        found nothing; "always" replaces it. Returns the estimate the planner gets (None: none)."""
        simple = self.belief.simple(geo0, target)
        if mode == "verify" and arm and simple and T is not None:
            self.verify_with_wrist(arm, target, T)
        elif mode and arm and target in self.belief.objects and (mode == "always" or (simple and T is None)):
            T = self.refine_wrist(arm, target, T if T is not None else T_from_pose(geo0.object_pose[target]))
        return T

    def refine_wrist(self, arm: str, name: str, T_prior: np.ndarray) -> np.ndarray:
        """The wrist camera's estimate of `name` from `T_prior`; the prior where it finds none."""
        Estimate, refine_with_wrist = self.vision.Estimate, self.vision.refine_with_wrist
        t0 = time.perf_counter()
        try:
            img = self.cell.render_wrist(arm)
            t_render = time.perf_counter() - t0
            t1 = time.perf_counter()
            est, info = refine_with_wrist(img.rgb, img.K, img.T_world_cam, self.specs[name],
                                          Estimate(T_prior, 1.0, 0.0))
        except Exception as exc:  # noqa: BLE001 - a failed wrist picture: the prior stands
            self.log.events.append(f"wrist refinement of {name}: the picture failed ({sensor_error(exc)})")
            return T_prior
        self.log.wrist_render_s.append(t_render)
        t_loc = time.perf_counter() - t1
        if info.pose is None or not info.reprojection_px < 2.0:
            self.log.events.append(f"wrist refinement of {name}: {info.reason or 'reprojection error too large'}")
            return T_prior
        T = est.pose.copy()
        self.log_error("wrist", name, T, "wrist", t_loc, t_render)
        return T

    def verify_with_wrist(self, arm: str, name: str, T_depth: np.ndarray) -> None:
        """Before the interaction, the wrist camera checks the depth estimate independently
        (pycolmap absolute pose from the object's corners in the wrist image). The depth
        estimate stays the one planned with (it is the more accurate one from the view
        pose); a disagreement beyond 2 cm is reported as a sign the object was disturbed."""
        Estimate, refine_with_wrist = self.vision.Estimate, self.vision.refine_with_wrist
        symmetric_pose_error = self.vision.symmetric_pose_error
        t0 = time.perf_counter()
        try:
            img = self.cell.render_wrist(arm)
            self.log.wrist_render_s.append(time.perf_counter() - t0)
            t1 = time.perf_counter()
            est, info = refine_with_wrist(img.rgb, img.K, img.T_world_cam, self.specs[name],
                                          Estimate(T_depth, 1.0, 0.0))
        except Exception as exc:  # noqa: BLE001 - a failed wrist picture checks nothing
            self.log.wrist_checks.append({"object": name, "arm": arm, "ok": False, "reason": sensor_error(exc)})
            return
        entry = {"object": name, "arm": arm, "time_s": round(time.perf_counter() - t1, 3),
                 "ok": info.pose is not None, "reason": info.reason or ""}
        if info.pose is not None:
            form = form_of(self.specs[name])
            gap_t, gap_r = symmetric_pose_error(est.pose, T_depth, form)
            err_t, err_r = symmetric_pose_error(est.pose, self.cell.ground_truth_pose(name), form)
            entry.update(gap_to_depth_mm=round(1000 * gap_t, 2), gap_to_depth_deg=round(float(np.degrees(gap_r)), 2),
                         error_mm=round(1000 * err_t, 2), error_deg=round(float(np.degrees(err_r)), 2))
            if gap_t > 0.02:
                self.log.events.append(f"wrist check of {name}: {1000 * gap_t:.0f} mm from the depth estimate")
        self.log.wrist_checks.append(entry)
