"""A plan's validation checks the geometric level's stored trajectories instead of planning
them again (recheck.py): sound ones pass, a corrupted one is rejected with the reason, and a
whole plan validates without a single new motion query."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from setplan_geometry.arms import ArmMount, arm_from, arm_models
from setplan_geometry.engine import GeoEngine
from setplan_geometry.recheck import recheck
from setplan_geometry.se3 import make_T
from setplan_geometry.state import SkillResult
from setplan_geometry.world import ObjectSpec

from setplan.kernel import Kernel
from setplan.planning.validator import validate_plan

BOX = (0.10, 0.06, 0.05)


class Grasp:
    """A top-down grasp across the box's y side (tool z down, fingers along y)."""

    def __init__(self, yaw: float) -> None:
        c, s = np.cos(yaw), np.sin(yaw)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag([-1.0, 1.0, -1.0])
        self.T_obj_tcp, self.finger, self.label = make_T(R, (0.0, 0.0, 0.01)), BOX[1] / 2, f"top/{yaw:.1f}"


@pytest.fixture(scope="module")
def picked():
    """The engine's own world (two arms, a table, a box) and a pick planned in it."""
    services = {n: i.value for n, i in Kernel.discover().registered("service").items()}
    if not arm_models(services):
        pytest.skip("no arm model installed")
    spec = arm_from(services, arm_models(services)[0])
    mounts = [ArmMount("a", spec, make_T(None, (0.0, 0.3, 0.0))), ArmMount("b", spec, make_T(None, (0.0, -0.3, 0.0)))]
    eng = GeoEngine(mounts, {"table": ObjectSpec("table", (0.5, 0.9, 0.2)), "box": ObjectSpec("box", BOX)},
                    supports=("table",))
    s0 = eng.ready_state({"table": make_T(None, (0.55, 0.0, 0.10)), "box": make_T(None, (0.45, 0.20, 0.225))})
    r = eng.pick(s0, "a", "box", "top", [Grasp(0.0), Grasp(np.pi)])
    assert r.ok, r.reason
    return eng, s0, r


def _with_path(r: SkillResult, i: int, q: np.ndarray) -> SkillResult:
    trajs = list(r.trajectories)
    trajs[i] = replace(trajs[i], q=q)
    return replace(r, trajectories=trajs)


def test_a_planned_skill_passes(picked):
    eng, s0, r = picked
    assert recheck(eng, s0, r) == ""


def test_a_trajectory_through_the_table_is_rejected(picked):
    eng, s0, r = picked
    q = np.array(r.trajectories[0].q, float)
    bent = np.vstack([q[:1], q[:1] + np.array([0.0, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0]), q[1:]])   # shoulder down
    assert "collides" in recheck(eng, s0, _with_path(r, 0, bent))


def test_a_jump_between_trajectories_is_rejected(picked):
    eng, s0, r = picked
    q = np.array(r.trajectories[1].q, float) + 0.05
    assert "not continuous" in recheck(eng, s0, _with_path(r, 1, q))


def test_an_end_state_the_trajectories_do_not_reach_is_rejected(picked):
    eng, s0, r = picked
    arm_q = dict(r.state.arm_q, a=tuple(v + 0.1 for v in r.state.arm_q["a"]))
    assert "end state" in recheck(eng, s0, replace(r, state=replace(r.state, arm_q=arm_q)))


@pytest.fixture(scope="module")
def planned():
    run = Kernel.discover().run("box-assembly", levels=["L0", "L1", "L2"], optimize=False, seed=0, screws=1)
    assert run.success and run.valid, run.result.reason
    return run


def test_validation_plans_no_motion_again(planned):
    eng = planned.domain.initial.get("world")["geo"].model.engine
    misses = dict(eng.cache.misses)
    report = validate_plan(planned.domain, planned.result.plan)
    assert report.valid, report.problem
    assert eng.cache.misses == misses       # no IK solution, no motion computed again


def test_validation_rejects_a_corrupted_stored_trajectory(planned):
    eng = planned.domain.initial.get("world")["geo"].model.engine
    kept = dict(eng.skill_runs)
    for key, (geo, choice) in kept.items():        # every stored motion shifted off its start
        i = next((i for i, t in enumerate(geo.trajectories) if len(t.q) > 1), None)
        if i is not None:
            q = np.array(geo.trajectories[i].q, float)
            q[1:] += 0.3
            eng.skill_runs[key] = (_with_path(geo, i, q), choice)
    try:
        report = validate_plan(planned.domain, planned.result.plan)
    finally:
        eng.skill_runs.update(kept)
    assert not report.valid and "planned trajectories do not hold" in report.problem
    assert validate_plan(planned.domain, planned.result.plan).valid
