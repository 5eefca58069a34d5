"""The assembly cell on L0-L1, both domains: valid plans, and the paper's loops (figure 5).

Without L2 the loops of figure 5 need the cell's L1 shortcut (l1_shortcuts=True: a box held
from below cannot be set down upright by that arm); without it L1 alone proposes the direct
placement that L2 then refutes (tests/geometry/test_l2_network.py)."""
from collections import Counter

import pytest

from setplan import Kernel
from setplan.cli import plan_once

OPTIMIZED_LOOP = Counter({"localize_fixture": 1, "pick_screw": 1, "screw": 1})
ORIGINAL_LOOP = OPTIMIZED_LOOP + Counter({"place_tool": 1, "handover": 2, "place": 1, "localize": 1, "pick": 1,
                                          "localize_tool": 1, "pick_tool": 1})


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


@pytest.fixture(scope="module")
def results(kernel):
    out = {}
    for n in range(1, 9):
        for optimize in (False, True):
            out[n, optimize] = plan_once(kernel, "box-assembly", {"screws": n, "l1_shortcuts": True}, optimize,
                                         ["L0", "L1"], 0)
    return out


@pytest.mark.parametrize("n", range(1, 9))
@pytest.mark.parametrize("optimize", [False, True])
def test_every_plan_is_valid_for_the_original_domain(results, n, optimize):
    from setplan.planning import validate_tree
    domain, result, report = results[n, optimize]
    assert result.success, result.reason
    assert report is not None and report.valid, report.problem
    assert validate_tree(result).valid       # every refinement meets the paper's relation


@pytest.mark.parametrize("n", range(1, 9))
def test_optimized_plan_is_never_longer(results, n):
    assert results[n, True].result.plan_length <= results[n, False].result.plan_length


def _loop(result, screw_index: int) -> Counter:
    """Operator names of the L1 refinement of L0 step insert_screw(screw_index)."""
    nodes = [node for node in result.tree if node.step is not None
             and node.step.operator.name == "insert_screw"
             and node.step.binding["screw"].id == f"screw_{screw_index:02d}"]
    assert len(nodes) == 1
    return Counter(child.step.operator.name for child in nodes[0].children)


@pytest.mark.parametrize("n", range(2, 9))
def test_each_further_screw_adds_only_the_small_loop_when_optimized(results, n):
    result = results[n, True].result
    for i in range(2, n + 1):
        assert _loop(result, i) == OPTIMIZED_LOOP
    assert result.plan_length - results[n - 1, True].result.plan_length == sum(OPTIMIZED_LOOP.values())


@pytest.mark.parametrize("n", range(2, 9))
def test_the_original_domain_repeats_the_large_loop(results, n):
    result = results[n, False].result
    for i in range(2, n + 1):
        assert _loop(result, i) == ORIGINAL_LOOP
    assert result.plan_length - results[n - 1, False].result.plan_length == sum(ORIGINAL_LOOP.values())


def test_the_optimized_plan_puts_the_box_down_only_at_the_end(results):
    result = results[4, True].result
    names = [s.operator.name for s in result.plan]
    assert names.count("place") == 1 and names[-1] == "place"
    closing = [n for n in result.tree if n.step is None and n.label == "close goal"]
    assert len(closing) == 1


def test_the_overall_goal_stays_firm(kernel):
    """With the held box as an Object instance, the goal still needs the box set down."""
    domain = kernel.compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1"], screws=1)
    from setplan.planning import plan
    result = plan(domain)
    assert result.success
    assert domain.goal_holds(result.final_state)
    before_closing = [n for n in result.tree if n.step is not None][-1]
    assert before_closing.children[-1].step.operator.name == "screw"


@pytest.mark.parametrize("n", [1, 2, 3])
def test_optimized_plan_is_as_short_as_the_shortest_flat_plan(kernel, results, n):
    """Uniform-cost search on L1 alone (no hierarchy) gives the optimal flat plan."""
    from setplan.planning import plan
    flat = plan(kernel.compose("box-assembly", cell="dualarm-cell", levels=["L1"], screws=n, optimize=False,
                                l1_shortcuts=True), heuristic="blind")
    assert flat.success
    assert results[n, True].result.plan_length == flat.plan_length
    assert results[n, False].result.plan_length > flat.plan_length
