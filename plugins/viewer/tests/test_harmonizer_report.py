"""The viewer shows the harmonizer's report from the plan file; it recomposes the domain only
for plan files written before the report travelled with the plan."""
from __future__ import annotations

from setplan_viewer.page import harmonizer_report

from setplan import Kernel


def test_the_report_comes_from_the_plan_file_without_a_kernel():
    plan = Kernel.discover().run("box-assembly", levels=["L0", "L1"], screws=1).to_json()
    report, source = harmonizer_report(plan, kernel=None)
    assert source == "plan JSON" and report == plan["extras"]["optimization"]


def test_an_older_plan_file_without_it_says_so():
    report, source = harmonizer_report({"optimized": True, "extras": {}}, kernel=None)
    assert report is None and source == "not in the plan JSON"
