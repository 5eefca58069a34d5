"""The replay's timeline: the bottom-level steps' trajectories one after another, with times,
both arms' joints at every frame and, per segment, what each hand carries and where the
objects left lying are. The browser interpolates between frames and does the FK.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .attach import AttachmentGuess
from .robot import ArmFK, ArmSpec

JOINT_SPEED = 1.0        # rad/s of the fastest joint in the replay (1x speed)
MIN_DT = 0.04            # s between two frames at least
PHASE_PAUSE = 0.15       # s held at the end of each phase


def _r(x, nd=5) -> list:
    return np.round(np.asarray(x, float), nd).ravel().tolist()


@dataclass
class Timeline:
    times: list[float] = field(default_factory=list)
    q: dict[str, list[list[float]]] = field(default_factory=dict)        # arm -> frame -> joints
    segments: list[dict] = field(default_factory=list)
    steps: list[dict] = field(default_factory=list)       # per replayed step: node id, first/last segment
    held_source: str = ""

    def to_json(self) -> dict:
        return {"times": [round(t, 4) for t in self.times], "q": self.q, "segments": self.segments,
                "steps": self.steps, "held_source": self.held_source}


def _rows(traj: dict, arms: list[str], width: dict[str, int]) -> list[tuple[dict[str, list[float]]]]:
    """Frames of one trajectory as {arm: joints}: a 'q' row may cover one arm or all (concatenated)."""
    out = []
    for row in traj.get("q") or []:
        if traj.get("arm") in width and len(row) == width[traj["arm"]]:
            out.append({traj["arm"]: list(row)})
        elif len(row) == sum(width.values()):
            d, k = {}, 0
            for a in arms:
                d[a] = list(row[k:k + width[a]])
                k += width[a]
            out.append(d)
    return out


def build_timeline(steps: list[tuple[str, dict]], scene: dict) -> Timeline:
    """steps: (tree node id, bottom-level node with 'trajectories') in plan order."""
    specs = [ArmSpec.from_json(a) for a in scene.get("arms", [])]
    arms = [s.name for s in specs]
    fk = {s.name: ArmFK(s) for s in specs}
    width = {s.name: len(s.joints) for s in specs}
    objects = {o["name"]: o for o in scene.get("objects", [])}
    names = scene.get("names") or {}
    tl = Timeline(q={a: [] for a in arms})
    start = {a["name"]: a.get("q") for a in scene.get("arms", [])}
    current: dict[str, list[float] | None] = {a: (scene.get("initial_q") or {}).get(a) or start.get(a)
                                             for a in arms}
    for _, node in steps:                       # arms not yet moved stand at their first configuration
        for traj in node.get("trajectories") or []:
            for d in _rows(traj, arms, width)[:1]:
                for a, row in d.items():
                    current[a] = current[a] or row
    for a in arms:
        current[a] = current[a] or [0.0] * width[a]
    guess = AttachmentGuess(objects, arms)
    exact = any("held" in t for _, n in steps for t in n.get("trajectories") or [])
    tl.held_source = "plan JSON (trajectory 'held')" if exact else "guessed from phase names and proximity"
    held_before: dict[str, tuple[str, np.ndarray]] = {}
    t = 0.0

    def tcp_now() -> dict[str, np.ndarray]:
        return {a: fk[a].tcp(current[a]) for a in arms}

    for node_id, node in steps:
        first = len(tl.segments)
        for traj in node.get("trajectories") or []:
            rows = _rows(traj, arms, width)
            if not rows:
                continue
            tcp = tcp_now()
            if exact:
                held = {a: [(names.get(o, o), np.asarray(T, float).reshape(4, 4)) for o, T in
                            ((traj.get("held") or {}).get(a) or [])] for a in arms}
                if isinstance(traj.get("held"), list):             # only the moving arm's list
                    held = {a: [] for a in arms}
                    held[traj["arm"]] = [(names.get(o, o), np.asarray(T, float).reshape(4, 4))
                                         for o, T in traj["held"]]
            else:
                held = {a: guess.held(a, tcp) for a in arms}
            now = {o: (a, T) for a in arms for o, T in held[a]}
            rest = {}
            for o, (a, T) in held_before.items():           # let go since the last segment
                if o not in now:
                    rest[o] = _r(tcp[a] @ T)
            for o, pose in ((traj.get("objects") or {}).items()):
                rest[names.get(o, o)] = _r(pose)
            held_before = now
            seg = {"arm": traj.get("arm"), "phase": traj.get("phase", ""), "frame": len(tl.times),
                   "held": {a: [[o, _r(T)] for o, T in held[a]] for a in arms if held[a]},
                   "rest": rest, "node": node_id}
            for d in rows:
                prev = {a: current[a] for a in arms}
                current.update(d)
                if tl.times:
                    dq = max(float(np.max(np.abs(np.subtract(current[a], prev[a])))) for a in arms)
                    t += max(MIN_DT, dq / JOINT_SPEED)
                tl.times.append(t)
                for a in arms:
                    tl.q[a].append(_r(current[a], 4))
            t += PHASE_PAUSE
            seg["end_frame"] = len(tl.times) - 1
            tl.segments.append(seg)
            if not exact:
                guess.after(traj.get("arm"), traj.get("phase", ""), tcp_now())
        if len(tl.segments) > first:
            tl.steps.append({"node": node_id, "first": first, "last": len(tl.segments) - 1,
                             "t0": round(tl.times[tl.segments[first]["frame"]], 4), "t1": round(t, 4)})
    return tl
