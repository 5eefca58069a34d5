"""`setplan export-trajectories` of a real plan: every sample within the URDF's limits, the
planned path kept, ROS 2 JointTrajectory YAML, one order across the arms."""
from __future__ import annotations

import copy
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import load
from setplan_trajectories.export import ExportError, export_trajectories
from setplan_trajectories.limits import DEFAULT_ACCELERATION

from setplan.cli import main

TOL = 1e-6


def urdf_limits(path: str) -> dict:
    """joint -> (lower, upper, velocity), read here from the URDF itself."""
    out = {}
    for j in ET.parse(path).getroot().iter("joint"):
        lim = j.find("limit")
        if lim is not None and lim.get("velocity") is not None:
            out[j.get("name")] = tuple(float(lim.get(k)) for k in ("lower", "upper", "velocity"))
    return out


def test_every_sample_is_within_the_urdf_limits_and_the_declared_accelerations(exported):
    manifest, samples = load(exported / "manifest.json"), 0
    assert set(manifest["arms"]) == {"left", "right"}
    for arm, spec in manifest["arms"].items():
        assert Path(spec["urdf"]).is_file()
        urdf = urdf_limits(spec["urdf"])
        names = spec["joint_names"]
        lim = spec["limits"]
        for j in names:
            assert (lim[j]["lower"], lim[j]["upper"], lim[j]["velocity"]) == urdf[j]
            assert lim[j]["acceleration"] > 0
        lo, hi, v, a = (np.array([lim[j][k] for j in names]) for k in ("lower", "upper", "velocity", "acceleration"))
        traj = load(exported / f"{arm}.json")
        assert traj["arm"] == arm and traj["joint_names"] == names
        for seg in traj["segments"]:
            t = np.array([p["time_from_start"] for p in seg["points"]])
            q, dq, ddq = (np.array([p[k] for p in seg["points"]]) for k in ("positions", "velocities", "accelerations"))
            samples += len(t)
            assert t[0] == 0 and np.all(np.diff(t) > 0)
            assert np.all(q >= lo - TOL) and np.all(q <= hi + TOL)
            assert np.all(np.abs(dq) <= v + TOL) and np.all(np.abs(ddq) <= a + TOL)
            assert not dq[0].any() and not dq[-1].any()              # rest to rest
    assert samples > 1000


def test_the_segments_run_the_planned_waypoints_one_after_the_other(exported, clean_plan):
    plan, manifest = load(clean_plan), load(exported / "manifest.json")
    trajs = {a: load(exported / f"{a}.json")["segments"] for a in manifest["arms"]}
    where = {a: np.array(s["initial"]) for a, s in manifest["arms"].items()}
    moves = [e for e in manifest["order"] if e["kind"] == "trajectory"]
    assert sorted((e["arm"], e["segment"]) for e in moves) == sorted(
        (a, k) for a, segs in trajs.items() for k in range(len(segs)))        # each segment once
    for e in moves:
        seg = trajs[e["arm"]][e["segment"]]
        q = np.array([p["positions"] for p in seg["points"]])
        assert np.abs(q[0] - where[e["arm"]]).max() < 1e-4                     # starts where its arm is
        planned = next(t for t in plan["plan"][e["step"]]["trajectories"]
                       if t["arm"] == e["arm"] and t["phase"] == e["phase"])
        at_rest = q[[not any(p["velocities"]) for p in seg["points"]]]
        for w in planned["q"]:                                                 # through every waypoint
            assert np.abs(at_rest - np.array(w)).max(axis=1).min() < 1e-6
        where[e["arm"]] = q[-1]


def test_gripper_and_tool_commands_come_between_the_motions(exported, clean_plan):
    plan, order = load(clean_plan), load(exported / "manifest.json")["order"]
    events = [e for s in plan["plan"] for t in s.get("trajectories") or () for e in t.get("events") or ()]
    grips = [e for e in order if e["kind"] == "gripper"]
    assert [(g["command"], g["arm"]) for g in grips] == [(e["kind"], e["arm"]) for e in events
                                                         if e["kind"] in ("open", "close")]
    assert {e["kind"] for e in order} <= {"trajectory", "gripper", "attach", "seat"}
    assert sum(len(e.get("during", ())) for e in order) == sum(e["kind"] == "insert" for e in events)
    first_close = next(k for k, e in enumerate(order) if e.get("command") == "close")
    assert order[first_close - 1]["kind"] == "trajectory" and order[first_close - 1]["arm"] == order[first_close]["arm"]


def test_the_yaml_is_one_ros2_joint_trajectory_per_segment(exported):
    manifest = load(exported / "manifest.json")
    for arm, spec in manifest["arms"].items():
        segments = load(exported / f"{arm}.json")["segments"]
        docs = list(yaml.safe_load_all((exported / f"{arm}.yaml").read_text()))
        assert len(docs) == len(segments)
        for msg, seg in zip(docs, segments):
            assert set(msg) == {"header", "joint_names", "points"}
            assert msg["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}
            assert msg["joint_names"] == spec["joint_names"]
            assert len(msg["points"]) == len(seg["points"])
            for p, ref in zip(msg["points"], seg["points"]):
                assert set(p) == {"positions", "velocities", "accelerations", "effort", "time_from_start"}
                for key in ("positions", "velocities", "accelerations"):
                    assert all(isinstance(x, float) for x in p[key]) and len(p[key]) == len(spec["joint_names"])
                    assert p[key] == pytest.approx(ref[key], abs=1e-7)
                d = p["time_from_start"]
                assert set(d) == {"sec", "nanosec"} and 0 <= d["nanosec"] < 10**9
                assert d["sec"] + d["nanosec"] * 1e-9 == pytest.approx(ref["time_from_start"], abs=1e-9)


def test_the_manifest_says_how_to_rebuild_the_cell(exported, clean_plan):
    manifest, run = load(exported / "manifest.json"), load(clean_plan)["extras"]["run"]
    assert {k: manifest[k] for k in ("product", "cell", "params", "seed", "noise")} == run
    assert run["noise"] == 0.0 and run["params"] == {"screws": 1}


def test_without_declared_accelerations_a_conservative_default_is_used_and_said(tmp_path, clean_plan):
    export_trajectories(load(clean_plan), tmp_path, services={})
    arms = load(tmp_path / "manifest.json")["arms"]
    for spec in arms.values():
        assert spec["acceleration_source"].startswith("default")
        assert {lim["acceleration"] for lim in spec["limits"].values()} == {DEFAULT_ACCELERATION}


def test_a_waypoint_outside_the_urdf_limits_is_refused_naming_the_joint(tmp_path, clean_plan):
    plan = copy.deepcopy(load(clean_plan))
    step = next(s for s in plan["plan"] if s.get("trajectories"))
    step["trajectories"][0]["q"][-1][3] = 0.5          # panda joint 4 stays below -0.07 rad
    with pytest.raises(ExportError, match=r"joint4 0\.5698 outside its URDF limits"):
        export_trajectories(plan, tmp_path, services={})


def test_a_plan_without_the_geometric_level_is_exit_2_saying_so(tmp_path, clean_plan, capsys):
    plan = load(clean_plan)
    plan["extras"].pop("scene")
    path = tmp_path / "l1.json"
    path.write_text(json.dumps(plan))
    assert main(["export-trajectories", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "no geometric scene" in capsys.readouterr().err
    assert not (tmp_path / "out" / "manifest.json").exists()


def test_an_arm_of_another_maker_exports_within_its_own_urdf(tmp_path_factory):
    """arms=ur5,panda: the UR5's six joints with its URDF's limits, the Panda's seven with its own."""
    from setplan import Kernel
    kernel = Kernel.discover()
    run = kernel.run("box-assembly", levels=["L0", "L1", "L2"], noise=0.0, seed=0, screws=1, arms="ur5,panda")
    assert run.success, run.result.reason
    out = tmp_path_factory.mktemp("ur5")
    export_trajectories(json.loads(json.dumps(run.to_json())), out,
                        {n: i.value for n, i in kernel.registered("service").items()})
    manifest = load(out / "manifest.json")
    assert [len(manifest["arms"][a]["joint_names"]) for a in ("left", "right")] == [6, 7]
    for arm, spec in manifest["arms"].items():
        urdf, lim = urdf_limits(spec["urdf"]), spec["limits"]
        assert all((lim[j]["lower"], lim[j]["upper"], lim[j]["velocity"]) == urdf[j] for j in spec["joint_names"])
        assert spec["acceleration_source"] == f"the arm declaration of {spec['model']!r}"
        v = np.array([lim[j]["velocity"] for j in spec["joint_names"]])
        segments = load(out / f"{arm}.json")["segments"]
        assert segments
        for seg in segments:
            assert np.all(np.abs([p["velocities"] for p in seg["points"]]) <= v + TOL)
