"""Executed sweeps: the columns of what the executor judged in the world (fault, recovery,
goal in the cell, retries), read from the execution report."""
from types import SimpleNamespace

from setplan.bench import _execution_fields, _key, _parse, run_columns


def test_executed_sweeps_add_the_world_columns():
    plain = run_columns(["L0", "L1"])
    executed = run_columns(["L0", "L1"], execute=True)
    assert "goal_in_sim" not in plain
    for col in ("fault", "injected_at", "recovered", "goal_in_sim", "max_step_retries", "execution_time_s"):
        assert col in executed
    assert executed[-3:] == ["execution_time_s", "valid", "status"]


def test_the_fields_come_from_the_execution_report():
    ex = {"goal_in_sim": False, "max_step_retries": 2,
          "faults": [{"kind": "drop-grasp", "step": "pick(arm=left, object=box)", "detected": True,
                      "recovered": False}]}
    row = _execution_fields(SimpleNamespace(extras={"execution": ex}))
    assert row == {"fault": "drop-grasp", "injected_at": "pick(arm=left, object=box)", "recovered": False,
                   "goal_in_sim": False, "max_step_retries": 2}
    assert _execution_fields(SimpleNamespace(extras={}))["goal_in_sim"] == ""


def test_runs_with_different_faults_are_different_runs():
    a = {"parts": "3", "screws": "1", "domain": "optimized", "seed": "0", "fault": "drop-grasp",
         "goal_in_sim": "True", "recovered": "", "max_step_retries": "1", "injected_at": "pick(...)"}
    b = dict(a, fault="lose-screw")
    assert _key(a) != _key(b)
    parsed = _parse(a)
    assert parsed["goal_in_sim"] is True and parsed["recovered"] is None and parsed["max_step_retries"] == 1
