"""Shared fixtures of the viewer's tests: the committed plan files and their pages."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).with_name("data")


def panda_share() -> Path:
    """example-robot-data's share folder (the Panda URDF's package:// root) in this venv."""
    for share in Path(sys.prefix).glob("lib/python3*/site-packages/cmeel.prefix/share"):
        if (share / "example-robot-data/robots/panda_description/urdf/panda.urdf").exists():
            return share
    pytest.fail("example-robot-data (the Panda URDF) is not installed in this environment")


def with_scene(plan: dict) -> dict:
    """The fixture plan with the scene a cell writes (extras.scene): the committed layout of
    the dual-arm cell for one screw, arms pointing at this machine's Panda URDF."""
    scene = json.loads((DATA / "scene_dualarm_1screw.json").read_text())
    share = panda_share()
    for arm in scene["arms"]:
        arm["urdf"] = str(share / "example-robot-data/robots/panda_description/urdf/panda.urdf")
        arm["package_dirs"] = [str(share)]
    return dict(plan, extras=dict(plan.get("extras") or {}, scene=scene))


@pytest.fixture(scope="session")
def plan_json() -> dict:
    return with_scene(json.loads((DATA / "plan_1screw.json").read_text()))


@pytest.fixture(scope="session")
def executed_json() -> dict:
    return with_scene(json.loads((DATA / "plan_1screw_executed.json").read_text()))


@pytest.fixture(scope="session")
def view_dir(tmp_path_factory, plan_json, executed_json) -> Path:
    """Both pages written into one folder (they share assets/), once per session."""
    from setplan_viewer.page import write_view
    out = tmp_path_factory.mktemp("view")
    write_view(plan_json, out / "planned")
    write_view(executed_json, out / "executed")
    return out
