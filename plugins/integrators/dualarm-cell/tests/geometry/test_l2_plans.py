"""Full L0 -> L1 -> L2 plans of the box assembly, N = 1..4 screws, both domains.

Every trajectory of every L2 step is re-checked densely by the independent checker (pinocchio +
coal, unpadded meshes) in the world it ran in, and against the joint limits; the JSON copy in the
plan node must be the same path. The one-arm upright placement of a box held "bottom" fails at
L2 from IK/collision alone.
"""
from __future__ import annotations

import numpy as np
import pytest
from setplan_dualarm_cell import layout as L
from setplan_dualarm_cell import operators_l2
from setplan_geometry.checker import TrajectoryChecker
from setplan_geometry.se3 import make_T, rot_z
from setplan_panda.model import arm_model

from setplan.cli import plan_once
from setplan.kernel import Kernel

CASES = [(n, opt) for opt in (True, False) for n in (1, 2, 3, 4)]
IDS = [f"{'opt' if o else 'orig'}-N{n}" for n, o in CASES]


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


@pytest.fixture(scope="module")
def checker():
    eng = operators_l2.engine(4, arm=arm_model()).engine
    return TrajectoryChecker(list(eng.mounts.values()), eng.world.objects)


@pytest.fixture(scope="module")
def plans(kernel):
    """Every (N, optimize) plan once; the engines (and their caches) are shared per N. In the
    nominal world (noise 0): the sampled worlds are tests/geometry/test_l2_network.py's."""
    out = {}
    for n, opt in CASES:
        out[(n, opt)] = plan_once(kernel, "box-assembly", {"screws": n}, opt, ["L0", "L1", "L2"], 0,
                                  cell="dualarm-cell", noise=0.0)
    return out


@pytest.fixture(scope="module")
def limits():
    kin = operators_l2.engine(1, arm=arm_model()).engine.kin
    return {a: (k.lower, k.upper) for a, k in kin.items()}


def _world(node):
    return next(o for o in node.outputs if getattr(o, "id", None) == "world")


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_plan_succeeds(plans, case):
    n, opt = case
    domain, result, report = plans[case]
    assert result.success, result.reason
    assert report is not None and report.valid, report and report.problem
    steps = result.steps_at("L2")
    assert steps and all("trajectories" in s.info for s in steps)
    screws = [s for s in steps if s.step.operator.name == "screw"]
    assert len(screws) == n


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_every_trajectory_rechecked(plans, case, checker, limits):
    n, opt = case
    _, result, _ = plans[case]
    assert result.success, result.reason
    n_traj = 0
    for node in result.steps_at("L2"):
        geo = operators_l2.skill_result(_world(node))
        assert geo is not None and geo.ok, node.label
        js = node.info["trajectories"]
        assert len(js) == len(geo.trajectories), node.label
        for t, j in zip(geo.trajectories, js):
            assert (t.arm, t.phase) == (j["arm"], j["phase"])
            assert np.allclose(np.asarray(j["q"]), t.q, atol=1e-4), f"{node.label}/{t.phase}: JSON differs"
            for k, arm in enumerate(t.moving):
                lo, hi = limits[arm]
                q = t.q[:, 7 * k:7 * k + 7]
                assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9), f"{node.label}/{t.phase}: limits"
            rep = checker.check(t.snapshot, t.moving, t.q, t.allowed, step=0.01)
            assert rep.ok, f"{node.label}/{t.phase}/{t.arm}: {rep.reason}"
            n_traj += 1
    assert n_traj >= 10


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_trajectories_continuous(plans, case):
    """Consecutive phases of one arm join up, within a step and from step to step."""
    _, result, _ = plans[case]
    last: dict[str, np.ndarray] = {}
    for node in result.steps_at("L2"):
        geo = operators_l2.skill_result(_world(node))
        for t in geo.trajectories:
            for k, arm in enumerate(t.moving):
                q = t.q[:, 7 * k:7 * k + 7]
                if arm in last:
                    assert np.allclose(last[arm], q[0], atol=1e-6), f"{node.label}/{t.phase}: jump"
                last[arm] = q[-1]


def test_one_arm_upright_placement_of_bottom_held_box_fails(plans):
    """Right arm holds the box "bottom" (hand under it): putting it down upright needs the hand
    below the box, i.e. in the table. Nothing at L2 says so; IK + collision find it."""
    model = operators_l2.engine(1, arm=arm_model())
    sk = model.engine
    s = model.initial_state()
    r = sk.pick(s, "left", "box", "top", model.grasps("left", "box", "top"))
    assert r.ok, r.reason
    r = sk.handover(r.state, "left", "right", "box", model.handover_pairs("left", "right", "box", "top"), "bottom")
    assert r.ok, r.reason
    assert r.state.held["right"] == ("box", "bottom")
    p = sk.place(r.state, "right", "box", [make_T(None, L.PLACE_XYZ), make_T(rot_z(np.pi), L.PLACE_XYZ)])
    assert not p.ok
    assert "place" in p.reason and ("collision" in p.reason or "no IK" in p.reason), p.reason
