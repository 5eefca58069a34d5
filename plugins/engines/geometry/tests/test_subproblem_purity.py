"""A sub-problem's refinement is a function of its start, its goal and the run's seed: the same
in a fresh engine in another process as in the planning process after every sub-problem
before it (IK restarts seeded by the query, every cache entry keyed by all it depends on, the
engine's recent IK solutions and via points dropped where a sub-problem starts)."""
from __future__ import annotations

import multiprocessing as mp

import pytest

from setplan.kernel import Kernel
from setplan.planning.hierarchical import HierarchicalPlanner


class _Recording(HierarchicalPlanner):
    """The planner, keeping every bottom-level sub-problem it solves with its refinement."""

    def __init__(self, *args, **kw) -> None:
        super().__init__(*args, **kw)
        self.solved: list[tuple] = []

    def _solve(self, k, state, goal, parent):
        sub = super()._solve(k, state, goal, parent)
        if k == len(self.domain.levels) - 1 and parent is not None and sub.ok:
            self.solved.append((k, state, goal, parent, _summary(sub)))
        return sub


def _summary(sub) -> tuple:
    """What a refinement chose (operators, parameters) and where it ends (geometric state)."""
    world = sub.state.get("world")
    return (tuple((n.step.operator.name, tuple(sorted(n.step.params.items()))) for n in sub.nodes),
            world["geo"].state.key())


def _fresh(planner: _Recording, state) -> None:
    """The engine as a new process has it: nothing cached, nothing learned."""
    state.get("world")["geo"].model.engine.forget()


def _solve_in_child(planner, k, state, goal, parent, conn) -> None:
    _fresh(planner, state)
    conn.send(_summary(planner._solve(k, state, goal, parent)))
    conn.close()


@pytest.fixture(scope="module")
def planned():
    kernel = Kernel.discover()
    domain = kernel.compose("box-assembly", levels=["L0", "L1", "L2"], optimize=False, seed=4, noise=0.05, screws=1)
    planner = _Recording(domain)
    result = planner.plan()
    assert result.success and len(planner.solved) > 4
    return planner


def test_a_late_sub_problem_in_a_fresh_process_is_the_one_planned(planned):
    ctx = mp.get_context("fork")          # a new process; its engine emptied before it starts
    for k, state, goal, parent, summary in planned.solved[-3:]:
        parent_end, child_end = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_solve_in_child, args=(planned, k, state, goal, parent, child_end))
        proc.start()
        assert parent_end.poll(300), "the child process gave no answer"
        got = parent_end.recv()
        proc.join(60)
        assert got == summary, parent.label()


def test_the_same_sub_problem_again_after_others_in_one_process(planned):
    k, state, goal, parent, summary = planned.solved[1]
    for other in planned.solved[-2:]:      # others in between, then the first again
        planned._solve(*other[:4])
    assert _summary(planned._solve(k, state, goal, parent)) == summary
    _fresh(planned, state)
    assert _summary(planned._solve(k, state, goal, parent)) == summary
