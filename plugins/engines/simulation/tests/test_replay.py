"""`setplan replay`: an export of setplan-trajectories played open loop in the simulated cell.

One noise-free 1-screw plan, exported once, replayed once in full (the goal holds in the
cell) and once cut short (it does not): what a controller would receive is what is tested."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from setplan_sim.replay import ReplayError, hermite, read_folder

from setplan.cli import main


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> Path:
    from setplan_trajectories.export import export_trajectories

    from setplan import Kernel
    from setplan.plan_file import write_plan_json
    kernel = Kernel.discover()
    run = kernel.run("box-assembly", levels=["L0", "L1", "L2"], noise=0.0, seed=0, screws=1)
    assert run.success, run.result.reason
    d = tmp_path_factory.mktemp("replay")
    plan = write_plan_json(d / "clean.json", run.to_json())
    services = {n: i.value for n, i in kernel.registered("service").items()}
    export_trajectories(json.loads(plan.read_text()), d / "traj", services, source=str(plan))
    return d / "traj"


def test_the_replay_of_a_noise_free_plan_reaches_the_goal_in_the_cell(exported, tmp_path, capsys):
    report_path = tmp_path / "replay.json"
    assert main(["replay", str(exported), "--json", str(report_path)]) == 0
    report = json.loads(report_path.read_text())
    assert report["goal_in_sim"] is True and report["goal"]["holds"] is True
    assert report["misses"] == [] and report["noise"] == 0.0
    assert report["segments"] == sum(len(json.loads((exported / f"{a}.json").read_text())["segments"])
                                     for a in ("left", "right"))
    assert report["max_tracking_error_rad"] < 0.02
    assert "goal in the cell: True" in capsys.readouterr().out


def test_a_replay_cut_short_does_not_reach_the_goal(exported, tmp_path):
    folder = tmp_path / "short"
    folder.mkdir()
    manifest = json.loads((exported / "manifest.json").read_text())
    first_close = next(k for k, e in enumerate(manifest["order"]) if e.get("command") == "close")
    manifest["order"] = manifest["order"][:first_close + 1]          # grasp the first part, then stop
    (folder / "manifest.json").write_text(json.dumps(manifest))
    for arm in manifest["arms"]:
        (folder / f"{arm}.json").write_text((exported / f"{arm}.json").read_text())
    assert main(["replay", str(folder), "--json", str(tmp_path / "r.json")]) == 1
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["goal_in_sim"] is False and report["misses"] == []


def test_a_folder_that_is_no_export_is_exit_2_naming_it(tmp_path, capsys):
    assert main(["replay", str(tmp_path)]) == 2
    assert f"{tmp_path}: no readable manifest.json" in capsys.readouterr().err


def test_a_manifest_that_does_not_say_which_cell_is_refused(exported, tmp_path):
    manifest = json.loads((exported / "manifest.json").read_text())
    manifest["seed"] = None
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ReplayError, match="no seed: the plan file did not record what composed its cell"):
        read_folder(tmp_path)


def test_hermite_interpolation_reproduces_a_constant_acceleration_exactly():
    a, v0, t1 = np.array([2.0, -1.0]), np.array([0.5, 0.0]), 0.3
    p = lambda t: v0 * t + 0.5 * a * t * t
    v = lambda t: v0 + a * t
    for t in (0.0, 0.07, 0.15, 0.3):
        q, dq = hermite(t, 0.0, t1, p(0.0), p(t1), v(0.0), v(t1))
        assert np.allclose(q, p(t)) and np.allclose(dq, v(t))
