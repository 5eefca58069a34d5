"""The fixture cell: its skills stay in its domains, the same product plans through L2 in it
(every trajectory re-checked by the engine's independent checker) and executes in SAPIEN."""
from __future__ import annotations

import os

import numpy as np
import pytest
from setplan_geometry.checker import TrajectoryChecker
from setplan_geometry.twin import describe, skill_result

from setplan.cli import plan_once
from setplan.kernel import Kernel

CELL = "fixture-cell"


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


def _names(domain) -> set[str]:
    return {op.name for op in domain.operators}


def test_each_cell_has_only_its_own_skills_and_rules(kernel):
    mine = kernel.compose("box-assembly", cell=CELL, levels=["L1"], screws=1, optimize=False)
    assert {"clamp", "unclamp", "mount_lid"} <= _names(mine) and "assemble" not in _names(mine)
    rules = {r for op in mine.operators for r in getattr(op, "rules", [])}
    assert "screws go into the box once its lid is on" in rules
    if "dualarm-cell" in kernel.cells():
        other = kernel.compose("box-assembly", cell="dualarm-cell", levels=["L1"], screws=1, optimize=False)
        assert not {"clamp", "unclamp", "mount_lid"} & _names(other)
        assert "screws go into the box once its lid is on" not in {r for op in other.operators
                                                                    for r in getattr(op, "rules", [])}


@pytest.mark.parametrize("optimize", [True, False], ids=["optimized", "original"])
def test_plans_through_l2_and_every_trajectory_rechecks(kernel, optimize):
    domain, result, report = plan_once(kernel, "box-assembly", {"screws": 2}, optimize, ["L0", "L1", "L2"], 0,
                                       cell=CELL)
    assert result.success, result.reason
    assert report is not None and report.valid, report and report.problem
    steps = result.steps_at("L2")
    names = [s.step.operator.name for s in steps]
    assert names.count("screw") == 2 and "clamp" in names and "mount_lid" in names
    world = (domain.original or domain).initial["world"]
    eng = world["geo"].model.engine
    checker = TrajectoryChecker(list(eng.mounts.values()), eng.world.objects)
    n = 0
    for node in steps:
        out = next(o for o in node.outputs if getattr(o, "id", None) == "world")
        geo = skill_result(out)
        assert geo is not None and geo.ok, node.label
        for t in geo.trajectories:
            rep = checker.check(t.snapshot, t.moving, t.q, t.allowed, step=0.01)
            assert rep.ok, f"{node.label}/{t.phase}: {rep.reason}"
            n += 1
    assert n > 30
    scene = describe(world)
    assert [a["name"] for a in scene["arms"]] == ["arm"]
    assert {"box", "lid", "fixture", "table"} <= {o["name"] for o in scene["objects"]}


def test_harmonized_plan_is_shorter(kernel):
    lengths = {}
    for optimize in (True, False):
        _, result, _ = plan_once(kernel, "box-assembly", {"screws": 2}, optimize, ["L0", "L1"], 0, cell=CELL)
        lengths[optimize] = result.plan_length
    assert lengths[True] < lengths[False]


def test_executes_in_sapien_and_reaches_the_goal(kernel):
    os.environ.setdefault("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.json")
    from setplan.planning import plan
    domain = kernel.compose("box-assembly", cell=CELL, levels=["L0", "L1", "L2"], screws=1, noise=0.05, seed=0)
    ex = kernel.executor("sim", domain, seed=0, noise=0.05)
    result = plan(domain, executor=ex)
    assert result.success, result.reason
    assert ex.report()["goal_in_sim"] is True
    goal = ex.report()["goal_check"]           # judged on the simulator's own poses
    assert goal["lid_on_box"] and goal["screws_in_box"] == 1, goal
    T_box = ex.cell.ground_truth_pose("box")
    tip = ex.cell.part_end("screw_0", -1)
    assert np.linalg.norm(np.linalg.inv(T_box)[:3, :3] @ (tip - T_box[:3, 3])
                          - (np.asarray(domain.initial["world"]["geo"].model.holes[0]) - [0, 0, 0.018])) < 2e-3


def test_plans_through_l2_with_the_ur5_as_its_arm(kernel):
    """The cell's arm is a parameter: a 6-joint UR5 plans the same product through L2, every
    trajectory valid (the plan's validation re-checks them)."""
    pytest.importorskip("setplan_ur5")
    domain, result, report = plan_once(kernel, "box-assembly", {"screws": 1, "arm": "ur5"}, True,
                                       ["L0", "L1", "L2"], 0, cell=CELL)
    assert result.success, result.reason
    assert report is not None and report.valid, report and report.problem
    eng = (domain.original or domain).initial["world"]["geo"].model.engine
    assert eng.mounts["arm"].spec.model == "ur5" and len(eng.kin["arm"].q_ready) == 6
    assert [s.step.operator.name for s in result.steps_at("L2")].count("screw") == 1
