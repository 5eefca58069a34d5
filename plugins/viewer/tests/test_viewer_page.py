"""The page's content without a browser: offline, every step listed, the replay's timeline
and the carried objects consistent with forward kinematics."""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from setplan_viewer.page import build_page
from setplan_viewer.robot import ArmFK, ArmSpec
from setplan_viewer.scene import resolve_scene
from setplan_viewer.timeline import build_timeline
from setplan_viewer.tree import page_tree


def _data(html: str) -> dict:
    m = re.search(r'<script id="plan-data" type="application/json">(.*?)</script>', html, re.DOTALL)
    return json.loads(m.group(1))


def test_page_is_offline_and_lists_every_step(plan_json, tmp_path):
    html, scripts = build_page(plan_json, tmp_path)
    assert not re.findall(r'(?:src|href)\s*=\s*["\'](?:https?:)?//', html)
    assert scripts and all((tmp_path / s).exists() for s in scripts)
    data = _data(html)
    tree_steps = []

    def walk(nodes):
        for n in nodes:
            tree_steps.append(n["step"])
            walk(n["children"])
    walk(data["tree"])
    for step in plan_json["plan"]:
        assert step["operator"] in html
    bottom = [n for n in tree_steps if "world=world" in n]
    assert len(bottom) == plan_json["plan_length"]
    assert data["failures"] >= 1 and "no collision-free IK" in html      # the fixture's L1 backtracks
    assert len(html.encode()) < 2_000_000


def test_timeline_covers_every_trajectory(plan_json):
    _, replay = page_tree(plan_json)
    scene, _ = resolve_scene(plan_json)
    tl = build_timeline(replay, scene)
    rows = sum(len(t["q"]) for _, n in replay for t in n["trajectories"])
    assert len(tl.times) == rows and len(tl.steps) == plan_json["plan_length"]
    assert all(b > a for a, b in zip(tl.times, tl.times[1:]))
    assert [s["node"] for s in tl.steps] == [nid for nid, _ in replay]


@pytest.mark.parametrize("source", ["held", "guess"])
def test_carried_object_moves_with_the_hand(plan_json, executed_json, source):
    """After the pick's grasp the box rides on the left tcp: its pose is FK(tcp) @ T at every
    frame of the lift, and the lift moves it up. `held`: the trajectories say what the hand
    carries (the planned fixture); `guess`: they do not (the executed fixture, an older file)."""
    plan = plan_json if source == "held" else executed_json
    _, replay = page_tree(plan)
    scene, _ = resolve_scene(plan)
    tl = build_timeline(replay, scene)
    assert tl.held_source.startswith("plan JSON" if source == "held" else "guessed")
    lift = next(s for s in tl.segments if s["phase"] == "lift" and "left" in s["held"])
    names = [o for o, _ in lift["held"]["left"]]
    assert "box" in names
    T = np.asarray(dict(lift["held"]["left"])["box"]).reshape(4, 4)
    arm = ArmFK(ArmSpec.from_json(next(a for a in scene["arms"] if a["name"] == "left")))
    z = [(arm.tcp(tl.q["left"][f]) @ T)[2, 3] for f in range(lift["frame"], lift["end_frame"] + 1)]
    assert z[-1] - z[0] > 0.03
    assert np.linalg.norm(T[:3, 3]) < 0.1               # held near the fingers


def test_executed_page_shows_localization(executed_json, tmp_path):
    html, _ = build_page(executed_json, tmp_path)
    data = _data(html)
    loc = data["execution"]["localization"]
    assert loc and {"object", "error_mm", "error_deg"} <= set(loc[0])
    assert any(n["executed"] for n in data["tree"][0]["children"][0]["children"])


def test_plan_without_trajectories_gets_a_page_without_replay(tmp_path):
    plan = {"domain": "x@y", "status": "success", "plan": [{"operator": "a", "bindings": {}}],
            "tree": [{"level": "L0", "step": "a()", "operator": "a", "children": [], "failed": []}],
            "levels": {"L0": {"steps": 1, "time_s": 0.1}}}
    html, scripts = build_page(plan, tmp_path)
    data = _data(html)
    assert data["view3d"] is None and not scripts and "a()" in html


def test_harmonizer_report_of_an_optimized_plan(plan_json, tmp_path):
    """Not stored in the plan JSON: recomposed from the installed plugins, and said so."""
    from setplan.kernel import Kernel
    html, _ = build_page(plan_json, tmp_path, kernel=Kernel.discover())
    data = _data(html)
    assert plan_json["optimized"] and data["harmonizer"]["changed"]
    assert data["harmonizer"]["reformulations"] and "recomposed" in data["harmonizer_source"]


def test_missing_urdf_gives_a_page_that_says_why(plan_json, tmp_path):
    scene = json.loads(json.dumps(plan_json["extras"]["scene"]))
    for arm in scene["arms"]:
        arm["urdf"] = str(tmp_path / "gone.urdf")
    html, scripts = build_page(dict(plan_json, extras={"scene": scene}), tmp_path)
    data = _data(html)
    assert data["view3d"] is None and not scripts
    assert "gone.urdf" in data["scene_source"] and "localize" in html


def test_step_labels_cannot_close_the_data_script(tmp_path):
    evil = "a</script><script>alert(1)</script>"
    plan = {"domain": "<b>x</b>@y", "status": "success", "plan": [],
            "tree": [{"level": "L0", "step": evil, "children": [], "failed": []}], "levels": {}}
    html, _ = build_page(plan, tmp_path)
    assert "<script>alert(1)" not in html and "<b>x</b>" not in html
    assert _data(html)["tree"][0]["step"] == evil


def test_cli_view_writes_the_page(tmp_path, capsys):
    from setplan.cli import main

    data = Path(__file__).with_name("data")
    assert main(["view", str(data / "plan_1screw.json"), "--out", str(tmp_path / "v")]) == 0
    assert (tmp_path / "v" / "index.html").exists() and (tmp_path / "v" / "assets" / "three.min.js").exists()
    assert main(["view", str(tmp_path / "missing.json"), "--out", str(tmp_path / "w")]) == 2
    assert "missing.json" in capsys.readouterr().err


def test_executed_steps_carry_the_cells_record(executed_json, tmp_path):
    run = json.loads(json.dumps(executed_json))
    run["extras"]["execution"]["steps"][1]["ok"] = False          # as if the pick had failed in the cell
    data = _data(build_page(run, tmp_path)[0])
    records = []

    def walk(nodes):
        for n in nodes:
            if "exec" in n:
                records.append((n["step"], n["exec"]["ok"]))
            walk(n["children"])
    walk(data["tree"])
    assert len(records) == 13 and records[1] == (run["extras"]["execution"]["steps"][1]["step"], False)


def test_a_thrown_away_plan_shows_its_phases_without_being_replayed():
    """A failed refinement's partial plan carries only its phases' names (planner.md): the
    tree shows them, the replay covers the plan that succeeded."""
    kept = {"level": "L1", "step": "walk(to=C)", "children": [], "failed": [],
            "trajectories": [{"arm": "legs", "phase": "walk", "q": [[0.0], [1.0]]}]}
    thrown = {"level": "L1", "step": "walk(to=B)", "children": [], "failed": [], "phases": ["legs:walk"]}
    plan = {"tree": [{"level": "L0", "step": "go(to=C)", "children": [kept],
                      "failed": [{"step": "go(to=D)", "level": "L0", "reason": "L1: no plan",
                                  "partial": [thrown]}]}]}
    tree, replay = page_tree(plan)
    partial = tree[0]["failed"][0]["partial"][0]
    assert partial["phases"] == ["legs:walk"] and not partial["has_traj"]
    assert [n["step"] for _, n in replay] == ["walk(to=C)"]


def _with_refuted_pose(plan_json: dict) -> dict:
    """The fixture plan with a failed placement that carries its refuted pose (failed[].detail,
    as the geometric level writes it): the right arm's joints there and the colliding pair."""
    plan = json.loads(json.dumps(plan_json))
    node = plan["tree"][0]["children"][-1]
    node.setdefault("failed", []).append({
        "step": "place(arm=right)", "level": "L1", "partial": [],
        "reason": "L2: no plan: place: phase 'release', arm right: every placement failed: "
                  "{\"release pose in collision ([('right_panda_link5_0', 'table')])\": 1}",
        "detail": {"arm": "right", "what": "release pose in collision",
                   "q": [-1.5286, -1.7628, 2.15594, -1.2986, -1.52435, 0.96, 0.54365],
                   "pairs": [["right_panda_link5_0", "table"], ["right_panda_hand_0", "table"]]}})
    return plan


def test_a_failure_with_its_refuted_pose_carries_the_ghost(plan_json, tmp_path):
    """The page data of a failed refinement with a detail carries the ghost the viewer draws
    (arm, joints, colliding pairs); one without a detail carries none (drawn as before)."""
    import jsonschema

    from setplan.plan_file import SCHEMA_FILE
    plan = _with_refuted_pose(plan_json)
    # the failure as the schema documents it (the fixture file itself predates the version)
    schema = json.loads(Path(SCHEMA_FILE).read_text())
    jsonschema.validate(plan["tree"][0]["children"][-1]["failed"][-1],
                        {"$ref": "#/definitions/failure", "definitions": schema["definitions"]})
    html, _ = build_page(plan, tmp_path)
    failed = []

    def walk(nodes):
        for n in nodes:
            failed.extend(n["failed"])
            walk(n["children"])
    walk(_data(html)["tree"])
    ghosts = [f["ghost"] for f in failed if "ghost" in f]
    assert len(ghosts) == 1 and len(failed) > 1
    g = ghosts[0]
    assert g["arm"] == "right" and len(g["q"]) == 7 and g["what"] == "release pose in collision"
    assert ["right_panda_link5_0", "table"] in g["pairs"]
    # a target without a configuration (out of reach) is drawn as its tcp pose
    tree, _ = page_tree({"tree": [{"level": "L1", "step": "a()", "children": [], "failed": [
        {"step": "b()", "level": "L1", "reason": "r", "partial": [],
         "detail": {"arm": "left", "what": "out of reach", "tcp": np.eye(4).tolist()}},
        {"step": "c()", "level": "L1", "reason": "r", "partial": [], "detail": {"no": "arm"}}]}]})
    assert tree[0]["failed"][0]["ghost"]["tcp"] == np.eye(4).tolist()
    assert "ghost" not in tree[0]["failed"][1]


def test_objects_of_every_shape_reach_the_page(plan_json, tmp_path):
    """The scene's cylinders and embedded meshes (setplan_geometry.shapes.shape_json) are drawn
    from what the page carries: radius and length, vertices and faces."""
    scene = json.loads(json.dumps(plan_json["extras"]["scene"]))
    mesh = {"vertices": [0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1], "faces": [0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 3]}
    scene["objects"] += [
        {"name": "pin", "shape": "cylinder", "radius": 0.004, "length": 0.02, "size": [0.008, 0.008, 0.02],
         "pose": np.eye(4).tolist(), "fixed": False},
        {"name": "wedge", "shape": "mesh", "mesh": mesh, "size": [0.1, 0.1, 0.1], "pose": np.eye(4).tolist(),
         "fixed": False}]
    html, _ = build_page(dict(plan_json, extras={"scene": scene}), tmp_path)
    objects = {o["name"]: o for o in _data(html)["view3d"]["objects"]}
    assert objects["pin"]["radius"] == 0.004 and objects["wedge"]["mesh"] == mesh


def test_a_plan_without_a_scene_has_no_replay_whatever_its_cell(plan_json):
    plan = dict(plan_json, extras={})
    assert "dualarm-cell" in str(plan.get("domain"))
    scene, source = resolve_scene(plan)
    assert scene is None and "no extras.scene" in source
