"""PlanResult.status is a PlanStatus: a str enum, so comparisons and JSON read as before."""
from __future__ import annotations

import json
import pickle

import pytest
from domains import courier

from setplan import Composite
from setplan.planning import Limits, PlanResult, PlanStatus, plan


def test_the_values_are_the_documented_names():
    assert [s.value for s in PlanStatus] == ["success", "no-plan", "unreachable", "limit", "timeout", "failed"]
    assert all(isinstance(s, str) and f"{s}" == s.value == str(s) for s in PlanStatus)


@pytest.mark.parametrize("run, status", [
    (lambda: plan(courier()), PlanStatus.SUCCESS),
    (lambda: plan(courier(), limits=Limits(max_expansions=1)), PlanStatus.LIMIT),
    (lambda: plan(courier(), limits=Limits(max_time_s=0.0)), PlanStatus.TIMEOUT),
])
def test_the_planner_reports_members(run, status):
    result = run()
    assert result.status is status and result.status == status.value
    data = json.loads(json.dumps(result.to_json()))
    assert data["status"] == status.value and type(result.to_json()["status"]) is str


def test_unreachable_and_what_a_literal_becomes():
    domain = courier()
    domain.goal = domain.goal + [Composite("Trophy", name="gold trophy")]
    assert plan(domain).status is PlanStatus.UNREACHABLE
    assert PlanResult("no-plan").status is PlanStatus.NO_PLAN and not PlanResult("failed").success
    assert pickle.loads(pickle.dumps(PlanResult("limit"))).status is PlanStatus.LIMIT   # worker processes
    with pytest.raises(ValueError, match="'solved' is not a valid PlanStatus"):
        PlanResult("solved")
