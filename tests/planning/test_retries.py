"""Retry and time budgets of executed steps, and success judged by the executor's own check."""
from __future__ import annotations

from collections import Counter

from domains import courier

from setplan.planning import plan
from setplan.planning.retries import RetryBudget, failure_way, most_retries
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


# ------------------------------------------------------------------ attempts, not seconds
def test_every_attempt_at_a_step_counts_whatever_its_geometric_choice():
    """A body that is gone fails every reach for it, whichever pose the level draws: the
    budget counts the operator on the same identities, not each (operator, pose) apart."""
    budget = RetryBudget(per_step=3)
    binding = (("arm", "left"), ("object", "box"))
    refused = ""
    for n in range(12):
        key = ("pick.reach", binding, (("pose", n),))          # a new L2 choice every time
        refused = budget.refusal(key, f"pick.reach(arm=left, object=box; pose={n})")
        if refused:
            break
        budget.started(key, f"pick.reach(arm=left, object=box; pose={n})")
        budget.finished(key, 0.1, f"box not confirmed where it was localized (try {n})")
    assert refused and budget.max_step_retries == 1          # twice the same way: refused at once
    budget = RetryBudget(per_step=3)
    for n in range(12):
        key = ("pick.reach", binding, (("pose", n),))
        if budget.refusal(key, "pick.reach(arm=left, object=box)"):
            break
        budget.started(key, "pick.reach(arm=left, object=box)")
        budget.finished(key, 0.1, ["grasp empty", "collision", "ik failed", "not found"][n % 4])
    assert n == 4 and budget.max_step_retries == 3            # 1 attempt + 3 retries, then no more
    assert "retried 3 times (budget 3)" in budget.refused[-1]
    assert budget.report()["most_retried_step"] == "pick.reach(arm=left, object=box)"


def test_a_success_ends_a_steps_row_of_failures():
    budget = RetryBudget(per_step=1)
    key = ("localize", (("object", "box"),), ())
    for _ in range(3):            # fails once, then works: a later localization is not a retry of it
        budget.started(key, "localize(object=box)")
        budget.finished(key, 0.1, "not found")
        assert budget.refusal(key, "localize(object=box)") == ""
        budget.started(key, "localize(object=box)")
        budget.finished(key, 0.1)
    assert budget.max_step_retries == 1 and budget.report()["failed_executions"] == 3


def test_budgets_count_work_not_seconds():
    """A healthy run on a busy machine is not ended by the clock: no time budget by default;
    a wall-clock timeout is the user's choice and ends the run with its own status."""
    budget = RetryBudget()
    key = ("screw", (), ())
    budget.started(key, "screw()")
    budget.finished(key, 10_000.0)                 # hours of execution
    budget.check_run()                             # no time budget: nothing raised
    assert "timeout_s" in budget.report()["budgets"] and budget.report()["budgets"]["timeout_s"] is None
    domain = two_robot_courier()
    result = plan(domain, executor=DiscreteTestExecutor(domain, {}, seed=0), retry_budget=RetryBudget(timeout_s=0.0))
    assert result.status == "timeout" and "timeout" in result.reason
    assert plan(domain, executor=DiscreteTestExecutor(domain, {}, seed=0)).success


def test_most_retries_counts_rows_of_attempts():
    assert most_retries([("a", False), ("a", False), ("a", True), ("a", True)]) == 2
    assert most_retries([("a", False), ("b", True), ("a", True), ("a", False), ("a", True)]) == 1
    assert most_retries([("a", True), ("a", True)]) == 0
