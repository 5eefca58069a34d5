"""A plan's geometric motions as the trajectories a robot controller runs.

Per arm, every L2 motion of the flat plan becomes one timed segment (timing.py: rest at each
planned waypoint, trapezoidal profiles within the limits of limits.py); gripper commands and
the other events of the plan's trajectories (a tool attaching a part, a part inserted during
a motion, a seat to wait for) come between them. The manifest orders segments and commands
across the arms, records each arm's joint names, limits and URDF, and what rebuilds the cell
the plan was made for (product, cell, params, seed, noise), for `setplan replay`.

Files (docs/execution.md, "Trajectories for a real cell"): `manifest.json`, per arm `ARM.json`
(`{"arm", "joint_names", "segments": [{"segment", "step", "label", "phase", "points":
[{"time_from_start", "positions", "velocities", "accelerations"}]}]}`) and `ARM.yaml` (one
ROS 2 trajectory_msgs/JointTrajectory per segment).
"""
from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from setplan.files import write_atomic
from setplan.model_refs import ModelFileError, resolve_model_path

from .defaults import DT, SPEED
from .limits import Limits, arm_limits, declared_accelerations
from .ros import DECIMALS, trajectories_yaml
from .timing import time_path

FORMAT = "setplan-trajectories"
VERSION = 1
POSITION_TOL = 1e-6  # [rad] a planned waypoint this far outside a joint limit is clipped onto it
START_TOL = 1e-4   # [rad] a motion that starts farther than this from the arm begins where the arm is
PERCEPTION = ("localize",)   # events that sense rather than act: open loop has no use for them


class ExportError(ValueError):
    """A plan that cannot be exported (names the plan and what is missing or wrong)."""


def _label(step: Mapping[str, Any]) -> str:
    args = ", ".join(f"{r}={v}" for r, v in (step.get("bindings") or {}).items() if r != "world")
    return f"{step.get('operator')}({args})"


def _round(values) -> list[float]:
    return [round(float(v), DECIMALS) for v in values]


class ArmTrack:
    """One arm's export in progress: its limits, where it is, its segments."""

    def __init__(self, scene_arm: Mapping[str, Any], limits: Limits, urdf: Path, speed: float, dt: float) -> None:
        self.name, self.limits, self.urdf, self.dt = scene_arm["name"], limits, urdf, dt
        self.joints = list(scene_arm["joints"])
        self.q = np.asarray(scene_arm.get("q") or [0.0] * len(self.joints), float)
        self.initial = self.q.copy()
        self.v = np.asarray(limits.velocity) * speed
        self.a = np.asarray(limits.acceleration) * speed
        self.lo, self.hi = np.asarray(limits.lower), np.asarray(limits.upper)
        self.segments: list[dict] = []

    def checked(self, way: np.ndarray, where: str) -> np.ndarray:
        """The waypoints, clipped onto the limits where rounding put them a hair outside."""
        over = np.maximum(self.lo - way, way - self.hi).max(axis=0)
        bad = [(self.joints[j], float(over[j])) for j in range(len(self.joints)) if over[j] > POSITION_TOL]
        if bad:
            j, by = bad[0]
            raise ExportError(f"{where}: a waypoint of {self.name} puts {j} {by:.4f} outside its URDF limits "
                              f"({self.urdf})")
        return np.clip(way, self.lo, self.hi)

    def motion(self, q: list, step: int, label: str, phase: str) -> int | None:
        """Time the waypoints `q` from where the arm is; the new segment's index (None: no motion)."""
        way = np.atleast_2d(np.asarray(q, float))
        if way.size == 0:
            return None
        if way.shape[1] != len(self.joints):
            raise ExportError(f"step {step} ({label}) {phase}: {way.shape[1]} joint values per waypoint, "
                              f"arm {self.name} has {len(self.joints)} joints")
        way = self.checked(way, f"step {step} ({label}) {phase}")
        if np.abs(way[0] - self.q).max() > START_TOL:
            way = np.vstack([self.q, way])
        samples = time_path(way, self.v, self.a, self.dt)
        self.q = way[-1].copy()
        if len(samples) < 2:
            return None
        points = [{"time_from_start": round(s.t, 9), "positions": _round(s.q), "velocities": _round(s.dq),
                   "accelerations": _round(s.ddq)} for s in samples]
        self.segments.append({"segment": len(self.segments), "step": step, "label": label, "phase": phase,
                              "duration_s": points[-1]["time_from_start"], "points": points})
        return len(self.segments) - 1

    def to_json(self) -> dict:
        return {"arm": self.name, "joint_names": self.joints, "segments": self.segments}


def _command(e: Mapping[str, Any], step: int, label: str) -> dict:
    """A plan event as a command of the order: gripper open/close, or the event's own kind."""
    fields = {k: v for k, v in e.items() if k not in ("kind", "when")}
    if e["kind"] in ("open", "close"):
        return {"kind": "gripper", "command": e["kind"], **fields, "step": step, "label": label}
    return {"kind": e["kind"], **fields, "step": step, "label": label}


def installed_roots(services: Mapping[str, Any]) -> list[str]:
    """The package directories of the installed arm declarations (where their URDFs' package://
    URIs resolve): roots for a plan file's model references."""
    roots = []
    for name, service in services.items():
        if not name.startswith("arm-model/"):
            continue
        try:
            spec = service.get() if hasattr(service, "get") else service()
        except Exception:  # noqa: BLE001 - a supplier that cannot build its arm gives no root
            continue
        if isinstance(getattr(spec, "package_dir", None), str):
            roots.append(spec.package_dir)
    return roots


def _arm_urdf(arm: Mapping[str, Any], roots: list[str]) -> Path:
    try:
        path, _ = resolve_model_path(arm["urdf"], [*arm.get("package_dirs", ()), *roots])
    except ModelFileError as exc:
        raise ExportError(f"arm {arm['name']}: {exc}") from None
    return path.resolve()


def export_trajectories(plan: Mapping[str, Any], out: str | Path, services: Mapping[str, Any] | None = None,
                        dt: float = DT, speed: float = SPEED, source: str | None = None) -> list[Path]:
    """Write manifest.json, ARM.json and ARM.yaml per arm into `out`; the paths written.

    `services`: the kernel's registered services (name -> factory), where the arm declarations
    give acceleration limits and package directories; `source`: the plan file's path (recorded)."""
    if not 0.0 < speed <= 1.0:
        raise ExportError(f"speed {speed}: a fraction of the limits in (0, 1]")
    if dt <= 0:
        raise ExportError(f"dt {dt}: a sample period > 0 s")
    services = dict(services or {})
    extras = plan.get("extras") or {}
    scene = extras.get("scene")
    if not isinstance(scene, dict) or not scene.get("arms"):
        raise ExportError("the plan has no geometric scene (extras.scene with arms): plan down to the "
                          "geometric level, e.g. `setplan plan --levels L0,L1,L2 --json FILE`")
    roots = installed_roots(services)
    tracks: dict[str, ArmTrack] = {}
    for arm in scene["arms"]:
        urdf = _arm_urdf(arm, roots)
        accelerations = declared_accelerations(services, arm.get("model"))
        limits = arm_limits(urdf, arm["joints"], accelerations, arm.get("model"))
        tracks[arm["name"]] = ArmTrack(arm, limits, urdf, speed, dt)
    order: list[dict] = []
    for i, step in enumerate(plan.get("plan") or []):
        label = _label(step)
        for t in step.get("trajectories") or ():
            if t.get("arm") not in tracks:
                raise ExportError(f"step {i} ({label}): a motion of arm {t.get('arm')!r}, which the scene "
                                  f"does not have ({sorted(tracks)})")
            events = [e for e in t.get("events") or () if e.get("kind") not in PERCEPTION]
            order += [_command(e, i, label) for e in events if e.get("when") == "before"]
            k = tracks[t["arm"]].motion(t.get("q") or [], i, label, t.get("phase", ""))
            during = [{k2: v for k2, v in e.items() if k2 != "when"} for e in events if e.get("when") == "during"]
            if k is not None:
                order.append({"kind": "trajectory", "arm": t["arm"], "segment": k, "step": i, "label": label,
                              "phase": t.get("phase", ""), **({"during": during} if during else {})})
            elif during:
                raise ExportError(f"step {i} ({label}): an event during a motion of {t['arm']} that does not move")
            order += [_command(e, i, label) for e in events if e.get("when") == "after"]
    if not any(tr.segments for tr in tracks.values()):
        raise ExportError("the plan has no geometric motions (its flat plan holds no trajectories)")
    return _write(Path(out), plan, tracks, order, dt, speed, source)


def _write(out: Path, plan: Mapping[str, Any], tracks: Mapping[str, ArmTrack], order: list[dict],
           dt: float, speed: float, source: str | None) -> list[Path]:
    run = (plan.get("extras") or {}).get("run") or {}
    product, _, cell = str(plan.get("domain", "")).partition("@")
    scene_arms = {a["name"]: a for a in plan["extras"]["scene"]["arms"]}
    manifest = {
        "format": FORMAT, "version": VERSION,
        "arms": {name: {"model": scene_arms[name].get("model"), "joint_names": tr.joints,
                        "limits": tr.limits.to_json(), "urdf": str(tr.urdf),
                        "urdf_ref": scene_arms[name]["urdf"],
                        "acceleration_source": tr.limits.acceleration_source,
                        "initial": _round(tr.initial),
                        "gripper": {"joints": sorted(scene_arms[name].get("fixed") or {}),
                                    "open": dict(scene_arms[name].get("fixed") or {})},
                        "files": {"json": f"{name}.json", "yaml": f"{name}.yaml"},
                        "segments": len(tr.segments),
                        "duration_s": round(sum(s["duration_s"] for s in tr.segments), 6)}
                 for name, tr in tracks.items()},
        "order": order,
        "timing": {"dt": dt, "speed": speed, "profile": "trapezoidal, at rest at every planned waypoint"},
        "plan": source, "domain": plan.get("domain"),
        "product": run.get("product", product or None), "cell": run.get("cell", cell or None),
        "params": run.get("params", {}), "seed": run.get("seed"), "noise": run.get("noise"),
    }
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, tr in tracks.items():
        written.append(write_atomic(out / f"{name}.json", json.dumps(tr.to_json(), separators=(",", ":")) + "\n"))
        title = (f"arm {name}: one trajectory_msgs/msg/JointTrajectory per segment of {name}.json, "
                 f"in order (manifest.json orders them across the arms)")
        written.append(write_atomic(out / f"{name}.yaml", trajectories_yaml(tr.joints, tr.segments, title)))
    written.append(write_atomic(out / "manifest.json", json.dumps(manifest, indent=1) + "\n"))
    return written
