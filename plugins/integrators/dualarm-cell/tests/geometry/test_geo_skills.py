"""L2 skills on the default layout, every trajectory re-checked by the independent checker."""
from __future__ import annotations

import numpy as np
import pytest

from setplan_dualarm_cell import layout as L
from setplan_dualarm_cell.geometry.checker import TrajectoryChecker
from setplan_dualarm_cell.geometry.collision import CollisionWorld, WorldSnapshot
from setplan_dualarm_cell.geometry.motion import plan
from setplan_dualarm_cell.geometry.skills import GeoSkills, SkillResult, T_from_pose, initial_state
from setplan_panda.kinematics import Q_READY, make_T


@pytest.fixture(scope="session")
def sk() -> GeoSkills:
    return GeoSkills(n_screws=4, seed=0)


@pytest.fixture(scope="session")
def checker() -> TrajectoryChecker:
    return TrajectoryChecker()


@pytest.fixture(scope="session")
def flow(sk):
    """pick (left, top) -> handover (right takes bottom) -> assemble -> screwdriver -> 2 screws."""
    s0 = initial_state(4)
    out: dict[str, SkillResult] = {}
    out["pick"] = sk.pick(s0, "left", "box", "top")
    assert out["pick"].ok, out["pick"].reason
    out["handover"] = sk.handover(out["pick"].state, "left", "right", "box")
    assert out["handover"].ok, out["handover"].reason
    out["assemble"] = sk.assemble(out["handover"].state, "right", "box", "lid")
    assert out["assemble"].ok, out["assemble"].reason
    out["pick_sd"] = sk.pick(out["assemble"].state, "left", "screwdriver", "top")
    assert out["pick_sd"].ok, out["pick_sd"].reason
    s = out["pick_sd"].state
    for i in range(2):
        out[f"pick_screw{i}"] = sk.pick_screw(s, "left", f"screw_{i}")
        assert out[f"pick_screw{i}"].ok, out[f"pick_screw{i}"].reason
        out[f"screw{i}"] = sk.screw(out[f"pick_screw{i}"].state, "left", "right", f"screw_{i}", i)
        assert out[f"screw{i}"].ok, out[f"screw{i}"].reason
        s = out[f"screw{i}"].state
    return out


def _check_all(checker, results):
    n = 0
    for name, r in results.items():
        for t in r.trajectories:
            assert t.q.ndim == 2 and t.q.shape[1] == 7 * len(t.moving)
            rep = checker.check(t.snapshot, t.moving, t.q, t.allowed, step=0.01)
            assert rep.ok, f"{name}/{t.phase}/{t.arm}: {rep.reason}"
            n += rep.n_configs
    return n


def test_sequence_succeeds(flow):
    s = flow["screw1"].state
    assert s.held["right"] == ("box", "bottom") and s.held["left"][0] == "screwdriver"
    assert s.attached["lid"][0] == "box"
    assert s.attached["screw_0"][0] == "box" and s.attached["screw_1"][0] == "box"
    phases = [t.phase for t in flow["handover"].trajectories]
    assert phases == ["give", "take_approach", "take", "release"]
    assert [t.phase for t in flow["pick"].trajectories] == ["approach", "grasp", "lift"]


def test_all_trajectories_collision_free_when_rechecked(flow, checker):
    assert _check_all(checker, flow) > 100


def test_trajectories_continuous_between_phases(flow):
    for r in flow.values():
        for a, b in zip(r.trajectories[:-1], r.trajectories[1:]):
            if a.arm == b.arm:
                assert np.allclose(a.q[-1], b.q[0], atol=1e-6)


def test_screw_ends_in_hole(flow, sk):
    s = flow["screw0"].state
    T_box = T_from_pose(s.object_pose["box"])
    T_screw = T_from_pose(s.object_pose["screw_0"])
    hole = T_box @ np.r_[sk.holes.positions[0], 1.0]
    top = T_screw[:3, 3] + T_screw[:3, 2] * L.SCREW_SIZE[2] / 2          # screw head flush with the lid
    assert np.linalg.norm(top - hole[:3]) < 1e-3


def test_lid_follows_box(flow):
    s = flow["assemble"].state
    d = np.array(s.object_pose["box"][0]) - np.array(s.object_pose["lid"][0])
    assert np.linalg.norm(d) == pytest.approx(L.BOX_SIZE[2] / 2 + L.LID_SIZE[2] / 2, abs=1e-6)


def test_place_top_succeeds_and_is_clean(flow, sk, checker):
    r = sk.place(flow["pick"].state, "left", "box", (*L.PLACE_XYZ, 0.0))
    assert r.ok, r.reason
    assert r.state.held["left"] is None
    assert np.allclose(r.state.object_pose["box"][0], L.PLACE_XYZ, atol=1e-4)
    _check_all(checker, {"place": r})


def test_place_bottom_upright_fails_geometrically(flow, sk):
    s = flow["handover"].state
    assert s.held["right"] == ("box", "bottom")
    for xyz_yaw in ((0.45, -0.12, L.PLACE_XYZ[2], 0.0), (0.55, 0.05, L.PLACE_XYZ[2], np.pi / 2)):
        r = sk.place(s, "right", "box", xyz_yaw)
        assert not r.ok
        assert "place" in r.reason and "right" in r.reason and "table" in r.reason   # the hand/wrist hits the table
        assert r.state is s and not r.trajectories


def test_pick_bottom_from_table_fails(sk):
    r = sk.pick(initial_state(4), "left", "box", "bottom")
    assert not r.ok and "grasp" in r.reason


def test_infeasible_reports_not_raises(sk):
    s = initial_state(4)
    assert not sk.place(s, "left", "box", (0.4, 0.2, 0.225, 0.0)).ok          # not held
    assert not sk.handover(s, "left", "right", "box").ok
    assert not sk.screw(s, "left", "right", "screw_0", 0).ok
    assert not sk.pick(s, "left", "box", "sideways").ok


def test_cache_hits_on_repeated_query(sk):
    s = initial_state(4)
    r1 = sk.pick(s, "right", "lid", "top")
    before = sk.cache.stats()
    r2 = sk.pick(s, "right", "lid", "top")
    after = sk.cache.stats()
    assert r1.ok == r2.ok and r1.reason == r2.reason
    assert after["ik"]["hits"] > before["ik"]["hits"]
    assert after["ik"]["misses"] == before["ik"]["misses"]
    assert after["motion"]["misses"] == before["motion"]["misses"]


def test_localize_view(sk, checker):
    r = sk.localize_view(initial_state(4), "left", "box")
    assert r.ok, r.reason
    T = sk.tcp(r.state, "left")
    assert T[2, 2] < -0.999 and T[2, 3] > 0.4
    _check_all(checker, {"view": r})


def test_rrt_around_obstacle_is_verified(sk, checker):
    """A blocked straight line: RRTConnect must go around the other arm; the checker agrees."""
    s = initial_state(4)
    snap = sk.snapshot(s)
    q_goal = Q_READY + np.array([-1.3, 0.5, 0.0, 0.6, 0.0, -0.3, 0.0])
    sc = sk.world.scene(snap, ["left"])
    if not sc.valid(q_goal):
        pytest.fail("goal should be valid")
    r = plan(sc, Q_READY, q_goal, 5.0, seed=3)
    assert r.ok, r.reason
    assert checker.check(snap, ("left",), r.path, (), step=0.01).ok


def test_checker_detects_collision(checker, sk):
    s = initial_state(4)
    snap = sk.snapshot(s)
    q_bad = sk.ik["left"].solve(make_T(np.diag([1.0, -1.0, -1.0]), (0.45, 0.30, 0.15)))   # hand in the table
    assert q_bad is not None
    assert not sk.world.scene(snap, ["left"]).valid(q_bad)
    assert not checker.check(snap, ("left",), np.stack([Q_READY, q_bad]), (), step=0.02).ok


def test_dual_scene_14dof(sk):
    snap = sk.snapshot(initial_state(4))
    sc = sk.world.scene(snap, ["left", "right"])
    q = np.concatenate([Q_READY, Q_READY])
    assert sc.valid(q)
    r = plan(sc, q, q + 0.2, 3.0)
    assert r.ok and r.path.shape[1] == 14
