"""setplan.json_schema agrees with the reference validator (jsonschema) on the plan schema:
on plan files the commands write, on mutations of them and on arbitrary JSON values; a
schema using a keyword outside its subset is refused instead of half-checked."""
from __future__ import annotations

import copy
import json
import random
import sys
from pathlib import Path

import jsonschema
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from plan_mutations import GOOD_PLAN, VALUES

from setplan.json_schema import Schema
from setplan.plan_file import SCHEMA_FILE, plan_schema

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = json.loads(SCHEMA_FILE.read_text())
REFERENCE = jsonschema.Draft7Validator(SCHEMA)
VIEWER_DATA = ROOT / "plugins/viewer/tests/data"


def _agree(value) -> bool:
    """Whether both validators say the same; returns the verdict."""
    ours = plan_schema().first_error(value)
    theirs = REFERENCE.is_valid(value)
    assert (ours is None) == theirs, (ours, jsonschema.exceptions.best_match(REFERENCE.iter_errors(value)))
    return theirs


def test_the_published_schema_is_the_one_the_kernel_reads():
    assert SCHEMA_FILE.resolve() == (ROOT / "docs/schema/plan.schema.json").resolve()
    jsonschema.Draft7Validator.check_schema(SCHEMA)


def _executed_plan() -> dict:
    """The committed executed one-screw L0-L2 plan (viewer fixture) with the scene a cell writes."""
    sys.path.insert(0, str(VIEWER_DATA.parent))
    try:
        from conftest import with_scene
    finally:
        sys.path.pop(0)
    data = with_scene(json.loads((VIEWER_DATA / "plan_1screw_executed.json").read_text()))
    data.update(schema_version=1, plan_optimized=None)        # the fixture predates both
    for stats in data["levels"].values():
        stats.setdefault("reused", 0)
    return data


def test_a_plan_with_trajectories_scene_and_execution_is_valid_for_both():
    assert _agree(_executed_plan())


def _mutated(base: dict, rnd: random.Random) -> dict:
    data = copy.deepcopy(base)
    for _ in range(rnd.randint(1, 3)):
        parent, key = None, None
        node = data
        for _depth in range(rnd.randint(1, 8)):            # walk down a random path
            keys = list(node) if isinstance(node, dict) else list(range(len(node)))
            if not keys:
                break
            parent, key = node, rnd.choice(keys)
            node = parent[key]
            if not isinstance(node, (dict, list)) or rnd.random() < 0.2:
                break
        if parent is None:
            continue
        if isinstance(parent, dict) and rnd.random() < 0.3:
            parent.pop(key)
        else:
            parent[key] = copy.deepcopy(rnd.choice(VALUES))
    return data


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_both_validators_agree_on_mutated_plans(seed):
    rnd = random.Random(seed)
    base = GOOD_PLAN if seed % 2 else _EXECUTED
    _agree(json.loads(json.dumps(_mutated(base, rnd), allow_nan=True)))


_EXECUTED = _executed_plan()


@settings(max_examples=200, deadline=None)
@given(data=st.recursive(st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False)
                         | st.text(max_size=5),
                         lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
                             st.sampled_from(["tree", "levels", "level", "step", "children", "failed",
                                              "schema_version", "plan", "extras", "scene"])
                             | st.text(max_size=4), inner, max_size=4), max_leaves=20))
def test_both_validators_agree_on_any_json_value(data):
    _agree(data)


def test_the_first_error_names_the_field_path():
    data = copy.deepcopy(GOOD_PLAN)
    data["tree"][0]["children"][0]["level"] = 3
    assert plan_schema().first_error(data) == ("tree[0].children[0].level", "must be a string, got 3")
    data = copy.deepcopy(GOOD_PLAN)
    del data["levels"]["L1"]["time_s"]
    assert plan_schema().first_error(data) == ("levels.L1", "missing time_s")


@pytest.mark.parametrize("schema,words", [
    ({"oneOf": [{"type": "string"}]}, "outside the subset"),
    ({"properties": {"a": {"pattern": "x"}}}, "outside the subset"),
    ({"$ref": "#/definitions/nothere"}, "not one of its definitions"),
])
def test_a_schema_beyond_the_subset_is_refused(schema, words):
    with pytest.raises(ValueError, match=words):
        Schema(schema)
