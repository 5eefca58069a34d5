"""The geometry engine on a world of its own: two arms of the first installed arm model, a
table and a box. Every planned trajectory is re-checked by the independent checker."""
from __future__ import annotations

import json
from collections import Counter

import numpy as np
import pytest
from setplan_geometry.arms import ArmMount, arm_from, arm_models
from setplan_geometry.checker import TrajectoryChecker
from setplan_geometry.engine import GeoEngine
from setplan_geometry.motion import plan
from setplan_geometry.se3 import T_from_pose, make_T
from setplan_geometry.world import ObjectSpec

from setplan.kernel import Kernel

TABLE_TOP = 0.20
BOX = (0.10, 0.06, 0.05)


class Grasp:
    """A top-down grasp across the box's y side (tool z down, fingers along y)."""

    def __init__(self, yaw: float) -> None:
        c, s = np.cos(yaw), np.sin(yaw)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag([-1.0, 1.0, -1.0])
        self.T_obj_tcp, self.finger, self.label = make_T(R, (0.0, 0.0, 0.01)), BOX[1] / 2, f"top/{yaw:.1f}"


@pytest.fixture(scope="module")
def world():
    services = {n: i.value for n, i in Kernel.discover().registered("service").items()}
    if not arm_models(services):          # the arms the suppliers registered through the kernel
        pytest.skip("no arm model installed")
    spec = arm_from(services, arm_models(services)[0])
    mounts = [ArmMount("a", spec, make_T(None, (0.0, 0.3, 0.0))), ArmMount("b", spec, make_T(None, (0.0, -0.3, 0.0)))]
    objects = {"table": ObjectSpec("table", (0.5, 0.9, 0.2)), "box": ObjectSpec("box", BOX)}
    eng = GeoEngine(mounts, objects, supports=("table",))
    s0 = eng.ready_state({"table": make_T(None, (0.55, 0.0, 0.10)),
                          "box": make_T(None, (0.45, 0.20, TABLE_TOP + BOX[2] / 2))})
    return eng, s0, TrajectoryChecker(mounts, objects)


def _recheck(checker, result):
    for t in result.trajectories:
        rep = checker.check(t.snapshot, t.moving, t.q, t.allowed, step=0.01)
        assert rep.ok, f"{t.phase}/{t.arm}: {rep.reason}"


def test_pick_and_place_rechecked(world):
    eng, s0, checker = world
    grasps = [Grasp(0.0), Grasp(np.pi)]
    r = eng.pick(s0, "a", "box", "top", grasps)
    assert r.ok, r.reason
    assert [t.phase for t in r.trajectories] == ["approach", "grasp", "lift"]
    assert r.trajectories[1].events[0]["kind"] == "close"
    _recheck(checker, r)
    target = make_T(None, (0.45, 0.10, TABLE_TOP + BOX[2] / 2))
    p = eng.place(r.state, "a", "box", [target])
    assert p.ok, p.reason
    assert np.allclose(T_from_pose(p.state.object_pose["box"])[:3, 3], target[:3, 3], atol=1e-4)
    assert p.state.held["a"] is None
    _recheck(checker, p)


def test_failures_are_reported_not_raised(world):
    eng, s0, _ = world
    assert not eng.place(s0, "a", "box", [make_T(None, (0.4, 0.2, 0.3))]).ok      # not held
    assert not eng.pick(s0, "a", "box", "top", []).ok
    r = eng.pick(s0, "a", "box", "top", [Grasp(0.0)])
    assert not eng.pick(r.state, "b", "box", "top", [Grasp(0.0)]).ok               # held by a


def test_motion_around_the_other_arm_is_verified(world):
    eng, s0, checker = world
    snap = eng.snapshot(s0)
    q0 = np.asarray(s0.arm_q["a"])
    sc = eng.world.scene(snap, ["a"])
    q_bad = eng.ik["a"].solve(make_T(np.diag([1.0, -1.0, -1.0]), (0.45, 0.30, 0.15)))   # hand in the table
    assert q_bad is not None and not sc.valid(q_bad)
    assert not checker.check(snap, ("a",), np.stack([q0, q_bad]), (), step=0.02).ok
    r = plan(sc, q0, q0 + 0.3, 3.0)
    assert r.ok and checker.check(snap, ("a",), r.path, (), step=0.01).ok
    both = eng.world.scene(snap, ["a", "b"])
    q = np.concatenate([q0, q0])
    r2 = plan(both, q, q + 0.2, 3.0)
    assert r2.ok and r2.path.shape[1] == 2 * len(q0)


def test_cache_hits_on_repeated_query(world):
    """The same skill in a new sub-problem (the same history: none) asks only cached questions."""
    eng, s0, _ = world
    eng.begin_subproblem("first")
    r1 = eng.pick(s0, "b", "box", "top", [Grasp(0.0)])
    before = eng.cache.stats()
    eng.begin_subproblem("second")
    r2 = eng.pick(s0, "b", "box", "top", [Grasp(0.0)])
    after = eng.cache.stats()
    assert r1.ok == r2.ok and r1.reason == r2.reason and r1.state.key() == r2.state.key()
    assert after["ik"]["misses"] == before["ik"]["misses"] and after["ik"]["hits"] > before["ik"]["hits"]


def test_describe_is_json(world):
    eng, s0, _ = world
    d = json.loads(json.dumps(eng.describe(s0)))
    assert [a["name"] for a in d["arms"]] == ["a", "b"]
    assert d["arms"][0]["urdf"].endswith(".urdf") and len(d["arms"][0]["joints"]) == len(d["arms"][0]["q"])
    box = next(o for o in d["objects"] if o["name"] == "box")
    assert box["shape"] == "box" and box["size"] == list(BOX) and not box["fixed"]
    assert next(o for o in d["objects"] if o["name"] == "table")["fixed"]


def test_the_rrt_budget_is_work_not_time(world):
    """With a budget of state checks the RRT stops after that much work however long it
    takes (a wall in joint space that the straight line crosses needs a detour): too small a
    budget fails and names it, enough of it finds the detour."""
    from types import SimpleNamespace
    eng, s0, _ = world
    sc = eng.world.scene(eng.snapshot(s0), ["a"])
    q0 = np.asarray(s0.arm_q["a"], float)
    counted = [0]

    def valid(q):                           # a wall at |q0| < 0.2 rad, open below q1 = -1.0 rad
        counted[0] += 1
        return not (abs(q[0]) < 0.2 and q[1] > -1.0)
    walled = SimpleNamespace(valid=valid, dual=sc.dual, moving=sc.moving, colliding_pairs=sc.colliding_pairs)
    a, b = q0.copy(), q0.copy()
    a[0], b[0] = -0.6, 0.6
    r = plan(walled, a, b, time_limit=60.0, max_checks=30, try_checks=10)
    assert not r.ok and "30 state checks" in r.reason
    assert counted[0] < 30 + 200            # the budget, the straight line and the last tree's edges
    r = plan(walled, a, b, time_limit=60.0, max_checks=200_000, try_checks=50_000)
    assert r.ok and all(valid(q) for q in r.path)


@pytest.mark.parametrize("hand_at, blocked", [((0.40, 0.0, 0.07), "release pose in collision"),
                                                ((0.45, 0.0, 0.30), "release line: tcp line in collision")])
def test_an_idle_arm_in_the_way_of_the_release_steps_aside(world, hand_at, blocked):
    """The other arm's hand waits above the placement (as after a handover): it blocks every
    release pose, or the descent to it, so it moves to its ready posture first and the
    placement goes on from there."""
    eng, s0, checker = world
    r = eng.pick(s0, "a", "box", "top", [Grasp(0.0), Grasp(np.pi)])
    assert r.ok, r.reason
    target = make_T(None, (0.45, 0.0, TABLE_TOP + BOX[2] / 2))
    x, y, dz = hand_at
    q_b = eng.ik["b"].solve(make_T(np.diag([1.0, -1.0, -1.0]), (x, y, TABLE_TOP + BOX[2] + dz)))
    assert q_b is not None
    blocked_state = eng.with_arm(r.state, "b", q_b)
    assert eng.scene(blocked_state, ["b"])[0].valid(q_b)
    why, in_the_way = Counter(), set()
    assert eng._place_once(blocked_state, "a", "box", [target], (), (), why, in_the_way) is None
    assert in_the_way == {"b"} and any(k.startswith(blocked) for k in why), why
    p = eng.place(blocked_state, "a", "box", [target])
    assert p.ok, p.reason
    assert "b stepped aside" in p.reason
    assert [(t.arm, t.phase) for t in p.trajectories[:2]] == [("b", "aside"), ("a", "transfer")]
    assert np.allclose(p.state.arm_q["b"], eng.kin["b"].q_ready)
    assert np.allclose(T_from_pose(p.state.object_pose["box"])[:3, 3], target[:3, 3], atol=1e-4)
    _recheck(checker, p)
    # the same placement with that arm at its ready posture needs no aside
    clear = eng.place(eng.with_arm(blocked_state, "b", eng.kin["b"].q_ready), "a", "box", [target])
    assert clear.ok and "aside" not in clear.reason


def test_a_query_in_the_same_surroundings_reuses_the_scene_and_its_verdicts(world):
    eng, s0, _ = world
    arm = next(iter(eng.mounts))
    sc, _, _ = eng.scene(s0, [arm])
    q = np.asarray(s0.arm_q[arm], float)
    assert sc.valid(q)
    # the moving arm elsewhere: the same surroundings, the same scene and verdicts
    moved = eng.with_arm(s0, arm, q + 0.05)
    again, _, _ = eng.scene(moved, [arm])
    assert again is sc and q.tobytes() in again._memo
    # an object elsewhere, or another contact allowed: other surroundings, checked anew
    T = T_from_pose(s0.object_pose["box"])
    T[0, 3] += 0.01
    shifted = eng.ready_state({"table": T_from_pose(s0.object_pose["table"]), "box": T})
    other, _, _ = eng.scene(shifted, [arm])
    assert other is not sc and q.tobytes() not in other._memo
    assert eng.scene(s0, [arm], [("box", "table")])[0] is not sc


def test_the_rest_of_a_straight_line_is_checked_as_the_engine_would(world):
    """deferral.check_line: the states after those checked first, as segment_valid sees them."""
    from setplan_geometry.deferral import _WORLDS, LineJob, check_line
    from setplan_geometry.motion import segment_states, segment_valid
    eng, s0, _ = world
    arm = next(iter(eng.mounts))
    sc, snap, al = eng.scene(s0, [arm])
    q0 = np.asarray(s0.arm_q[arm], float)
    _WORLDS["test"] = eng.world
    outcomes = []
    try:
        for q1 in (q0 + 0.3, q0 - 1.5, q0 + np.linspace(-2.0, 2.0, len(q0)), q0 + np.linspace(2.0, -2.0, len(q0))):
            states = list(segment_states(q0, q1))
            done = len(states) // 4
            r, verdicts = check_line("test", None, LineJob(snap, (arm,), al, q0, q1, done))
            assert r.ok == all(sc.valid(q) for q in states[done:])
            assert r.ok == segment_valid(sc, q0, q1) or not all(sc.valid(q) for q in states[:done])
            assert verdicts and all(v == sc.valid(np.frombuffer(k)) for k, v in verdicts.items())
            outcomes.append(r.ok)
    finally:
        del _WORLDS["test"]
    assert True in outcomes and False in outcomes      # free lines and blocked ones among them
