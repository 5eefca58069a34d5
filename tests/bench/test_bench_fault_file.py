"""`--fault-file` on `setplan plan` and `setplan bench`: a bad file is refused before any run,
naming the file and the entry; a fault file without --execute is refused naming the flag."""
from __future__ import annotations

from setplan.bench import fault_options
from setplan.cli import main


def test_a_bad_fault_file_is_refused_before_any_run(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("faults:\n  - {name: boom, when: {after: pick}, do: explode, target: box}\n")
    out = tmp_path / "out"
    code = main(["bench", "--screws", "1", "--runs", "1", "--levels", "L0", "--domains", "original",
                 "--execute", "sim", "--fault-file", str(bad), "--out", str(out)])
    assert code == 2 and not out.exists()
    assert f"--fault-file: {bad}: fault 1 (boom): 'do' must be one of move" in capsys.readouterr().err
    code = main(["plan", "--screws", "1", "--levels", "L0", "--execute", "sim", "--fault-file", str(bad), "-q"])
    assert code == 2 and "fault 1 (boom): 'do' must be one of move" in capsys.readouterr().err


def test_a_fault_file_needs_an_executed_run(tmp_path, capsys):
    good = tmp_path / "good.yaml"
    good.write_text("faults:\n  - {when: {after: pick}, do: remove, target: box}\n")
    assert main(["plan", "--screws", "1", "--levels", "L0", "--fault-file", str(good), "-q"]) == 2
    assert f"--fault-file {good}: faults are injected into an executed run" in capsys.readouterr().err
    code = main(["bench", "--screws", "1", "--runs", "1", "--levels", "L0", "--domains", "original",
                 "--fault-file", str(good), "--out", str(tmp_path / "o")])
    assert code == 2 and "--fault-file needs --execute" in capsys.readouterr().err


def test_a_sweeps_fault_entry_is_a_kind_or_a_file():
    assert fault_options("") == {}
    assert fault_options("drop-grasp") == {"fault": "drop-grasp"}
    assert fault_options("/x/lid-off.yaml") == {"fault_file": "/x/lid-off.yaml"}
