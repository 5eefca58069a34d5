"""Faults injected into executed runs (setplan_sim.faults) are noticed by sensing and recovered
by re-planning; success is the cell's own verdict. The runs share the session's SimCell."""
import numpy as np
import pytest
from setplan_sim.executor import SimExecutor

from setplan import Kernel
from setplan.planning import plan


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


def _domain(kernel, seed=0):
    return kernel.compose("box-assembly", levels=["L0", "L1", "L2"], screws=1, noise=0.05, seed=seed)


def test_an_unknown_fault_is_refused_with_the_kinds(kernel):
    with pytest.raises(ValueError, match="unknown fault 'flood'; its fault kinds: move-object, drop-grasp"):
        SimExecutor(_domain(kernel), fault="flood")


def test_the_goal_is_judged_in_the_cell(kernel, cell):
    ex = SimExecutor(_domain(kernel), seed=0, cell=cell)       # nothing ran: the lid lies on the table
    rep = ex.report()
    assert ex.goal_holds() is False and rep["goal_in_sim"] is False
    assert rep["goal_check"]["lid_on_box"] is False and rep["faults"] == [] and rep["max_step_retries"] == 0


def test_an_estimate_far_off_is_rejected_and_taken_again(kernel, cell):
    domain = _domain(kernel)
    ex = SimExecutor(domain, seed=0, cell=cell, fault="bad-localization")
    ex.fault.at = 0                                            # the first estimate of the first picture
    ex.observe(domain.initial)
    rep = ex.report()
    assert rep["faults"][0]["injected"] and rep["faults"][0]["detected"]
    assert rep["rejected_estimates"][0]["error_mm"] > 50        # the injected one, 10-40 cm off
    accepted = {r["object"] for r in rep["localization"]}
    assert accepted == {"box", "lid", "screwdriver", "magazine"}
    assert all(r["error_mm"] < 10 for r in rep["localization"])


@pytest.mark.parametrize("fault", ["drop-grasp", "lose-screw"])
def test_a_fault_is_detected_and_recovered(kernel, cell, fault):
    domain = _domain(kernel)
    ex = SimExecutor(domain, seed=0, cell=cell, fault=fault)
    result = plan(domain, executor=ex)
    rep = ex.report()
    f = rep["faults"][0]
    assert f["injected"] and f["detected"] and f["recovered"], rep["events"]
    assert result.success, result.reason
    assert rep["goal_in_sim"] is True and rep["goal_check"]["screws_in_box"] == 1
    assert 1 <= rep["max_step_retries"] <= 3
    assert result.extras["retries"]["max_step_retries"] == rep["max_step_retries"]
    failed = [s for s in rep["steps"] if not s["ok"]]
    assert failed and all(np.isfinite(s["wall_s"]) for s in failed)
