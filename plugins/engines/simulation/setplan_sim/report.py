"""The run report of the "sim" executor and the files a run writes (recording, report).

Everything a run observed is kept in one `RunLog` that perception, checks and the step runner
append to; `RunReport` turns it into the report dict (`extras.execution` of the plan file), the
summary lines people read, and the report file beside a recording.
"""
from __future__ import annotations

import json
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from setplan.planning.retries import most_retries, without_params

VIDEO_SIZE = (320, 240)     # an MP4 recording (record="*.mp4") is rendered at this size,
VIDEO_FPS = 10.0            # plays at this rate and
VIDEO_SPEED = 4.0           # this many times faster than simulated time (a frame per 0.4 s):
                            # every frame is a CPU render, and a demo's runs simulate ~10 minutes
REPORT_SUFFIX = ".execution.json"    # the report beside a recording: run.mp4 -> run.execution.json
RECORDINGS = (".gif", ".mp4")


@dataclass
class RunLog:
    """What a run observed, in order: one record per executed step, the localizations the
    planner saw (with their true error, for evaluation), wrist checks, refused estimates, the
    looks before a step, the events, and the render times."""

    steps: list[dict] = field(default_factory=list)
    localization: list[dict] = field(default_factory=list)
    events: list[str] = field(default_factory=list)
    wrist_render_s: list[float] = field(default_factory=list)
    wrist_checks: list[dict] = field(default_factory=list)
    static_render_s: list[float] = field(default_factory=list)
    rejected: list[dict] = field(default_factory=list)
    pre_checks: list[dict] = field(default_factory=list)


def check_recording(record: str | None) -> None:
    """Refuse, before the cell is built, a recording of an unknown type, and a report path that
    holds something else than an earlier execution report."""
    if record and Path(record).suffix.lower() not in RECORDINGS:
        raise ValueError(f"sim executor: cannot record to {record}: a recording is a "
                         f"{' or '.join(RECORDINGS)} file")
    if record:
        refuse_foreign_file(Path(record).with_suffix(REPORT_SUFFIX))


def refuse_foreign_file(path: Path) -> None:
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


def start_recording(cell, record: str, fps: float) -> None:
    """A GIF at `fps` frames per simulated second, or an MP4 time-lapse (VIDEO_SIZE, VIDEO_FPS,
    VIDEO_SPEED) streamed to its file."""
    video = str(record).lower().endswith(".mp4")
    cell.start_recording(VIDEO_FPS if video else fps, size=VIDEO_SIZE if video else None,
                         speed=VIDEO_SPEED if video else 1.0, path=record if video else None)


def max_step_retries(steps: Iterable[dict]) -> int:
    """The most times one step (the same skill on the same identities, whatever its geometric
    choice) ran again after failing, before it succeeded: what the planner's retry budget
    counts (setplan.planning.retries)."""
    return most_retries((without_params(s["step"]), bool(s.get("ok"))) for s in steps)


def summary_lines(errs: list[dict], wrist_checks: list[dict]) -> list[str]:
    """A readable table for people (`setplan demo` prints it): per object the largest error of
    the estimates the planner saw, against the simulator's truth."""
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
    seen = [c for c in wrist_checks if c.get("ok")]
    if wrist_checks:
        gap = max((c["gap_to_depth_mm"] for c in seen), default=0.0)
        lines.append(f"  wrist-camera checks (pycolmap absolute pose): {len(seen)} of {len(wrist_checks)} "
                     f"found the object, largest gap to the depth estimate {gap:.1f} mm")
    return lines


class RunReport:
    """The report of one run: what it was (seed, noise, how many parts it inserts), how long the cell took to
    build, and where its files go (`record`: the recording, the report beside it)."""

    def __init__(self, log: RunLog, seed: int, noise: float, parts: int, record: str | None) -> None:
        self.log, self.seed, self.noise, self.parts, self.record = log, seed, noise, parts, record
        self.build_s = 0.0
        self.t_start = time.perf_counter()

    def build(self, cell, check: dict, goal: bool, faults: list[dict]) -> dict:
        """The report dict: steps, timings, localization errors, checks, events, the goal as
        judged in the cell (`check`, `goal`), the faults and the files."""
        log = self.log
        errs = list(log.localization)
        return {
            "seed": self.seed, "noise_m": self.noise, "parts": self.parts,
            "cell_build_s": round(self.build_s, 3),
            "run_wall_s": round(time.perf_counter() - self.t_start, 2),
            "steps": log.steps,
            "execution_wall_s": round(sum(s["wall_s"] for s in log.steps), 2),
            "render": {
                "static_mean_s": round(float(np.mean(log.static_render_s)), 4) if log.static_render_s else None,
                "static_n": len(log.static_render_s),
                "wrist_mean_s": round(float(np.mean(log.wrist_render_s)), 4) if log.wrist_render_s else None,
                "wrist_n": len(log.wrist_render_s),
                "frames": cell.n_frames,
            },
            "physics_s": round(cell.physics_time, 2), "physics_steps": cell.n_steps,
            "localization": errs,
            "localization_max_error_mm": max((r["error_mm"] for r in errs), default=None),
            "localization_max_error_deg": max((r["error_deg"] for r in errs), default=None),
            "wrist_checks": log.wrist_checks,
            "rejected_estimates": log.rejected,
            "pre_checks": log.pre_checks,
            "events": log.events,
            "goal_in_sim": goal,
            "goal_check": check,
            "faults": faults,
            "max_step_retries": max_step_retries(log.steps),
            "summary": summary_lines(errs, log.wrist_checks),
            "files": self.files(),
        }

    def path(self) -> Path | None:
        """Where the report goes: next to the recording, same stem, REPORT_SUFFIX (None
        without `record`)."""
        return Path(self.record).with_suffix(REPORT_SUFFIX) if self.record else None

    def files(self) -> dict[str, str]:
        """The files the run writes ({what: path}), for the command to print."""
        if not self.record:
            return {}
        return {"recording": str(self.record), "execution report": str(self.path())}

    def write(self, rep: dict) -> None:
        """The report file beside the recording (none without `record`)."""
        if self.record:
            self.path().write_text(json.dumps(rep, indent=1, default=str))
