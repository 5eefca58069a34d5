"""`workers` > 1 (setplan plan --workers K): forked workers refine the coming steps of a plan
from predicted starts; the planner takes their answers where the start is the actual one.
The plan is the one process's plan, also where a worker is killed in the middle."""
from __future__ import annotations

import os
import signal

import pytest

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
    return steps, result.extras.get("parallel")


@pytest.fixture(scope="module")
def alone():
    steps, counts = _plan(1)
    assert counts is None           # one process: nothing forked
    return steps


def test_two_workers_give_the_plan_of_one_process(alone):
    steps, counts = _plan(2)
    assert steps == alone
    assert counts["workers"] == 2 and counts["taken"] > 0 and counts["lost"] == 0


def test_a_worker_killed_mid_plan_loses_nothing(alone, tmp_path, monkeypatch):
    flag = tmp_path / "killed"

    def kill_once(_step: int) -> None:      # in a worker, after it sent an answer: the first one dies
        if not flag.exists():
            flag.write_text(str(os.getpid()))
            os.kill(os.getpid(), signal.SIGKILL)

    monkeypatch.setattr(parallel, "after_table", kill_once)
    steps, counts = _plan(2)
    assert flag.exists() and counts["lost"] >= 1
    assert steps == alone           # its answer sent before it died is kept, the rest redone
