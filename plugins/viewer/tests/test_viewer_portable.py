"""A plan file written on another machine shows the same replay: its model files are found
here by package and relative path (setplan.model_refs), or re-rooted from the other machine's
absolute paths."""
from __future__ import annotations

import copy
import json
import re

import pytest
from conftest import panda_share
from setplan_viewer.page import build_page

from setplan import Kernel
from setplan.plan_file import plan_document

ELSEWHERE = "/home/someone/.venvs/robots/lib/python3.11/site-packages/cmeel.prefix/share"


def _view3d(html: str) -> dict | None:
    m = re.search(r'<script id="plan-data" type="application/json">(.*?)</script>', html, re.DOTALL)
    return json.loads(m.group(1))["view3d"]


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


@pytest.fixture(scope="module")
def here(plan_json, kernel, tmp_path_factory) -> dict:
    html, _ = build_page(plan_json, tmp_path_factory.mktemp("here"), kernel)
    return _view3d(html)


def _as_from_another_machine(plan: dict) -> dict:
    plan = copy.deepcopy(plan)
    share = str(panda_share())
    for arm in plan["extras"]["scene"]["arms"]:
        arm["urdf"] = arm["urdf"].replace(share, ELSEWHERE)
        arm["package_dirs"] = [d.replace(share, ELSEWHERE) for d in arm["package_dirs"]]
    return plan


def test_absolute_paths_of_another_machine_resolve_here_to_the_same_replay(plan_json, kernel, here, tmp_path):
    moved = _as_from_another_machine(plan_json)
    assert all(a["urdf"].startswith(ELSEWHERE) for a in moved["extras"]["scene"]["arms"])
    html, scripts = build_page(moved, tmp_path, kernel)
    assert _view3d(html) is not None and _view3d(html) == here
    assert any(s.startswith("assets/robot-") for s in scripts)


def test_a_plan_file_refers_to_models_by_package_and_views_the_same_anywhere(plan_json, kernel, here, tmp_path):
    portable = json.loads(json.dumps(plan_document(plan_json)))          # as written to the file
    for arm in portable["extras"]["scene"]["arms"]:
        assert arm["urdf"] == "package://example-robot-data/robots/panda_description/urdf/panda.urdf"
        assert "package_dirs" not in arm and ELSEWHERE not in json.dumps(arm)
    html, _ = build_page(portable, tmp_path, kernel)                    # found via the installed supplier
    assert _view3d(html) == here


def test_a_package_not_installed_here_gives_a_page_that_names_it(plan_json, kernel, tmp_path):
    plan = copy.deepcopy(plan_json)
    for arm in plan["extras"]["scene"]["arms"]:
        arm["urdf"] = "package://some-robot-data/robots/arm.urdf"
        arm.pop("package_dirs")
    html, scripts = build_page(plan, tmp_path, kernel)
    source = json.loads(re.search(r'<script id="plan-data" type="application/json">(.*?)</script>',
                                  html, re.DOTALL).group(1))["scene_source"]
    assert _view3d(html) is None and not scripts
    assert "'package://some-robot-data/robots/arm.urdf'" in source and "SETPLAN_MODEL_PATH" in source
