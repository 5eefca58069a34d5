"""The cell's geometric operators on the default layout, every trajectory re-checked by the
geometry engine's independent checker."""
from __future__ import annotations

import numpy as np
import pytest
from setplan_dualarm_cell import layout as L
from setplan_dualarm_cell.geo_ops import DualArmGeometry
from setplan_geometry.checker import TrajectoryChecker
from setplan_geometry.se3 import T_from_pose, make_T, rot_z
from setplan_geometry.state import SkillResult
from setplan_panda.model import arm_model


class Cell:
    """The cell's operators called by name, as the skills' twins would call them."""

    def __init__(self, n: int) -> None:
        self.model = DualArmGeometry(n, (), arm_model())
        self.engine, self.holes = self.model.engine, self.model.holes

    def pick(self, s, arm, obj, mode):
        screws = [o for o in s.object_pose if o.startswith("screw_")]
        return self.engine.pick(s, arm, obj, mode, self.model.grasps(arm, obj, mode), support=screws)

    def place(self, s, arm, obj, xyz_yaw):
        x, y, z, yaw = xyz_yaw
        return self.engine.place(s, arm, obj, [make_T(np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0],
                                                                  [0, 0, 1.0]]), (x, y, z)) for a in (yaw, yaw + np.pi)])

    def call(self, skill, s, **b):
        return self.model.run(skill, {k: _Inst(v) for k, v in b.items()}, None, s)


class _Inst(dict):
    """A stand-in binding instance: its id and roles."""

    def __init__(self, v) -> None:
        ident, roles = (v, {}) if isinstance(v, str) else v
        super().__init__(roles)
        self.id = ident


@pytest.fixture(scope="session")
def sk() -> Cell:
    return Cell(4)


def initial_state(n: int = 4):
    return DualArmGeometry(n, (), arm_model()).initial_state() if n != 4 else _S0[0]


@pytest.fixture(scope="session")
def checker(sk) -> TrajectoryChecker:
    return TrajectoryChecker(list(sk.engine.mounts.values()), sk.engine.world.objects)


_S0 = [DualArmGeometry(4, (), arm_model()).initial_state()]
Q_READY = np.asarray(_S0[0].arm_q["left"])


@pytest.fixture(scope="session")
def flow(sk):
    """pick (left, top) -> handover (right takes bottom) -> assemble -> screwdriver -> 2 screws."""
    s0 = initial_state(4)
    out: dict[str, SkillResult] = {}
    out["pick"] = sk.pick(s0, "left", "box", "top")
    assert out["pick"].ok, out["pick"].reason
    out["handover"] = sk.call("handover", out["pick"].state, giver=("left", {"holds": [_Inst("box")]}), taker="right")
    assert out["handover"].ok, out["handover"].reason
    out["assemble"] = sk.call("assemble", out["handover"].state, arm=("right", {"holds": [_Inst("box")]}), lid="lid")
    assert out["assemble"].ok, out["assemble"].reason
    out["pick_sd"] = sk.pick(out["assemble"].state, "left", "screwdriver", "top")
    assert out["pick_sd"].ok, out["pick_sd"].reason
    s = out["pick_sd"].state
    for i in range(2):
        out[f"pick_screw{i}"] = sk.call("pick_screw", s, arm="left", screw=f"screw_{i + 1:02d}")
        assert out[f"pick_screw{i}"].ok, out[f"pick_screw{i}"].reason
        out[f"screw{i}"] = sk.call("screw", out[f"pick_screw{i}"].state, driver="left", holder="right",
                                   screw=(f"screw_{i + 1:02d}", {"hole": i + 1}))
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
    assert not sk.call("handover", s, giver=("left", {"holds": [_Inst("box")]}), taker="right").ok
    assert not sk.call("screw", s, driver="left", holder="right", screw=("screw_01", {"hole": 1})).ok
    assert not sk.pick(s, "left", "box", "sideways").ok


def test_cache_hits_on_repeated_query(sk):
    s = initial_state(4)
    r1 = sk.pick(s, "right", "lid", "top")
    before = sk.engine.cache.stats()
    r2 = sk.pick(s, "right", "lid", "top")
    after = sk.engine.cache.stats()
    assert r1.ok == r2.ok and r1.reason == r2.reason
    assert after["ik"]["hits"] > before["ik"]["hits"]
    assert after["ik"]["misses"] == before["ik"]["misses"]
    assert after["motion"]["misses"] == before["motion"]["misses"]


def test_localize_view(sk, checker):
    r = sk.call("localize", initial_state(4), camera=("cam", {"mounted_on": "left"}), target="box")
    assert r.ok, r.reason
    assert r.trajectories[0].events[0] == {"kind": "localize", "when": "before", "object": "box", "arm": "left"}
    T = sk.engine.tcp(r.state, "left")
    assert T[2, 2] < -0.999 and T[2, 3] > 0.4
    _check_all(checker, {"view": r})


def _postures_in_the_way(sk, states, arm: str, blocks, seed: int, tries: int, same_tcp: bool = False,
                         wanted: int = 1) -> list:
    """Collision-free postures of `arm` in each of `states` - other IK solutions of its tcp
    pose where `same_tcp` (a 7-DoF elbow can stand anywhere on a circle), else joints drawn
    around its own - for which `blocks(state)` holds."""
    eng, rng, kin = sk.engine, np.random.default_rng(seed), sk.engine.kin[arm]
    out = []
    for base in states:
        q0, T = np.asarray(base.arm_q[arm]), eng.tcp(base, arm)
        for _ in range(tries):
            if same_tcp:
                q = eng.ik[arm].solve(T, seeds=[q0 + rng.normal(0, 0.8, 7)], restarts=0)
            else:
                q = np.clip(q0 + rng.normal(0, 0.6, 7), kin.lower, kin.upper)
            if q is None:
                continue
            s = eng.with_arm(base, arm, q)
            if eng.scene(s, [arm])[0].valid(q) and blocks(s):
                out.append(s)
                if len(out) >= wanted:
                    return out
    return out


def _placement_blocked_by_right(sk, obj: str, targets):
    """Whether, in a state, the left arm places `obj` at none of `targets` with the right arm
    where it stands, and the right arm is what is in the way."""
    from collections import Counter

    def blocks(s) -> bool:
        in_the_way: set[str] = set()
        return sk.engine._place_once(s, "left", obj, targets, (), (), Counter(), in_the_way) is None \
            and in_the_way == {"right"}
    return blocks


def _yawed(xyz, yaws):
    return [make_T(rot_z(a), xyz) for a in yaws]


def test_the_arm_that_handed_the_box_back_steps_aside_for_its_placement(flow, sk, checker):
    """Some postures the right arm ends a handover in - at the tcp pose where its retreat
    ended, as in the 60-screw run that failed - block the left arm's placement of the box
    (link 6 against the right hand); the cell's place then moves the right arm to its ready
    posture first, and the placement's trajectories re-check clean."""
    eng = sk.engine
    handed_back = []
    for k in range(8):
        eng.choice = ("handover", k)
        try:
            back = sk.call("handover", flow["assemble"].state, giver=("right", {"holds": [_Inst("box")]}), taker="left")
        finally:
            eng.choice = None
        if back.ok:
            handed_back.append(back.state)
    targets = _yawed((*L.PLACE_XY, L.TABLE_TOP + eng.world.objects["box"].size[2] / 2), (0.0, np.pi))
    blocked = _postures_in_the_way(sk, handed_back, "right", _placement_blocked_by_right(sk, "box", targets),
                                   seed=0, tries=12, same_tcp=True, wanted=2)
    assert blocked, "no blocking posture found among the handover choices"
    for s in blocked:
        r = sk.call("place", s, arm=("left", {"holds": [_Inst("box")]}))
        assert r.ok, r.reason
        assert "right stepped aside" in r.reason
        assert (r.trajectories[0].arm, r.trajectories[0].phase) == ("right", "aside")
        assert np.allclose(r.state.object_pose["box"][0], (*L.PLACE_XY, L.PLACE_XYZ[2]), atol=1e-4)
        _check_all(checker, {"place": r})


def test_the_holder_steps_aside_with_the_box_for_the_screwdriver_to_go_back(flow, sk, checker):
    """After the last screw the right arm still holds the box; where its posture blocks the
    screwdriver's way back (as in the optimized domain's seed 40 at 5 screws: the descent to
    the tool's place ran into the right arm's link 5), it moves to its ready posture with the
    box, which stays held."""
    p = sk.model.nominal["screwdriver"]
    targets = _yawed(p.xyz, (p.yaw, p.yaw + np.pi))
    blocked = _postures_in_the_way(sk, [flow["screw1"].state], "right",
                                   _placement_blocked_by_right(sk, "screwdriver", targets), seed=1, tries=300)
    assert blocked, "no blocking posture of the holder found"
    s = blocked[0]
    r = sk.call("place_tool", s, arm=("left", {"tool": [_Inst("screwdriver")]}))
    assert r.ok, r.reason
    assert "right stepped aside" in r.reason
    aside = r.trajectories[0]
    assert (aside.arm, aside.phase, aside.attached) == ("right", "aside", "box")
    assert r.state.held["right"] == ("box", "bottom") and r.state.held["left"] is None
    assert np.allclose(r.state.arm_q["right"], sk.engine.kin["right"].q_ready)
    _check_all(checker, {"place_tool": r})
    # an arm holding what the object is put onto does not move
    onto = sk.engine.place(s, "left", "screwdriver", targets, support=("box",))
    assert not onto.ok and "aside" not in onto.reason


def test_the_driver_steps_aside_where_it_blocks_every_screwing_pose(flow, sk, checker):
    """The screwdriver's arm, a screw on the bit, in postures where the box cannot be
    presented at any screwing pose (the optimized domain's seed 41: box and lid against the
    left arm): the driver moves to its ready posture with the tool first, then the holder
    presents and the screw goes in."""
    from collections import Counter

    def blocks(s) -> bool:
        in_the_way: set[str] = set()
        return sk.model._present_and_drive(s, "left", "right", "screw_0", "box", 0, (), Counter(),
                                           in_the_way) is None and "left" in in_the_way
    blocked = _postures_in_the_way(sk, [flow["pick_screw0"].state], "left", blocks, seed=2, tries=400)
    assert blocked, "no blocking posture of the driver found"
    r = sk.call("screw", blocked[0], driver="left", holder="right", screw=("screw_01", {"hole": 1}))
    assert r.ok, r.reason
    assert "left stepped aside" in r.reason
    assert [(t.arm, t.phase) for t in r.trajectories[:2]] == [("left", "aside"), ("right", "present")]
    assert r.state.attached["screw_0"][0] == "box"
    _check_all(checker, {"screw": r})
