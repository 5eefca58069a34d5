"""Faults nobody named, recovered from what the cell shows (docs/results/faults): a seated body
knocked off right after its seating is localized where it fell, upright, and the seating comes
back into the plan; a held body that slid in the fingers is seen where it sits in the hand and
planned with there. One executed 1-screw run each, on the session's cell."""
import pytest
from setplan_sim.executor import SimExecutor

from setplan import Kernel
from setplan.planning import plan


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


def _run(kernel, cell, tmp_path, fault: str, seed: int = 0):
    domain = kernel.compose("box-assembly", levels=["L0", "L1", "L2"], screws=1, noise=0.05, seed=seed)
    path = tmp_path / "faults.yaml"
    path.write_text(f"faults:\n  - {fault}\n")
    ex = SimExecutor(domain, seed=seed, cell=cell, fault_file=str(path))
    ex.start()
    result = plan(domain, executor=ex)
    return result, ex, ex.report()


def test_a_lid_knocked_off_after_its_assembly_is_assembled_again(kernel, cell, tmp_path):
    result, ex, rep = _run(kernel, cell, tmp_path, "{when: {after: assemble}, do: detach, from: seat, target: lid}")
    f = rep["faults"][0]
    assert f["injected"] and f["detected"] and f["recovered"], (result.reason, rep["events"][-8:])
    assert result.status == "success" and rep["goal_in_sim"] is True
    assert [s["skill"] for s in rep["steps"] if s["ok"]].count("assemble") == 2
    assert rep["max_step_retries"] <= 3


def test_a_box_that_slid_in_the_hand_is_planned_with_where_it_sits(kernel, cell, tmp_path):
    result, ex, rep = _run(kernel, cell, tmp_path, "{when: {after: assemble}, do: shift-in-hand, target: box, "
                                                   "shift_m: [0.015, 0.0, 0.0]}")
    f = rep["faults"][0]
    assert f["injected"] and f["detected"] and f["recovered"], (result.reason, rep["events"][-8:])
    assert result.status == "success" and rep["goal_in_sim"] is True
    (fix,) = ex.held.corrections
    assert fix["object"] == "box" and 12 <= fix["moved_mm"] <= 18, fix
    assert rep["max_step_retries"] <= 3
