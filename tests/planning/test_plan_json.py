"""The plan JSON of a harmonized run: `plan` in the original domain's ids (what the validator
replays), `plan_optimized` in the harmonized ones; `setplan explain` and `-v` show both."""
from __future__ import annotations

from setplan import Kernel
from setplan.cli import main
from setplan.explain import explain_plan_json
from setplan.planning import StepRef, validate_plan
from setplan.testing import check_plan_file


def test_plan_is_in_original_ids_and_plan_optimized_in_harmonized_ids(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "--screws", "1", "--json", str(out), "-v"]) == 0
    printed = capsys.readouterr().out
    data = check_plan_file(out)
    assert data["optimized"] and len(data["plan"]) == len(data["plan_optimized"]) == data["plan_length"]
    original_ids = {i for s in data["plan"] for i in s["bindings"].values()}
    harmonized_ids = {i for s in data["plan_optimized"] for i in s["bindings"].values()}
    assert not any(i.startswith("∅") for i in original_ids) and any(i.startswith("∅") for i in harmonized_ids)
    original = Kernel.discover().compose("box-assembly", levels=["L0", "L1"], optimize=False, screws=1)
    assert validate_plan(original, [StepRef.from_json(s) for s in data["plan"]]).valid
    text = explain_plan_json(data)
    first = next(s for s in data["plan_optimized"] if any(i.startswith("∅") for i in s["bindings"].values()))
    held = next(i for i in first["bindings"].values() if i.startswith("∅"))
    assert "plan (original domain's ids" in text and held in text and "<-" in text
    assert "plan in the original domain's ids" in printed and held in printed


def test_an_original_run_has_no_plan_optimized(tmp_path):
    out = tmp_path / "plan.json"
    assert main(["plan", "--screws", "1", "--no-optimize", "--json", str(out)]) == 0
    data = check_plan_file(out)
    assert data["plan_optimized"] is None and data["plan"]
    assert "<-" not in explain_plan_json(data)
