"""`setplan bench` says when runs errored: a non-zero exit, and what the executor cannot take
(an unknown fault kind) refused before the first run."""
from __future__ import annotations

import pytest

from setplan.bench import _exit_status
from setplan.cli import main
from setplan.kernel import Kernel


def test_errored_or_invalid_runs_make_the_exit_status(capsys):
    ok = {"status": "success", "valid": True}
    no_plan = {"status": "no-plan: L1: gave up", "valid": ""}
    errored = {"status": "error: ValueError: sim executor: unknown fault 'earthquake'", "valid": ""}
    assert _exit_status([ok, no_plan]) == 0                 # a plan not found is a result
    assert _exit_status([ok, errored, errored]) == 1
    assert "2 of 3 runs errored; the first: error: ValueError: sim executor" in capsys.readouterr().err
    assert _exit_status([ok, {"status": "success", "valid": False}]) == 1


def test_an_unknown_fault_kind_is_refused_before_any_run(tmp_path, capsys):
    out = tmp_path / "faults"
    code = main(["bench", "--screws", "1", "--runs", "1", "--levels", "L0", "--domains", "original",
                 "--execute", "sim", "--faults", "move-object,earthquake", "--out", str(out)])
    assert code == 2 and not out.exists()
    err = capsys.readouterr().err
    assert "--faults: sim executor: unknown fault 'earthquake'; its fault kinds: move-object" in err


def test_executors_declare_what_they_refuse():
    kernel = Kernel.discover()
    kernel.check_executor("sim", fault="drop-grasp", record="run.mp4")
    with pytest.raises(ValueError, match=r"cannot record to x\.txt: a recording is a \.gif or \.mp4 file"):
        kernel.check_executor("sim", record="x.txt")
    with pytest.raises(KeyError, match="no executor 'nope'; installed executors: sim"):
        kernel.check_executor("nope")
