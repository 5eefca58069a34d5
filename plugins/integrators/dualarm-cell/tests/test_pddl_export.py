"""The PDDL export parses with a PyPI PDDL parser and matches the model's size."""
import pytest
from pddl import parse_domain, parse_problem

from setplan import Kernel


@pytest.mark.parametrize("optimize", [False, True])
@pytest.mark.parametrize("n", [1, 4])
def test_export_parses_and_matches_the_model(tmp_path, n, optimize):
    kernel = Kernel.discover()
    domain = kernel.compose("box-assembly", levels=["L0", "L1"], screws=n, optimize=optimize)
    paths = kernel.exporter("pddl")(domain, "L1", tmp_path)
    pddl_domain, pddl_problem = parse_domain(paths[0]), parse_problem(paths[1])
    original = domain.original or domain
    assert len(pddl_domain.actions) == len({op.name for op in original.operators_at("L1")})
    assert len(pddl_problem.objects) == len(original.initial)
    assert len(pddl_problem.goal.operands) == n + 2
