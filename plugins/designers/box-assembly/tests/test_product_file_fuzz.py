"""Property tests: structure-aware mutations of the shipped product file (product_mutations)
are accepted or refused with ProductFileError naming the file, never another exception, and
each within a bounded time. bench/bench_fuzz_inputs.py runs 3000 of the same mutations."""
import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from product_mutations import check, mutate
from setplan_box_assembly.model import product_model
from setplan_box_assembly.product_file import (
    MAX_SCREWS,
    ProductFileError,
    load_product_file,
)


@settings(max_examples=200, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rnd=st.randoms(use_true_random=False))
def test_a_mutated_product_file_is_accepted_or_refused_with_the_one_error(tmp_path, rnd):
    outcome, seconds = check(mutate(rnd), tmp_path)
    assert not outcome.startswith("uncaught"), outcome
    assert seconds < 2.0


@settings(max_examples=100, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rnd=st.randoms(use_true_random=False))
def test_what_a_mutated_file_says_is_what_is_built(tmp_path, rnd):
    path = tmp_path / "m.yaml"
    path.write_bytes(mutate(rnd))
    try:
        spec = load_product_file(path, expected_name="box-assembly")
    except ProductFileError:
        return
    model = product_model(spec.default_screws, spec)
    sizes = {i["kind"]: i["size"] for i in model.instances}
    assert sizes == spec.part_sizes and 1 <= spec.min_screws <= spec.default_screws <= spec.max_screws <= MAX_SCREWS
    assert sum(i["kind"] == "screw" for i in model.instances) == spec.default_screws
    assert spec.lid_attached


def test_the_mutator_is_deterministic_for_a_seed():
    assert mutate(random.Random(7)) == mutate(random.Random(7))
