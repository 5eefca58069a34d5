"""One noise-free 1-screw plan through L2 and its export, shared by the exporter's tests."""
from __future__ import annotations

import json
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def clean_plan(tmp_path_factory) -> Path:
    """A plan file of the showcase, 1 screw, L0-L2, planned without placement noise."""
    from setplan import Kernel
    from setplan.plan_file import write_plan_json
    kernel = Kernel.discover()
    run = kernel.run("box-assembly", levels=["L0", "L1", "L2"], noise=0.0, seed=0, screws=1)
    assert run.success, run.result.reason
    return write_plan_json(tmp_path_factory.mktemp("plan") / "clean.json", run.to_json())


@pytest.fixture(scope="session")
def exported(tmp_path_factory, clean_plan) -> Path:
    """The folder `setplan export-trajectories` writes for the clean plan."""
    from setplan.cli import main
    out = tmp_path_factory.mktemp("traj")
    assert main(["export-trajectories", str(clean_plan), "--out", str(out)]) == 0
    return out


def load(path: Path) -> dict:
    return json.loads(Path(path).read_text())
