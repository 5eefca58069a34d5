"""ROS 2 `trajectory_msgs/msg/JointTrajectory` messages as YAML text, one document each.

Written by hand rather than by a YAML library: the layout is fixed, a long trajectory writes
in a fraction of the time, and every number is written in fixed notation with a decimal point
(YAML 1.1 readers such as PyYAML take `1e-05` for a string). `ros2 topic pub` and
`yaml.safe_load_all` read the files as they are.
"""
from __future__ import annotations

import json
from collections.abc import Iterable, Sequence

DECIMALS = 7


def number(x: float) -> str:
    """A float in fixed notation that every YAML reader takes for a float."""
    text = f"{float(x):.{DECIMALS}f}".rstrip("0")
    text = text + "0" if text.endswith(".") else text
    return "0.0" if text in ("-0.0", "0.0") else text


def _row(values: Iterable[float]) -> str:
    return "[" + ", ".join(number(v) for v in values) + "]"


def duration(seconds: float) -> tuple[int, int]:
    """builtin_interfaces/Duration (sec, nanosec) of `seconds` >= 0."""
    ns = int(round(float(seconds) * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def joint_trajectory(joint_names: Sequence[str], points: Iterable[dict]) -> str:
    """One JointTrajectory message: header (stamp 0: start when received), joint names, and
    points with positions, velocities, accelerations, empty effort and time_from_start."""
    lines = ["header:", "  stamp:", "    sec: 0", "    nanosec: 0", "  frame_id: ''",
             "joint_names: [" + ", ".join(json.dumps(n) for n in joint_names) + "]", "points:"]
    empty = True
    for p in points:
        empty = False
        sec, nsec = duration(p["time_from_start"])
        lines += [f"- positions: {_row(p['positions'])}", f"  velocities: {_row(p['velocities'])}",
                  f"  accelerations: {_row(p['accelerations'])}", "  effort: []",
                  "  time_from_start:", f"    sec: {sec}", f"    nanosec: {nsec}"]
    if empty:
        lines[-1] = "points: []"
    return "\n".join(lines) + "\n"


def trajectories_yaml(joint_names: Sequence[str], segments: Iterable[dict], title: str) -> str:
    """A YAML stream of one JointTrajectory per segment (`---` between documents)."""
    parts = [f"# {title}\n"]
    for seg in segments:
        parts.append(f"--- # segment {seg['segment']}: step {seg['step']} {seg.get('phase', '')}\n")
        parts.append(joint_trajectory(joint_names, seg["points"]))
    return "".join(parts)
