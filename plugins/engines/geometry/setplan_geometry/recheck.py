"""The validator's check of a planned skill: its stored trajectories, not a second planning.

Why: a plan's validation replays every geometric step; running the skills again re-plans
every IK solution and motion (at 60 parts a third more time on top of planning). What the
replay must establish is that what the plan holds is sound: each trajectory starts where the
arms are (continuous from the state before it and from the trajectory before it), runs in the
world the state describes (the other arms where they are), is collision-free and within the
joint limits along every joint line at the planner's check step, and the skill's end state
has the arms where its last trajectories leave them. That is a check on the planner's
collision model (the dense, unpadded re-check is checker.py's, for tests).
"""
from __future__ import annotations

import numpy as np

from .motion import CHECK_STEP, segment_valid
from .state import GeoState, SkillResult

TOLERANCE = 1e-6        # [rad] joints equal within this (the planner copies them exactly)


def recheck(engine, s: GeoState, geo: SkillResult) -> str:
    """Why the skill result `geo`, planned from state `s`, is not sound ("" where it is)."""
    q = {a: np.asarray(v, float) for a, v in s.arm_q.items()}
    for i, t in enumerate(geo.trajectories):
        what = f"trajectory {i} ({t.phase}, arm {t.arm})"
        path = np.atleast_2d(np.asarray(t.q, float))
        if any(a not in q for a in t.moving):
            return f"{what}: moves an arm the world does not have ({', '.join(t.moving)})"
        start = np.concatenate([q[a] for a in t.moving])
        if path.shape[1] != len(start):
            return f"{what}: {path.shape[1]} joint values per row for {len(start)} joints of {', '.join(t.moving)}"
        jump = float(np.abs(path[0] - start).max())
        if jump > TOLERANCE:
            return f"{what}: starts {jump:.4f} rad away from where the arms are (not continuous)"
        for a, qa in t.snapshot.arm_q.items():
            if a not in t.moving and a in q and float(np.abs(np.asarray(qa, float) - q[a]).max()) > TOLERANCE:
                return f"{what}: runs in a world with arm {a} elsewhere than the state has it"
        scene = engine.world.checks(t.snapshot, t.moving, t.allowed)     # kept verdicts first
        if not scene.valid(path[0]):
            return f"{what}: starts in collision or outside the joint limits: {scene.colliding_pairs(path[0])[:3]}"
        for k in range(len(path) - 1):
            if not segment_valid(scene, path[k], path[k + 1], CHECK_STEP):
                return f"{what}: segment {k} collides or leaves the joint limits"
        end, n = path[-1], 0
        for a in t.moving:
            d = len(q[a])
            q[a] = end[n:n + d]
            n += d
    for a, qa in geo.state.arm_q.items():
        if a in q and float(np.abs(np.asarray(qa, float) - q[a]).max()) > TOLERANCE:
            return f"the end state has arm {a} elsewhere than its trajectories leave it"
    return ""
