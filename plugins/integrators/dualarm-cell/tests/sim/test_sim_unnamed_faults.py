"""Faults nobody named, recovered from what the cell shows (docs/results/faults): a seated body
knocked off right after its seating is localized where it fell, upright, and the seating comes
back into the plan; a held body that slid in the fingers is seen where it sits in the hand and
planned with there (one executed 1-screw run each, on the session's cell); a box turned on the
table is registered from its believed pose turned (the fallback where the registration from the
believed heading fails; here it is asked directly: in this placement the first pictures may
already find it)."""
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


def test_a_box_turned_on_the_table_is_found_from_its_turned_prior(kernel, cell):
    import numpy as np
    from setplan_sim.belief import geo_of
    from setplan_sim.se3 import rot_z
    domain = kernel.compose("box-assembly", levels=["L0", "L1", "L2"], screws=1, noise=0.05, seed=1)
    ex = SimExecutor(domain, seed=1, cell=cell)
    geo = geo_of(ex.observe(domain.initial))                  # the belief: where the depth camera saw it
    try:
        T = cell.ground_truth_pose("box")
        T[:3, :3] = rot_z(np.radians(32.0)) @ T[:3, :3]
        T[:2, 3] += (0.03, 0.02)
        cell.place_object("box", T)
        est: dict = {}               # what the fallback alone finds (from the believed heading + 30 deg)
        ex.perception.turned_priors(geo, ["box"], "check", 0.10, {"box": []}, est)
        assert "box" in est, ex.report()["events"][-6:]
        assert np.linalg.norm(est["box"][:3, 3] - T[:3, 3]) < 0.01
    finally:
        cell.reset(seed=0)                  # the session's cell, as the next test expects it
