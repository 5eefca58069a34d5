"""The geometric state and what skills return: immutable, hashable, JSON-describable.

A `GeoState` is what the planner's geometric level stores in its world instance: arm joints,
object poses, what each arm holds and what is attached to what. Skills never mutate it; they
return a `SkillResult` with the new state and the joint `Trajectory`s that lead there. A
trajectory may carry `events` (dicts with a "kind"): what an executor does before, during or
after running it (close a gripper on an object, open it, attach a part to a tool tip, insert
a part into a target frame, wait for a part to seat). The simulation engine executes them.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .cache import make_key
from .se3 import Pose
from .world import WorldSnapshot


class StateKey:
    """GeoState.key(): the rounded key tuple with its hash computed once. make_key passes it
    through unchanged, so cache keys that contain it do not re-walk the whole state."""

    __slots__ = ("h", "t")

    def __init__(self, t: tuple) -> None:
        self.t, self.h = t, hash(t)

    def __hash__(self) -> int:
        return self.h

    def __eq__(self, other: object) -> bool:
        return isinstance(other, StateKey) and self.h == other.h and self.t == other.t

    def __repr__(self) -> str:
        return f"StateKey({self.h:#x})"

    def __reduce__(self):            # the hash again in the receiving process (its own str hashes)
        return (StateKey, (self.t,))


_ROUNDED: dict = {}


def _rounded(pose):
    """make_key(pose), kept per pose: most objects keep their pose from state to state."""
    try:
        r = _ROUNDED.get(pose)
    except TypeError:           # not a tuple (a list, an array): rounded each time
        return make_key(pose)
    if r is None:
        if len(_ROUNDED) > 200_000:
            _ROUNDED.clear()
        r = _ROUNDED[pose] = make_key(pose)
    return r


@dataclass(frozen=True)
class GeoState:
    """Geometric state: arm joints, object poses (world), what each arm holds.

    grasp[arm] is the held object's pose in the tcp frame; attached[child] = (parent, pose of
    the child in the parent frame), e.g. a cover seated on a housing, a part in a hole or on a tool.
    Treat the mappings as read-only; skills return new states.
    """

    arm_q: Mapping[str, tuple[float, ...]]
    object_pose: Mapping[str, Pose]
    held: Mapping[str, tuple[str, str] | None]
    grasp: Mapping[str, Pose | None] = field(default_factory=dict)
    attached: Mapping[str, tuple[str, Pose]] = field(default_factory=dict)

    def key(self):
        """Rounded, hashable identity of the state; computed once per (immutable) state (what
        make_key gives for its mappings, each pose rounded once per process: `_rounded`)."""
        k = self.__dict__.get("_key_memo")
        if k is None:
            poses = tuple(sorted((str(n), _rounded(p)) for n, p in self.object_pose.items()))
            k = StateKey((make_key(dict(self.arm_q)), poses, make_key(dict(self.held)), make_key(dict(self.grasp)),
                          make_key(dict(self.attached))))
            object.__setattr__(self, "_key_memo", k)
        return k

    def holder_of(self, obj: str) -> str | None:
        return next((a for a, h in self.held.items() if h and h[0] == obj), None)

    def children(self, obj: str) -> list[str]:
        """Everything attached to obj, transitively (a cover on it, parts in the cover, ...)."""
        out = [c for c, (p, _) in self.attached.items() if p == obj]
        return out + [g for c in out for g in self.children(c)]


@dataclass(frozen=True)
class Trajectory:
    """A joint path of one phase. q is K x (joints of the moving arms, concatenated).
    snapshot is the world it runs in; allowed the contacts it may make (checker input);
    events what an executor does around it (see the module docstring)."""

    arm: str
    phase: str
    q: np.ndarray
    attached: str | None
    snapshot: WorldSnapshot
    moving: tuple[str, ...]
    allowed: frozenset = frozenset()
    events: tuple[dict, ...] = ()


@dataclass(frozen=True)
class SkillResult:
    ok: bool
    reason: str
    trajectories: list[Trajectory]
    state: GeoState
    # a failure's refuted configuration (GeoEngine.refute): {"arm", "what", "q" or "tcp", "pairs"}
    detail: dict | None = None


def _round_T(T: np.ndarray) -> list[list[float]]:
    return [[round(float(v), 5) for v in row] for row in np.asarray(T, float)]


def trajectory_json(t: Trajectory) -> dict:
    """A trajectory as JSON: arm, phase, joint rows, events, and what each arm carries
    (object, pose in the tcp frame) so that a viewer can place every object at every frame."""
    out = {"arm": t.arm, "phase": t.phase, "q": [[round(float(v), 5) for v in row] for row in t.q],
           "held": {a: [[o, _round_T(T)] for o, T in lst] for a, lst in t.snapshot.held.items()}}
    if t.events:
        out["events"] = [{k: (_round_T(v) if isinstance(v, np.ndarray) else v) for k, v in e.items()}
                         for e in t.events]
    return out
