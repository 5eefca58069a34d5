"""Fault files in the dual-arm cell: a bad target is refused naming the entry; a spoiled depth
picture is sensed; a body gone, off the table or tipped is named as the reason the goal cannot
be reached, and a run with such a fault ends `failed` at once (no retry budget spent)."""
import numpy as np
import pytest
from setplan_sim.executor import SimExecutor
from setplan_sim.fault_world import table_top

from setplan import Kernel
from setplan.planning import plan


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


def _domain(kernel, seed=0):
    return kernel.compose("box-assembly", levels=["L0", "L1", "L2"], screws=1, noise=0.05, seed=seed)


def _file(tmp_path, text: str) -> str:
    path = tmp_path / "faults.yaml"
    path.write_text(text)
    return str(path)


def test_a_target_the_cell_does_not_have_is_refused_naming_the_entry(kernel, cell, tmp_path):
    path = _file(tmp_path, "faults:\n  - {name: x, when: {after: pick}, do: remove, target: anvil}\n")
    with pytest.raises(ValueError, match=r"faults.yaml: fault 1 \(x\): no object 'anvil' in this cell"):
        SimExecutor(_domain(kernel), cell=cell, fault_file=path)
    path = _file(tmp_path, "faults:\n  - {when: {after: pick}, do: remove, target: {kind: anvils}}\n")
    with pytest.raises(ValueError, match=r"fault 1: no objects of kind 'anvils' in this cell; its kinds: movable"):
        SimExecutor(_domain(kernel), cell=cell, fault_file=path)


def test_the_named_kinds_keep_their_names(kernel, cell):
    ex = SimExecutor(_domain(kernel), cell=cell, fault="lose-screw")
    assert ex.fault.spec.action == "detach" and ex.report()["faults"][0]["kind"] == "lose-screw"


def test_an_empty_depth_picture_is_sensed_and_taken_again(kernel, cell, tmp_path):
    domain = _domain(kernel)
    path = _file(tmp_path, "faults:\n  - {when: {picture: 1}, do: spoil-camera, mode: empty}\n")
    ex = SimExecutor(domain, seed=0, cell=cell, fault_file=path)
    ex.observe(domain.initial)
    rep = ex.report()
    f = rep["faults"][0]
    assert f["injected"] and f["detected"], rep["events"]
    assert {r["object"] for r in rep["localization"]} == {"box", "lid", "screwdriver", "magazine"}
    ex2 = SimExecutor(domain, seed=0, cell=cell)                 # the next run gets the cameras back
    assert len(ex2.cell.render_static().points) > 1000


def test_a_removed_body_ends_the_run_failed_at_once(kernel, cell, tmp_path):
    domain = _domain(kernel)
    path = _file(tmp_path, "faults:\n  - {when: {after: localize}, do: remove, target: box}\n")
    ex = SimExecutor(domain, seed=0, cell=cell, fault_file=path)
    result = plan(domain, executor=ex)
    rep = ex.report()
    assert result.status == "failed" and "box is gone" in result.reason, result.reason
    assert rep["faults"][0]["injected"] and rep["goal_in_sim"] is False
    assert rep["max_step_retries"] <= 3 and result.extras["retries"]["failed_executions"] <= 3


def test_what_cannot_be_used_is_named(kernel, cell):
    ex = SimExecutor(_domain(kernel), seed=0, cell=cell)
    judge = ex.reachability
    try:
        _judged(cell, judge)
    finally:
        cell.reset(seed=0)                  # the session's cell, as the next test expects it


def _judged(cell, judge):
    assert judge.why_unreachable("box") == ""                     # where it stands: usable
    T = cell.ground_truth_pose("screwdriver")
    T[:3, :3] = T[:3, :3] @ np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])     # onto its side
    T[2, 3] = table_top(cell)[2] + cell.specs["screwdriver"].size[1] / 2 + 0.002
    cell.place_object("screwdriver", T, settle=0.5)
    assert "screwdriver lies tipped over" in judge.why_unreachable("screwdriver")
    T = cell.ground_truth_pose("box")
    T[:3, 3] = (0.55, 0.58, 0.03)                                  # on the ground beside the table
    cell.place_object("box", T)
    why = judge.why_unreachable("box")
    assert "box is off the table" in why or "box is out of every arm's reach" in why, why
    T[:3, 3] = (5.55, 5.0, 0.03)                                   # out of every view
    cell.place_object("box", T)
    assert judge.why_unreachable("box") == "box is gone: the depth camera sees it nowhere in the cell"


def test_a_run_without_a_plan_asks_the_cell_why(kernel, cell):
    """Where re-planning from what the cell shows finds no plan, the planner asks the executor
    (`why_unreachable`): the cell names the body that is gone; where all is usable, nothing."""
    domain = _domain(kernel)
    ex = SimExecutor(domain, seed=0, cell=cell)
    try:
        assert ex.why_unreachable(domain.initial) == ""
        T = cell.ground_truth_pose("box")
        T[:3, 3] = (5.55, 5.0, 0.03)                               # out of every view
        cell.place_object("box", T)
        assert ex.why_unreachable(domain.initial) == "box is gone: the depth camera sees it nowhere in the cell"
    finally:
        cell.reset(seed=0)
