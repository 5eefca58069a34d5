"""`workers` > 1 (setplan plan --workers K): the engine's searched motions are planned by forked
processes while the planner goes on (setplan_geometry/deferral.py, setplan.planning.parallel).
The plan is the one process's plan: also where a helper dies in the middle, and where a motion
assumed found was not (then it is planned again in one process)."""
from __future__ import annotations

import os
import signal

import pytest
from setplan_geometry import deferral
from setplan_geometry.motion import MotionResult, plan

from setplan.kernel import Kernel
from setplan.planning import parallel
from setplan.planning.hierarchical import HierarchicalPlanner


def _plan(workers: int):
    domain = Kernel.discover().compose("box-assembly", levels=["L0", "L1", "L2"], optimize=False, seed=4,
                                       noise=0.05, screws=1)
    result = HierarchicalPlanner(domain, workers=workers).plan()
    assert result.success
    steps = [(s.operator.name, tuple(sorted((r, i.id) for r, i in s.binding.items())), tuple(sorted(s.params.items())))
             for s in result.plan]
    return steps, result.extras.get("parallel"), None


@pytest.fixture(scope="module")
def alone():
    steps, counts, _ = _plan(1)
    assert counts is None           # one process: nothing forked
    return steps


def test_two_processes_give_the_plan_of_one(alone):
    steps, counts, _ = _plan(2)
    assert steps == alone
    assert counts["deferred"] > 0 and counts["lost"] == 0 and not counts["planned_again_alone"]


def test_a_helper_killed_mid_plan_loses_nothing(alone, tmp_path, monkeypatch):
    flag = tmp_path / "killed"

    def kill_once(_job: int) -> None:       # in the helper, after its first answer: it dies
        if not flag.exists():
            flag.write_text(str(os.getpid()))
            os.kill(os.getpid(), signal.SIGKILL)

    monkeypatch.setattr(parallel, "_after_answer", kill_once)
    steps, counts, _ = _plan(2)
    assert flag.exists() and counts["lost"] == 1 and counts["answered_here"] > 0
    assert steps == alone           # the answer sent before it died kept, the others computed here


def test_a_motion_assumed_found_that_was_not_plans_again_alone(alone, monkeypatch):
    calls = []

    def first_not_found(*args, **kwargs) -> MotionResult:     # in the helper: its first search finds nothing
        calls.append(1)
        return MotionResult(False, None, "test: no motion") if len(calls) == 1 else plan(*args, **kwargs)

    monkeypatch.setattr(deferral, "plan", first_not_found)
    steps, counts, _ = _plan(2)
    assert counts["planned_again_alone"] and steps == alone


def test_a_dask_cluster_gives_the_plan_of_one_process(alone):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                                  host="127.0.0.1") as cluster:
        domain = Kernel.discover().compose("box-assembly", levels=["L0", "L1", "L2"], optimize=False, seed=4,
                                           noise=0.05, screws=1)
        result = HierarchicalPlanner(domain, scheduler=cluster.scheduler_address).plan()
    steps = [(s.operator.name, tuple(sorted((r, i.id) for r, i in s.binding.items())), tuple(sorted(s.params.items())))
             for s in result.plan]
    counts = result.extras["parallel"]
    assert steps == alone and counts["deferred"] > 0 and not counts["planned_again_alone"]
    assert counts["scheduler"] == cluster.scheduler_address
