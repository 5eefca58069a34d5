"""Fast Downward and unified-planning on the export: optimal lengths and each other's plans.

seq-opt-lmcut's optimal plan length on the export equals setplan's optimized L0-L1 plan
length; unified-planning's validator accepts setplan's plan written as PDDL actions, setplan's
validator accepts Fast Downward's plan read back as steps, and both reject a plan with a step
left out or repeated (a repeated localize is the re-localization the model forbids).
"""
from functools import cache

import pytest

up = pytest.importorskip("unified_planning")
pytest.importorskip("up_fast_downward")

from setplan_pddl import build, pddl_from_steps, steps_from_pddl
from unified_planning.io import PDDLReader
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import OneshotPlanner, PlanValidator, get_environment

from setplan import Kernel
from setplan.planning import StepRef, plan, validate_plan

get_environment().credits_stream = None


@cache
def kernel():
    return Kernel.discover()


@cache
def case(n: int, optimize: bool, tmp: str):
    """The domain, its export as UP problem, setplan's plan and seq-opt-lmcut's plan."""
    from pathlib import Path
    domain = kernel().compose("box-assembly", levels=["L0", "L1"], screws=n, optimize=optimize)
    out = Path(tmp) / f"{n}-{optimize}"
    kernel().exporter("pddl")(domain, "L1", out)
    problem = PDDLReader().parse_problem(str(out / "domain.pddl"), str(out / "problem.pddl"))
    with OneshotPlanner(name="fast-downward", params={"fast_downward_alias": "seq-opt-lmcut"}) as planner:
        fd = planner.solve(problem, timeout=120)
    assert fd.plan is not None, fd.status
    fd_plan = [(a.action.name, tuple(str(p) for p in a.actual_parameters)) for a in fd.plan.actions]
    result = plan(domain)
    assert result.success
    return domain, build(domain), problem, [StepRef.of(s) for s in result.plan], fd_plan


@pytest.fixture(scope="module")
def tmp(tmp_path_factory):
    return str(tmp_path_factory.mktemp("pddl-fd"))


@cache
def validator(kind):
    return PlanValidator(problem_kind=kind)


def up_valid(problem, actions) -> bool:
    ups = SequentialPlan([ActionInstance(problem.action(a), [problem.object(x) for x in args])
                          for a, args in actions])
    return validator(problem.kind).validate(problem, ups).status.name == "VALID"


@pytest.mark.parametrize("n", range(1, 9))
def test_lmcut_optimal_length_equals_setplans_optimized_plan(tmp, n):
    _, _, _, steps, fd_plan = case(n, True, tmp)
    assert len(fd_plan) == len(steps)


@pytest.mark.parametrize("n", [1, 4])
def test_original_export_has_the_same_optimum(tmp, n):
    steps_opt = case(n, True, tmp)[3]
    steps_orig, fd_plan = case(n, False, tmp)[3:]
    assert len(fd_plan) == len(steps_opt)
    # the hierarchical plan of the original domain is longer: its L0 steps hand the box
    # down as a top-level instance, so each L1 refinement puts it on the table
    assert len(steps_orig) > len(fd_plan)


@pytest.mark.parametrize("optimize", [True, False])
@pytest.mark.parametrize("n", [1, 3, 8])
def test_each_validator_accepts_the_others_plan(tmp, n, optimize):
    domain, export, problem, steps, fd_plan = case(n, optimize, tmp)
    report = validate_plan(domain, steps_from_pddl(fd_plan, export.names()), level="L1")
    assert report.valid, report.problem
    assert up_valid(problem, pddl_from_steps(export, steps))
    assert up_valid(problem, fd_plan)


@pytest.mark.parametrize("optimize", [True, False])
def test_both_validators_reject_a_missing_or_repeated_step(tmp, optimize):
    domain, export, problem, steps, fd_plan = case(2, optimize, tmp)
    actions, names = pddl_from_steps(export, steps), export.names()
    for k in range(len(steps)):
        missing, repeated = steps[:k] + steps[k + 1:], steps[:k + 1] + steps[k:]
        assert not validate_plan(domain, missing, level="L1").valid, k
        assert not validate_plan(domain, repeated, level="L1").valid, k
    # unified-planning's validator simulates in Python: every third position
    for k in range(0, len(actions), 3):
        assert not up_valid(problem, actions[:k] + actions[k + 1:]), k
        assert not up_valid(problem, actions[:k + 1] + actions[k:]), k
    # Fast Downward's plan, mutated, read back as steps
    for k in (0, len(fd_plan) // 2, len(fd_plan) - 1):
        assert not validate_plan(domain, steps_from_pddl(fd_plan[:k] + fd_plan[k + 1:], names), level="L1").valid
        assert not validate_plan(domain, steps_from_pddl(fd_plan[:k + 1] + fd_plan[k:], names), level="L1").valid
    first_localize = next(k for k, (a, _) in enumerate(actions) if a == "localize")
    assert not up_valid(problem, actions[:first_localize + 1] + actions[first_localize:])
