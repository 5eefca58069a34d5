"""Retry and time budgets of executed steps, and success judged by the executor's own check."""
from __future__ import annotations

from collections import Counter

from domains import courier

from setplan.planning import plan
from setplan.planning.retries import RetryBudget, failure_way
from setplan.testing import DiscreteTestExecutor


def two_robot_courier():
    return courier(parcels=(("p1", "A", "B"), ("p2", "A", "C")), robots=(("r1", "A"), ("r2", "B")))


def _retries(log) -> Counter:
    """Per step label: executions after its first failure (what the budget bounds)."""
    failed, retries = set(), Counter()
    for label, ok in log:
        if label in failed:
            retries[label] += 1
        if not ok:
            failed.add(label)
    return retries


def test_a_step_that_always_fails_is_not_retried_the_same_way_a_third_time():
    domain = two_robot_courier()
    executor = DiscreteTestExecutor(domain, {"pick": 1.0}, seed=0)
    result = plan(domain, executor=executor)
    assert not result.success
    report = result.extras["retries"]
    assert report["max_step_retries"] == max(_retries(executor.log).values()) <= 1
    assert report["refused"] and "failed the same way twice" in report["refused"][0]
    # every pick (one label per arm, parcel and place) fails at most twice
    assert max(Counter(label for label, ok in executor.log if not ok).values()) <= 2


def test_the_run_budget_of_failed_executions_ends_the_run():
    domain = two_robot_courier()
    executor = DiscreteTestExecutor(domain, {"pick": 1.0}, seed=0)
    result = plan(domain, executor=executor, retry_budget=RetryBudget(per_run=2))
    assert result.status == "limit" and "retry budget is spent" in result.reason
    assert executor.failures == 2


def test_retries_are_bounded_per_step():
    budget = RetryBudget(per_step=1)
    key = ("pick", (), ())
    budget.started(key, "pick()")
    budget.finished(key, 0.1, "grasp empty (12.5 mm)")
    assert budget.refusal(key, "pick()") == ""
    budget.started(key, "pick()")
    budget.finished(key, 0.1, "attach failed")
    assert "retried 1 times" in budget.refusal(key, "pick()")
    assert failure_way("grasp empty (12.5 mm)") == failure_way("grasp empty (3 mm)")


class _Doubting(DiscreteTestExecutor):
    """Runs every step, but its own look at the world finds the goal missing."""

    def goal_holds(self) -> bool:
        return False


def test_success_follows_the_executors_own_goal_check():
    domain = courier()
    result = plan(domain, executor=_Doubting(domain, {}, seed=0))
    assert not result.success and result.status == "failed"
    assert "executor's own check" in result.reason
    assert plan(domain, executor=DiscreteTestExecutor(domain, {}, seed=0)).success
