"""Plan files read back (setplan.plan_file): a missing, empty, truncated, non-plan or other
product's file is one PlanFileError naming the file; mutations never escape as another
exception; what loads, `explain` prints."""
import copy
import json
import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from plan_mutations import GOOD_PLAN, check, mutate

from setplan.explain import explain_plan_json
from setplan.plan_file import (
    MAX_TREE_DEPTH,
    PlanFileError,
    check_plan_data,
    load_plan_json,
)

GOOD_TEXT = json.dumps(GOOD_PLAN, indent=1)


def _file(tmp_path, content, name="plan.json"):
    path = tmp_path / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    return path


def _refused(path, **kw) -> PlanFileError:
    with pytest.raises(PlanFileError) as err:
        load_plan_json(path, **kw)
    assert str(path) in str(err.value) and isinstance(err.value, ValueError)
    return err.value


def test_a_good_plan_loads_and_explains(tmp_path):
    data = load_plan_json(_file(tmp_path, GOOD_TEXT), product="widget")
    text = explain_plan_json(data)
    assert "widget@cell: success" in text and "x failed refinement of grab(a)" in text


def test_an_original_runs_plan_file_loads(tmp_path):
    """`setplan plan --no-optimize --json` writes plan_optimized null (planner.md); `setplan
    view` and `explain` read such a file, and a plan_optimized of another type is refused."""
    data = dict(copy.deepcopy(GOOD_PLAN), optimized=False, plan_optimized=None)
    assert load_plan_json(_file(tmp_path, json.dumps(data)))["plan_optimized"] is None
    err = _refused(_file(tmp_path, json.dumps(dict(data, plan_optimized=3)), "bad.json"))
    assert "plan_optimized" in str(err)


def _without(key):
    data = copy.deepcopy(GOOD_PLAN)
    data.pop(key)
    return json.dumps(data)


@pytest.mark.parametrize("content,words", [
    ("", "is empty"),
    ("  \n", "is empty"),
    (GOOD_TEXT[:200], "looks truncated"),
    ("[1, 2]", "a list"),
    ("null", "this one null"),
    ('"plan"', "a str"),
    ("{}", "missing success"),
    (_without("tree"), "missing tree"),
    (GOOD_TEXT.replace('"plan_length": 2', '"plan_length": "two"'), "plan_length"),
    (GOOD_TEXT.replace('"planning_time_s": 0.01', '"planning_time_s": NaN'), "planning_time_s"),
    (GOOD_TEXT.replace('"planning_time_s": 0.01', '"planning_time_s": 1e999'), "planning_time_s"),
    (GOOD_TEXT.replace('"success": true', '"success": 1'), "success"),
    (GOOD_TEXT.replace('"time_s": 0.001', '"time_s": null', 1), "levels.L0"),
    (GOOD_TEXT.replace('"step": "make(a)"', '"step": 3'), "tree[0].step"),
    (GOOD_TEXT.replace('"reason": "no grasp"', '"reason": []'), "failed[0]"),
    ("[" * 100000, "nested too deeply"),
    ('{"a": 1' + "0" * 5000 + "}", "unreadable value"),
    (b"\xff\xfe{", "not UTF-8"),
    ('{"optimized_domain": {}, "bases": []}', "missing success"),
])
def test_bad_plan_files_are_one_error_naming_the_file(tmp_path, content, words):
    assert words in str(_refused(_file(tmp_path, content)))


def test_a_tree_deeper_than_any_plan_is_refused(tmp_path):
    node = {"level": "L0", "step": "s", "children": []}
    data = copy.deepcopy(GOOD_PLAN)
    data["tree"] = [node]
    for _ in range(MAX_TREE_DEPTH + 2):
        node["children"] = [{"level": "L0", "step": "s", "children": []}]
        node = node["children"][0]
    assert "deeper" in str(_refused(_file(tmp_path, json.dumps(data))))


def test_missing_file_and_directory(tmp_path):
    assert "no such file" in str(_refused(tmp_path / "nothere.json"))
    assert "is a directory" in str(_refused(tmp_path))


def test_a_plan_of_another_product_is_refused_when_a_product_is_named(tmp_path):
    path = _file(tmp_path, GOOD_TEXT)
    assert "plan of product 'widget'" in str(_refused(path, product="gadget"))
    assert load_plan_json(path)["domain"] == "widget@cell"


def test_check_plan_data_works_on_data_in_memory():
    assert check_plan_data(copy.deepcopy(GOOD_PLAN)) == GOOD_PLAN
    with pytest.raises(PlanFileError, match="<plan>"):
        check_plan_data([])


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rnd=st.randoms(use_true_random=False))
def test_a_mutated_plan_file_is_loaded_or_refused_with_the_one_error(tmp_path, rnd):
    outcome, _seconds = check(mutate(rnd), tmp_path)     # how fast: bench/bench_fuzz_inputs.py
    assert not outcome.startswith("uncaught"), outcome


@settings(max_examples=100, deadline=None)
@given(data=st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5),
                         lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
                             st.sampled_from(["tree", "levels", "level", "step", "children", "failed"])
                             | st.text(max_size=4), inner, max_size=4), max_leaves=20))
def test_any_json_value_is_a_plan_or_one_error(data):
    try:
        checked = check_plan_data(data)
    except PlanFileError:
        return
    explain_plan_json(checked)


def test_the_mutator_is_deterministic_for_a_seed():
    assert mutate(random.Random(3)) == mutate(random.Random(3))


def test_a_plan_file_is_written_versioned_strict_and_whole(tmp_path):
    """write_plan_json: schema_version first, NaN/inf (strict JSON has none) as null, valid
    against the published schema with jsonschema, read back by the kernel's reader."""
    from setplan.plan_file import SCHEMA_VERSION, write_plan_json
    from setplan.testing import check_plan_file
    data = {k: v for k, v in copy.deepcopy(GOOD_PLAN).items() if k != "schema_version"}
    data["extras"] = {"from_a_plugin": {"error": float("nan"), "limit": float("inf")}}
    path = write_plan_json(tmp_path / "plan.json", data)
    text = path.read_text()
    assert text.startswith('{\n "schema_version": 1') and "NaN" not in text and "Infinity" not in text
    loaded = check_plan_file(path)
    assert loaded["schema_version"] == SCHEMA_VERSION and loaded["extras"]["from_a_plugin"] == {
        "error": None, "limit": None}
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]


def test_a_newer_format_is_refused_and_an_unversioned_one_read_as_version_1(tmp_path):
    newer = dict(copy.deepcopy(GOOD_PLAN), schema_version=2)
    assert "format version 2; this setplan reads version 1" in str(_refused(_file(tmp_path, json.dumps(newer))))
    old = {k: v for k, v in copy.deepcopy(GOOD_PLAN).items() if k not in ("schema_version", "plan_optimized")}
    for stats in old["levels"].values():
        del stats["reused"]                   # written before the levels counted reused refinements
    data = load_plan_json(_file(tmp_path, json.dumps(old), "old.json"))
    assert data["schema_version"] == 1 and data["plan_optimized"] is None and data["levels"]["L0"]["reused"] == 0
    assert "schema_version" in str(_refused(_file(tmp_path, json.dumps(dict(newer, schema_version="1")), "s.json")))


def test_a_non_finite_number_names_its_field_and_line(tmp_path):
    text = GOOD_TEXT.replace('"execution_time_s": 0.0', '"execution_time_s": -Infinity')
    message = str(_refused(_file(tmp_path, text)))
    assert "field 'execution_time_s' (line" in message and "not a finite number" in message
