"""`workers` > 1 (setplan plan --workers K): the engine's searched motions are planned by forked
processes while the planner goes on (setplan_geometry/deferral.py, setplan.planning.parallel).
The plan is the one process's plan: also where a helper dies in the middle, and where an answer
was not as assumed (then planning starts again with it known)."""
from __future__ import annotations

import os
import signal

import pytest
from setplan_geometry import deferral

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


def test_an_answer_not_as_assumed_starts_again_with_it_known(alone, monkeypatch):
    """Straight lines checked here at one state in 64, the rest by the helper: some pass here and
    collide between. Such an answer stops the attempt; the next starts with it known (and checks
    lines whole)."""
    monkeypatch.setattr(deferral, "LINE_SHARE", 64)
    steps, counts, _ = _plan(2)
    assert counts["not_as_assumed"] == 1 and counts["attempts"] == 2
    assert not counts["planned_again_alone"] and steps == alone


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
