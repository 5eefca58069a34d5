"""Joint-space motion planning (OMPL RRTConnect) and straight tcp lines, on a collision Scene.

Why: skills need two kinds of motion. Free transfers between poses go through RRTConnect
(range 0.5 rad, which recipe 10 measured to solve narrow passages; straight joint line tried
first; the result simplified). Approach/insert/lift moves must keep the tool on a straight
line, so they are IK waypoints, warm-started one from the other, checked like any path.
OMPL objects live only inside `plan()` (module globals leak nanobind instances at exit).
"""
from __future__ import annotations

import time
import zlib
from dataclasses import dataclass
from functools import lru_cache
from itertools import pairwise

import numpy as np
import pinocchio as pin
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from .scene import Scene
from .se3 import make_T

CHECK_STEP = 0.01       # rad per joint between checked states while planning
NO_STRAIGHT = "no straight joint line (a via point may help)"   # a direct reach that is blocked
MAX_JUMP = 0.35         # rad: a larger joint change between tcp-line waypoints = IK branch flip

ou.setLogLevel(ou.LOG_ERROR)


def seed_ompl(seed: int, *identity: np.ndarray) -> None:
    """Seed OMPL's random streams for one query from the run's seed and the query's identity
    (start and goal), so that what RRTConnect finds depends on the query alone - not on how
    many planners this process made before (another run, a validation, a worker's earlier
    sub-problems). OMPL's seed generator restarts from the seed whenever it is set; it logs an
    error when samples were drawn before, which is what we want here, so it is silenced."""
    digest = zlib.crc32(np.asarray(seed, np.int64).tobytes())
    for part in identity:
        digest = zlib.crc32(np.round(np.asarray(part, float), 6).tobytes(), digest)
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(digest % 2_147_483_647 + 1)     # OMPL takes 0 as "pick a random seed"
    finally:
        ou.setLogLevel(ou.LOG_ERROR)


@dataclass
class MotionResult:
    ok: bool
    path: np.ndarray | None
    reason: str = ""
    t_plan: float = 0.0
    straight: bool = False
    blocked_at: np.ndarray | None = None     # a tcp line's first joint state in collision
    blocked_by: tuple = ()                   # the pairs colliding there
    pending: int | None = None               # deferral.py: assumed found, planned elsewhere (its job)


@lru_cache(maxsize=4096)
def _coarse_to_fine(n: int) -> tuple[np.ndarray, ...]:
    """The n + 1 parameters of np.linspace(0, 1, n + 1), end points first, then by bisection
    (a blocked segment is usually found after a few states; the set checked is the same)."""
    ts = np.linspace(0.0, 1.0, n + 1)
    order, seen, lvl = [0, n], {0, n}, [(0, n)]
    while lvl:
        nxt = []
        for i, j in lvl:
            if j - i > 1:
                m = (i + j) // 2
                if m not in seen:
                    seen.add(m)
                    order.append(m)
                nxt += [(i, m), (m, j)]
        lvl = nxt
    return tuple(ts[k] for k in order if k <= n)


def segment_valid(scene: Scene, a: np.ndarray, b: np.ndarray, step: float = CHECK_STEP) -> bool:
    """Every state at <= step rad along the joint line a -> b is valid (end points included)."""
    valid = scene.valid
    return all(valid(q) for q in segment_states(a, b, step))


def path_valid(scene: Scene, path: np.ndarray, step: float = CHECK_STEP) -> bool:
    return all(segment_valid(scene, a, b, step) for a, b in pairwise(path))


def shortcut(scene: Scene, path: np.ndarray, step: float = CHECK_STEP) -> np.ndarray:
    """Greedy vertex reduction: from each kept state jump to the farthest later state that a
    valid joint line reaches (end points kept). Every returned segment has been checked."""
    path = np.asarray(path, float)
    out, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not segment_valid(scene, path[i], path[j], step):
            j -= 1
        out.append(path[j])
        i = j
    return np.stack(out)


def _densify(path: np.ndarray, max_step: float) -> np.ndarray:
    """Insert states so that no joint moves more than max_step between consecutive states
    (keeps the shortcut's candidates fine enough on long RRT edges)."""
    out = [path[0]]
    for a, b in pairwise(path):
        k = max(1, int(np.ceil(np.abs(b - a).max() / max_step)))
        out += [a + (b - a) * t for t in np.arange(1, k + 1) / k]
    return np.stack(out)


def direct(scene: Scene, qs: np.ndarray, qg: np.ndarray) -> MotionResult | None:
    """What `plan` answers before trying via points or RRT: a start or goal in collision (no
    motion), or the straight joint line; None where it must search."""
    t0 = time.perf_counter()
    if not scene.valid(qs):
        return MotionResult(False, None, f"start configuration in collision: {scene.colliding_pairs(qs)[:3]}")
    if not scene.valid(qg):
        return MotionResult(False, None, f"goal configuration in collision: {scene.colliding_pairs(qg)[:3]}")
    if segment_valid(scene, qs, qg):
        return MotionResult(True, np.stack([qs, qg]), "straight line", time.perf_counter() - t0, True)
    return None


def segment_states(a: np.ndarray, b: np.ndarray, step: float = CHECK_STEP):
    """The states `segment_valid` checks on the joint line a -> b, in its order."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    n = max(1, int(np.ceil(np.abs(d).max() / step)))
    return (a + d * t for t in _coarse_to_fine(n))


def plan(scene: Scene, q_start, q_goal, time_limit: float = 5.0, seed: int = 1, range_: float = 0.5,
         simplify_time: float = 0.0, n_out: int = 0, vias=(), try_time: float = 0.75,
         max_checks: int | None = None, try_checks: int | None = None, searched: bool = False) -> MotionResult:
    """Joint path from q_start to q_goal in the scene's moving joints (the moving arms' joints, concatenated).

    In order, cheapest first: the straight joint line; paths through given via points (`vias`:
    lists of interior waypoints, e.g. an earlier solution of the same phase, or a retracted
    posture), each segment checked; then RRTConnect in tries of `try_time` s (fresh tree each
    try) until `time_limit`, the result shortcut greedily. Every returned segment is checked at
    CHECK_STEP rad. simplify_time > 0 adds OMPL's simplifier on top (slower, rarely shorter).
    With `max_checks` the RRT's budget is work, not time: at most that many state checks in
    all, in tries of `try_checks` (time_limit is then not used), so that whether a motion is
    found does not depend on how loaded the machine is; OMPL's streams are seeded from `seed`
    and the query (`seed_ompl`), so that it does not depend on earlier queries either.
    `searched`: `direct` answered None already (the start and goal are free, the line is not)."""
    qs, qg = np.asarray(q_start, float), np.asarray(q_goal, float)
    t0 = time.perf_counter()
    first = None if searched else direct(scene, qs, qg)     # searched: the caller found no direct answer
    if first is not None:
        return first
    n = len(qs)
    for via in vias:
        via = [np.asarray(v, float) for v in via]
        if not via or any(v.shape != qs.shape for v in via):
            continue
        cand = np.stack([qs, *via, qg])
        if all(scene.valid(v) for v in via) and path_valid(scene, cand):
            return MotionResult(True, shortcut(scene, cand), "via points", time.perf_counter() - t0)
    lo = np.concatenate([scene.dual.model.lowerPositionLimit[scene.dual.idx_q[a]] for a in scene.moving])
    hi = np.concatenate([scene.dual.model.upperPositionLimit[scene.dual.idx_q[a]] for a in scene.moving])
    seed_ompl(seed, qs, qg)
    space = ob.RealVectorStateSpace(n)
    b = ob.RealVectorBounds(n)
    for i in range(n):
        b.setLow(i, float(lo[i]))
        b.setHigh(i, float(hi[i]))
    space.setBounds(b)
    ss = og.SimpleSetup(space)
    checks = [0]

    def valid(st) -> bool:
        checks[0] += 1
        return scene.valid(np.array(st[0:n]))
    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(CHECK_STEP / space.getMaximumExtent())

    def state(q):
        s = space.allocState()
        for i in range(n):
            s[i] = float(q[i])
        return s

    ss.setStartAndGoalStates(state(qs), state(qg))
    planner = og.RRTConnect(si)
    planner.setRange(range_)
    ss.setPlanner(planner)
    ss.setup()
    tries, solved = 0, False
    while not solved:
        left = time_limit - (time.perf_counter() - t0)
        if max_checks is not None:          # the budget is work: the clock does not decide
            if checks[0] >= max_checks:
                break
        elif left <= 0.02:
            break
        if tries:
            ss.clear()                       # a fresh tree: a retry, not more of the same
        tries += 1
        if max_checks is None:
            status = ss.solve(min(try_time, left))
        else:
            stop_at = min(max_checks, checks[0] + (try_checks or max_checks))
            status = ss.solve(ob.PlannerTerminationCondition(lambda stop_at=stop_at: checks[0] >= stop_at))
        solved = status.getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    if not solved:
        budget = f"{max_checks} state checks" if max_checks is not None else f"{time_limit:.1f} s"
        return MotionResult(False, None, f"RRTConnect found no path in {budget} ({tries} tries)",
                            time.perf_counter() - t0)
    if simplify_time > 0:
        ss.simplifySolution(simplify_time)
    p = ss.getSolutionPath()
    path = np.array([p.getState(i)[0:n] for i in range(p.getStateCount())])
    path[0], path[-1] = qs, qg
    path = shortcut(scene, _densify(path, 0.25))
    if n_out and len(path) < n_out:
        path = _densify(path, max(np.abs(np.diff(path, axis=0)).max(axis=1).sum() / (n_out - 1), 1e-3))
    return MotionResult(True, path, "rrtconnect", time.perf_counter() - t0)


def tcp_line(ik, scene: Scene, q_start: np.ndarray, T_start: np.ndarray, T_goal: np.ndarray,
             n: int = 8) -> MotionResult:
    """Straight tcp line (position linear, rotation along the geodesic) from
    q_start (at T_start) to T_goal, as warm-started IK waypoints checked on the scene."""
    t0 = time.perf_counter()
    w = pin.log3(T_start[:3, :3].T @ T_goal[:3, :3])
    qs = [np.asarray(q_start, float)]
    for s in np.linspace(0.0, 1.0, n + 1)[1:]:
        T = make_T(T_start[:3, :3] @ pin.exp3(s * w), (1 - s) * T_start[:3, 3] + s * T_goal[:3, 3])
        q = ik.solve(T, seeds=[qs[-1]], restarts=0)
        if q is None:
            return MotionResult(False, None, f"no IK on the tcp line at s={s:.2f}", time.perf_counter() - t0)
        if np.abs(q - qs[-1]).max() > MAX_JUMP:
            return MotionResult(False, None, f"IK branch jump on the tcp line at s={s:.2f}", time.perf_counter() - t0)
        qs.append(q)
    path = np.stack(qs)
    if not path_valid(scene, path):
        bad = next(q for q in path if not scene.valid(q)) if not all(scene.valid(q) for q in path) else path[-1]
        pairs = tuple(scene.colliding_pairs(bad))
        return MotionResult(False, None, f"tcp line in collision: {list(pairs[:3])}",
                            time.perf_counter() - t0, blocked_at=bad, blocked_by=pairs)
    return MotionResult(True, path, "tcp line", time.perf_counter() - t0)
