"""Kernel.run is what `setplan plan` does: the same plan file from Python and from the CLI."""
from __future__ import annotations

import json

import pytest

from setplan import Kernel
from setplan.cli import main
from setplan.testing import check_plan_file


def _without_timings(x):
    if isinstance(x, dict):
        return {k: _without_timings(v) for k, v in x.items() if not (k.endswith("_s") or "time" in k)}
    if isinstance(x, list):
        return [_without_timings(v) for v in x]
    return x


@pytest.mark.parametrize("optimize", [True, False])
def test_run_writes_what_the_cli_writes(tmp_path, optimize):
    out = tmp_path / "cli.json"
    args = ["plan", "--screws", "2", "--levels", "L0,L1", "--seed", "3", "--json", str(out)]
    assert main(args + ([] if optimize else ["--no-optimize"])) == 0
    check_plan_file(out)                       # versioned and valid against docs/schema
    run = Kernel.discover().run("box-assembly", levels=["L0", "L1"], seed=3, optimize=optimize, screws=2)
    assert run.success and run.valid
    from_python = json.loads(json.dumps(run.to_json(), default=str))
    assert _without_timings(from_python) == _without_timings(json.loads(out.read_text()))
    assert from_python["plan"] == json.loads(out.read_text())["plan"]       # in the original ids


def test_run_defaults_to_the_clis_levels():
    run = Kernel.discover().run("box-assembly", screws=1)
    assert run.domain.levels == ["L0", "L1"]
    assert run.result.optimized and run.result.original_plan is not None


def test_the_plan_file_carries_the_optimizers_report():
    kernel = Kernel.discover()
    optimized = kernel.run("box-assembly", levels=["L0", "L1"], screws=1).to_json()
    report = optimized["extras"]["optimization"]
    assert report["changed"] and report["reformulations"]          # what was re-expressed, and why
    original = kernel.run("box-assembly", levels=["L0", "L1"], optimize=False, screws=1).to_json()
    assert "optimization" not in original["extras"]
