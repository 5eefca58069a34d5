"""Execution as the last refinement, with the discrete test executor's injected failures."""
from __future__ import annotations

import pytest
from domains import courier, courier_heuristic

from setplan.planning import plan, validate_plan, validate_tree
from setplan.testing import DiscreteTestExecutor


def two_robot_courier():
    return courier(parcels=(("p1", "A", "B"), ("p2", "A", "C")), robots=(("r1", "A"), ("r2", "B")))


def test_without_failures_execution_follows_the_plan():
    domain = courier()
    executor = DiscreteTestExecutor(domain, {}, seed=1)
    result = plan(domain, algorithm="astar", executor=executor)
    assert result.success and result.backtracks == 0 and executor.failures == 0
    assert len(executor.log) == result.plan_length == 7
    assert all(n.executed for n in result.steps_at("L1"))
    assert domain.goal_holds(result.final_state)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_injected_failures_are_recovered_by_replanning(seed):
    domain = two_robot_courier()
    executor = DiscreteTestExecutor(domain, {"pick": 0.4}, seed=seed)
    result = plan(domain, algorithm="astar", heuristic=courier_heuristic, executor=executor)
    assert result.success, result.reason
    assert domain.goal_holds(result.final_state)
    assert result.backtracks >= executor.failures
    assert result.levels["L1"].backtracks >= executor.failures
    assert sum(1 for _, ok in executor.log if ok) == result.plan_length   # failed steps are not in the plan
    if executor.failures:
        failed = [f for n in result.tree for f in _all_failed(n)]
        assert any("observed outcome is outside" in f.reason for f in failed)
    # the executed plan, replayed without failures, also reaches the goal
    assert validate_plan(domain, result.plan).valid


def test_a_step_that_always_fails_stops_with_a_clear_report():
    domain = two_robot_courier()
    executor = DiscreteTestExecutor(domain, {"pick": 1.0}, seed=0)
    result = plan(domain, algorithm="astar", executor=executor, max_backtracks=20)
    assert not result.success and result.status in ("no-plan", "limit")
    assert result.backtracks >= 1 and executor.failures >= 1
    assert result.reason.startswith("L0: ") and "deliver(parcel=" in result.reason, result.reason
    failed = [f for n in result.tree for f in _all_failed(n)]
    assert any(f.step.startswith("pick") and "observed outcome is outside" in f.reason for f in failed)
    assert all(label.startswith("pick") for label, ok in executor.log if not ok)
    # nothing was delivered; what did run (moves) cannot be undone and stays in the plan
    assert result.plan and all(step.operator.name == "move" for step in result.plan)


def test_failure_rates_are_checked():
    with pytest.raises(ValueError, match="within"):
        DiscreteTestExecutor(courier(), {"pick": 1.5})


def _all_failed(node):
    yield from node.failed
    for child in node.children:
        yield from _all_failed(child)
    for f in node.failed:
        for p in f.partial:
            yield from _all_failed(p)


class _ExplainingExecutor(DiscreteTestExecutor):
    """Fails every pick, as a cell would where the parcel is gone, and says so when asked."""

    def why_unreachable(self, state) -> str:
        self.asked = getattr(self, "asked", 0) + 1
        return "p1 is gone: no sensor sees it"


def test_a_run_without_a_plan_is_named_failed_where_the_executor_sees_why():
    domain = two_robot_courier()
    executor = _ExplainingExecutor(domain, {"pick": 1.0}, seed=0)
    result = plan(domain, algorithm="astar", executor=executor, max_backtracks=20)
    assert result.status == "failed" and executor.asked == 1
    assert result.reason.startswith("the goal cannot be reached: p1 is gone: no sensor sees it (the planner: L0: ")


def test_without_an_explanation_a_run_without_a_plan_stays_no_plan():
    domain = two_robot_courier()
    executor = _ExplainingExecutor(domain, {"pick": 1.0}, seed=0)
    executor.why_unreachable = lambda state: ""          # the sensors show nothing wrong
    result = plan(domain, algorithm="astar", executor=executor, max_backtracks=20)
    assert result.status == "no-plan" and result.reason.startswith("L0: no plan")


class _KnockedBack(DiscreteTestExecutor):
    """The first drop of p1 lands it back in room A (an undone effect the world did, no step);
    the parcel is marked, so that the world after it is not the one the drop failed in."""

    def execute(self, step, state, predicted):
        after = super().execute(step, state, predicted)
        if step.operator.name == "drop" and step.binding["parcel"].id == "p1" and not getattr(self, "done", False):
            self.done = True
            from setplan import OperatorFailure
            knocked = after.replaced(["p1"], [after.get("p1").with_roles(at="A", knocked=True)])
            raise OperatorFailure("p1 fell back into room A", observed=knocked)
        return after


def test_an_executed_run_is_validated_from_where_the_world_left_it():
    domain = courier(parcels=(("p1", "A", "B"),))
    result = plan(domain, algorithm="astar", executor=_KnockedBack(domain, {}))
    assert result.success, result.reason
    nodes = result.steps_at("L1")
    resumed = {k: n.resumed_from for k, n in enumerate(nodes) if n.resumed_from is not None}
    assert len(resumed) == 1                                     # one deviation, one resumption
    (k, observed), = resumed.items()
    assert observed.get("p1")["at"] == "A" and nodes[k - 1].step.operator.name == "move"
    refs = [n.step for n in nodes]
    assert validate_plan(domain, refs, level="L1", resume=resumed).valid
    from_start = validate_plan(domain, refs, level="L1")        # the model alone cannot replay it
    assert not from_start.valid and "precondition does not hold" in from_start.problem
    tree = validate_tree(result)          # the refinement that holds the recovery is named, not judged
    assert tree.valid and tree.unchecked == ("L0 step deliver(parcel=p1)",)
