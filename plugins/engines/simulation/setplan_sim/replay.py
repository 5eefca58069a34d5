"""`setplan replay DIR`: exported trajectories played open loop in the simulated cell.

What a real controller would receive (`setplan export-trajectories`: manifest.json, ARM.json
per arm) is tested here: the cell the plan was made for is rebuilt from the manifest (product,
cell, params, seed, noise), and the manifest's `order` runs one entry after the other: an arm
follows a segment's timed points (positions and velocities as drive targets, cubic Hermite
interpolation between points, which reproduces the exported piecewise-quadratic profiles), a
gripper opens or closes, a tool takes a part, a part goes in during a motion, a seat is waited
for. Nothing is sensed and nothing re-planned: a grasp that misses is reported and the replay
goes on. At the end the goal is judged in the cell (`goal_in_sim`), as the executor judges it.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .goal import check_goal, goal_in_sim
from .parts import INSERT_TOL
from .setup import planned_world

FORMAT = "setplan-trajectories"
SETTLE_S = 0.2          # [s] the controller holds a segment's last point this long (as the executor)
SEAT_WAIT_S = 0.6       # [s] a joined part may take this long to come to rest in its seat
START_TOL = 1e-3        # [rad] a segment must start this close to where its arm is


class ReplayError(ValueError):
    """A trajectory folder that cannot be replayed (names the folder and what is wrong)."""


def read_folder(folder: str | Path) -> tuple[dict, dict[str, dict]]:
    """(manifest, {arm: ARM.json}) of an export, checked enough to replay."""
    folder = Path(folder)
    try:
        manifest = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ReplayError(f"{folder}: no readable manifest.json ({exc}); write one with "
                          f"`setplan export-trajectories PLAN.json --out {folder}`") from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise ReplayError(f"{folder}/manifest.json: not a trajectory export (format {FORMAT!r})")
    missing = [k for k in ("product", "seed", "noise") if manifest.get(k) is None]
    if missing:
        raise ReplayError(f"{folder}/manifest.json: no {', '.join(missing)}: the plan file did not record what "
                          f"composed its cell (extras.run); export a plan written by this setplan")
    arms = {}
    for name, spec in (manifest.get("arms") or {}).items():
        path = folder / ((spec.get("files") or {}).get("json") or f"{name}.json")
        try:
            arms[name] = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise ReplayError(f"{path}: cannot be read ({exc})") from None
    return manifest, arms


def build_cell(kernel, manifest: Mapping[str, Any]):
    """(cell, SimSetup) of the cell the plan was made for, where its planner sampled it."""
    params = dict(manifest.get("params") or {})
    domain = kernel.compose(manifest["product"], cell=manifest.get("cell"), optimize=False,
                            seed=int(manifest["seed"]), noise=float(manifest["noise"]), **params)
    world = domain.initial.get("world")
    if world is None or not hasattr(world["geo"].model, "simulation"):
        raise ReplayError(f"cell {manifest.get('cell')!r} has no simulated geometric world to replay in")
    setup = world["geo"].model.simulation()
    return setup.make(float(manifest["noise"]), int(manifest["seed"]), planned_world(world)), setup


def hermite(t: float, t0: float, t1: float, p0, p1, v0, v1) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Hermite position and velocity at t in [t0, t1]."""
    h = t1 - t0
    if h <= 0:
        return np.asarray(p1, float), np.asarray(v1, float)
    s = (t - t0) / h
    p0, p1, v0, v1 = (np.asarray(x, float) for x in (p0, p1, v0, v1))
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    q = h00 * p0 + h10 * h * v0 + h01 * p1 + h11 * h * v1
    dq = (d00 * p0 + d10 * h * v0 + d01 * p1 + d11 * h * v1) / h
    return q, dq


class Replay:
    """Plays an export's order in a cell; `log` and the figures go into the report."""

    def __init__(self, cell, setup, manifest: Mapping[str, Any], arms: Mapping[str, dict]) -> None:
        self.cell, self.setup, self.manifest, self.arms = cell, setup, manifest, arms
        self.log: list[str] = []
        self.misses: list[dict] = []
        self.tracking = 0.0
        self.final_error = 0.0
        for name, spec in manifest["arms"].items():
            if name not in cell.arms:
                raise ReplayError(f"manifest arm {name!r} is not in the cell (arms {sorted(cell.arms)})")
            have = list(cell.arms[name].spec.arm_joints)
            if list(spec["joint_names"]) != have:
                raise ReplayError(f"arm {name}: manifest joints {spec['joint_names']} are not the cell's {have}")
            start = np.asarray(spec.get("initial") or cell.arms[name].q_cmd, float)
            if np.abs(start - cell.arms[name].q_cmd).max() > START_TOL:
                cell.arms[name].reset(start)
                self.log.append(f"{name}: started at the export's initial posture, not the cell's home")

    def run(self) -> None:
        for k, entry in enumerate(self.manifest.get("order") or []):
            kind = entry.get("kind")
            if kind == "trajectory":
                self.segment(entry)
            elif kind == "gripper":
                self.gripper(entry)
            elif kind == "attach":
                r = self.cell.attach_part(entry["part"], entry["tool"], np.asarray(entry["T_tool_tip"], float))
                if not r.ok:
                    self.miss(entry, f"attach {entry['part']}: {r.reason} ({1000 * r.error:.1f} mm)")
            elif kind == "seat":
                self.seat(entry)
            else:
                self.log.append(f"order[{k}]: {kind!r} is no command the simulated cell runs; left out")

    def miss(self, entry: Mapping[str, Any], what: str) -> None:
        self.misses.append({"step": entry.get("step"), "label": entry.get("label"), "what": what})
        self.log.append(f"step {entry.get('step')} {entry.get('label')}: {what}")

    def segment(self, entry: Mapping[str, Any]) -> None:
        """Drive one arm through a segment's points; an insertion during it as the executor does."""
        c, name = self.cell, entry["arm"]
        seg = self.arms[name]["segments"][int(entry["segment"])]
        pts = seg["points"]
        arm = c.arms[name]
        t = np.array([p["time_from_start"] for p in pts], float)
        q = np.array([p["positions"] for p in pts], float)
        v = np.array([p["velocities"] for p in pts], float)
        if np.abs(q[0] - arm.q_cmd).max() > START_TOL:
            self.log.append(f"{name} segment {entry['segment']}: starts {np.abs(q[0] - arm.q_cmd).max():.4f} rad "
                            f"from where the arm is")
        inserts = [e for e in entry.get("during") or () if e.get("kind") == "insert"]
        hook = self._insert_hook(inserts[0]) if inserts else None
        if hook is not None:
            c._step_hooks.append(hook)
        try:
            n = max(1, int(np.ceil(t[-1] / c.timestep)))
            for k in range(1, n + 1):
                tk = min(k * c.timestep, t[-1])
                i = int(np.clip(np.searchsorted(t, tk, side="right") - 1, 0, len(t) - 2)) if len(t) > 1 else 0
                qd, dqd = (hermite(tk, t[i], t[i + 1], q[i], q[i + 1], v[i], v[i + 1]) if len(t) > 1
                           else (q[0], v[0]))
                arm.set_targets(qd, dqd)
                c.step()
                if k % 5 == 0:
                    self.tracking = max(self.tracking, float(np.abs(arm.q() - qd).max()))
            arm.q_cmd = q[-1].copy()
            arm.set_targets(arm.q_cmd, np.zeros(arm.dof))
            c.step(int(round(SETTLE_S / c.timestep)))
            c.check_seats()
        finally:
            if hook is not None:
                c._step_hooks.remove(hook)
        self.final_error = max(self.final_error, float(np.abs(arm.q() - q[-1]).max()))
        if inserts and inserts[0]["part"] not in c.inserted:
            self.miss(entry, f"{inserts[0]['part']} did not go into the {inserts[0]['into']}")

    def _insert_hook(self, e: Mapping[str, Any]):
        """The part goes in when its tip passes the target within tolerance (the simulator judges)."""
        c, part, into, T = self.cell, e["part"], e["into"], np.asarray(e["T_into_target"], float)
        needs = tuple(k for k in c.seats if k[1] == into)

        def hook():
            if part in c.inserted or not isinstance(c.part_parent[part][0], tuple):
                return
            if all(c.seated(*k) for k in needs) and c.target_error(part, into, T) <= INSERT_TOL:
                c.insert_part(part, into, T, needs_seated=needs)
        return hook

    def gripper(self, entry: Mapping[str, Any]) -> None:
        c, name = self.cell, entry["arm"]
        if entry["command"] == "open":
            c.open_gripper(name)
            return
        obj = entry.get("object")
        size = (self.setup.localizable.get(obj) or (None,))[0]
        width = float(size[1]) if size is not None else float(entry.get("width") or 0.0)
        got = c.close_gripper(name, width)
        if got != "holding":
            self.miss(entry, f"grasp of {obj}: {got}")

    def seat(self, entry: Mapping[str, Any]) -> None:
        c = self.cell
        for _ in range(int(SEAT_WAIT_S / (5 * c.timestep))):
            c.check_seats()
            if c.seated(entry["child"], entry["parent"]):
                return
            c.step(5)
        if not c.seated(entry["child"], entry["parent"]):
            self.miss(entry, f"the {entry['child']} did not seat on the {entry['parent']}")


def replay_folder(folder: str | Path, kernel) -> dict:
    """Rebuild the cell, play the folder's order open loop, judge the goal; the report."""
    wall0, cpu0 = time.perf_counter(), time.process_time()
    manifest, arms = read_folder(folder)
    cell, setup = build_cell(kernel, manifest)
    build_s = time.perf_counter() - wall0
    play = Replay(cell, setup, manifest, arms)
    steps0 = cell.n_steps
    play.run()
    check = check_goal(cell, setup.goal)
    goal = goal_in_sim(cell, check)
    return {"goal_in_sim": goal, "goal": check, "folder": str(folder), "plan": manifest.get("plan"),
            "product": manifest["product"], "cell": manifest.get("cell"), "params": manifest.get("params"),
            "seed": manifest["seed"], "noise": manifest["noise"],
            "segments": sum(len(a.get("segments") or ()) for a in arms.values()),
            "commands": len(manifest.get("order") or ()), "misses": play.misses, "events": play.log,
            "max_tracking_error_rad": round(play.tracking, 5), "max_final_error_rad": round(play.final_error, 5),
            "sim_s": round((cell.n_steps - steps0) * cell.timestep, 3), "build_s": round(build_s, 3),
            "wall_s": round(time.perf_counter() - wall0, 3), "cpu_s": round(time.process_time() - cpu0, 3)}


# ------------------------------------------------------------------ the command
def command(args: argparse.Namespace, kernel) -> int:
    """`setplan replay DIR [--json REPORT]`: 0 when the goal holds in the cell, 1 when not, 2 on bad input."""
    from setplan.files import FileProblem, write_atomic
    try:
        report = replay_folder(args.folder, kernel)
    except (ReplayError, LookupError, ValueError) as exc:
        print(f"setplan replay: error: {exc}", file=sys.stderr)
        return 2
    line = (f"replay of {args.folder}: {report['segments']} segments, {report['commands']} commands, "
            f"{report['sim_s']:.1f} s simulated; goal in the cell: {report['goal_in_sim']}")
    print(line)
    for m in report["misses"]:
        print(f"  step {m['step']} {m['label']}: {m['what']}")
    if args.json:
        try:
            write_atomic(args.json, json.dumps(report, indent=1, default=str) + "\n")
        except FileProblem as exc:
            print(f"setplan replay: error: {exc}", file=sys.stderr)
            return exc.exit_code
        print(args.json)
    return 0 if report["goal_in_sim"] else 1
