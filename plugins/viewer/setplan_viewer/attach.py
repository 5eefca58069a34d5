"""What each hand carries during each trajectory, for plans whose trajectories do not say.

The cell knows exactly (its geometric state has the grasps); until it writes them into the
plan JSON (`trajectory["held"]`, docs/viewer.md), this guesses from the phase names the
dual-arm cell's skills use and from proximity at the end of a phase:
grasp/take: the hand takes the object nearest its tcp; engage: the held tool takes the
nearest free object; insert: what the tool carries goes to the nearest other object;
join: the held object takes the nearest free object; release: the hand lets go.
"""
from __future__ import annotations

import numpy as np

TAKE = ("grasp", "take")
REACH = 0.12                     # m: farthest an object may be from the hand to be taken


def _box_distance(p: np.ndarray, T: np.ndarray, size) -> float:
    """Distance from point p to an oriented box (0 inside)."""
    local = T[:3, :3].T @ (p - T[:3, 3])
    half = np.asarray(size, float) / 2
    return float(np.linalg.norm(local - np.clip(local, -half, half)))


class AttachmentGuess:
    """Attachment tree of the objects: parent[obj] = ("world"|arm|object, T_parent_obj)."""

    def __init__(self, objects: dict[str, dict], arms: list[str]) -> None:
        self.objects = objects
        self.arms = set(arms)
        self.parent: dict[str, tuple[str, np.ndarray]] = {
            n: ("world", np.asarray(o["pose"], float)) for n, o in objects.items()}

    def world(self, obj: str, tcp: dict[str, np.ndarray]) -> np.ndarray:
        p, T = self.parent[obj]
        if p == "world":
            return T
        return (tcp[p] if p in self.arms else self.world(p, tcp)) @ T

    def _root(self, obj: str) -> str:
        p = self.parent[obj][0]
        return p if p == "world" or p in self.arms else self._root(p)

    def _movable(self) -> list[str]:
        return [n for n, o in self.objects.items() if not o.get("fixed")]

    def _reparent(self, obj: str, new: str, tcp) -> None:
        Tw = self.world(obj, tcp)
        Tp = tcp[new] if new in self.arms else (np.eye(4) if new == "world" else self.world(new, tcp))
        self.parent[obj] = (new, np.linalg.inv(Tp) @ Tw)

    def _nearest(self, point: np.ndarray, candidates, tcp) -> str | None:
        best = min(((_box_distance(point, self.world(c, tcp), self.objects[c]["size"]), c)
                    for c in candidates), default=None)
        return best[1] if best and best[0] < REACH else None

    def held(self, arm: str, tcp) -> list[tuple[str, np.ndarray]]:
        """(object, T_tcp_obj) of everything the arm carries, attached parts included."""
        inv = np.linalg.inv(tcp[arm])
        return [(n, inv @ self.world(n, tcp)) for n in self.objects if self._root(n) == arm]

    def after(self, arm: str, phase: str, tcp: dict[str, np.ndarray]) -> None:
        """Update the tree at the end of a phase of `arm` (tcp: every arm's pose then)."""
        direct = [n for n, (p, _) in self.parent.items() if p == arm]
        if phase in TAKE:
            own = {n for n in self.objects if self._root(n) == arm}
            free = [c for c in self._movable() if c not in own]
            target = self._nearest(tcp[arm][:3, 3], free, tcp)
            if target:
                self._reparent(target, arm, tcp)
        elif phase == "release":
            for n in direct:
                self._reparent(n, "world", tcp)
        elif phase in ("engage", "join") and direct:
            free = [c for c in self._movable() if self._root(c) == "world"]
            for h in direct:
                T = self.world(h, tcp)
                size = np.asarray(self.objects[h]["size"], float)
                # the held object's end away from the hand along its z axis (tool tip, box bottom)
                ends = [T[:3, 3] + T[:3, 2] * k * size[2] / 2 for k in (-1.0, 1.0)]
                tip = max(ends, key=lambda e: float(np.linalg.norm(e - tcp[arm][:3, 3])))
                target = self._nearest(tip, free, tcp) or self._nearest(T[:3, 3], free, tcp)
                if target:
                    self._reparent(target, h, tcp)
                    break
        elif phase == "insert":
            own = {n for n in self.objects if self._root(n) == arm}
            for h in direct:
                for c in [n for n, (p, _) in self.parent.items() if p == h]:
                    host = self._nearest(self.world(c, tcp)[:3, 3],
                                         [o for o in self._movable() if o not in own], tcp)
                    if host:
                        self._reparent(c, host, tcp)
