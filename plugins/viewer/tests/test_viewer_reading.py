"""`setplan view` reads plan files through the kernel's checked reader: a malformed file is one
line naming the file and the first bad field (exit 2) before any page work, a URDF the plan
names is checked before it is opened, a page that cannot be written is exit 1."""
from __future__ import annotations

import copy
import json
import os

import pytest

from setplan.cli import main
from setplan.files import WriteError


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def _bad_plan_entries(p):
    p["plan"][0] = "pick(box)"


def _scene_arm_without_joints(p):
    del p["extras"]["scene"]["arms"][0]["joints"]


def _garbage_trajectory(p):
    p["plan"][1]["trajectories"] = [{"arm": "left", "q": [["a", None]]}]


@pytest.mark.parametrize("break_it,field", [
    (_bad_plan_entries, "field 'plan[0]' must be an object"),
    (_scene_arm_without_joints, "field 'extras.scene.arms[0]' missing joints"),
    (_garbage_trajectory, "field 'plan[1].trajectories[0].q[0][0]' must be a number"),
])
def test_a_malformed_plan_file_is_one_line_naming_the_field(tmp_path, capsys, plan_json, break_it, field):
    """These ran 30 s and more inside the page builder before they failed."""
    data = copy.deepcopy(plan_json)
    break_it(data)
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data))
    assert main(["view", str(path), "--out", str(tmp_path / "view")]) == 2
    line = _one_line(capsys)
    assert line.startswith(f"setplan view: error: {path}: ") and field in line, line
    assert not (tmp_path / "view" / "index.html").exists()


def test_a_special_file_is_refused_at_once(tmp_path, capsys):
    assert main(["view", "/dev/zero", "--out", str(tmp_path / "view")]) == 2
    assert "/dev/zero: is a character device, not a plan file" in _one_line(capsys)


def test_a_urdf_that_is_a_fifo_gives_a_page_without_3d_instead_of_blocking(tmp_path, capsys, plan_json):
    data = copy.deepcopy(plan_json)
    fifo = tmp_path / "arm.urdf"
    os.mkfifo(fifo)
    for arm in data["extras"]["scene"]["arms"]:
        arm["urdf"] = str(fifo)
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data))
    assert main(["view", str(path), "--out", str(tmp_path / "view")]) == 0
    page = (tmp_path / "view" / "index.html").read_text()
    assert "3D replay unavailable" in page and "is a FIFO" in page


def test_a_page_that_cannot_be_written_is_exit_1_naming_the_file(tmp_path, capsys, monkeypatch, plan_json):
    from setplan_viewer import page

    def full(path, _data):
        raise WriteError(path, "cannot be written: No space left on device (no file was written)")
    monkeypatch.setattr(page, "write_atomic", full)
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(plan_json))
    assert main(["view", str(path), "--out", str(tmp_path / "view")]) == 1
    assert "No space left on device" in _one_line(capsys)


def test_a_plan_file_from_before_schema_version_is_still_viewed(tmp_path, capsys):
    from conftest import DATA
    assert main(["view", str(DATA / "plan_1screw.json"), "--out", str(tmp_path / "view")]) == 0
    assert (tmp_path / "view" / "index.html").exists()
