"""Fault files: every documented example loads; a bad entry is refused naming file and entry."""
import re
from pathlib import Path

import pytest
from setplan_sim.fault_file import FaultFileError, load_fault_file, parse_faults

DOCS = Path(__file__).resolve().parents[4] / "docs"
EXAMPLES = re.findall(r"```yaml\n(.*?)```", (DOCS / "execution.md").read_text(), re.S)
SWEEP = sorted((DOCS / "results" / "faults" / "faults").glob("*.yaml"))


def test_the_docs_have_examples():
    assert len(EXAMPLES) >= 4 and len(SWEEP) >= 5


@pytest.mark.parametrize("text", EXAMPLES, ids=[f"example-{i}" for i in range(len(EXAMPLES))])
def test_every_documented_example_loads(tmp_path, text):
    path = tmp_path / "faults.yaml"
    path.write_text(text)
    faults = load_fault_file(path)
    assert faults and all(f.action and f.when.moment for f in faults)


@pytest.mark.parametrize("path", SWEEP, ids=[p.stem for p in SWEEP])
def test_every_sweep_file_loads(path):
    assert load_fault_file(path)


def test_a_fault_is_when_what_which_and_how_much():
    (f,) = parse_faults({"faults": [{"name": "turned", "when": {"after": "localize", "occurrence": 2}, "do": "move",
                                     "target": {"kind": "movable"}, "distance_m": [0.03, 0.06],
                                     "angle_deg": 30}]}, "f.yaml")
    assert (f.name, f.when.moment, f.when.skill, f.when.occurrence, f.kind, f.distance_m, f.angle_deg) == \
        ("turned", "after", "localize", 2, "movable", (0.03, 0.06), (30.0, 30.0))
    (g,) = parse_faults([{"when": {"before_step": 3}, "do": "spoil-camera", "mode": "empty", "pictures": 2}], "g")
    assert (g.name, g.when.step, g.camera, g.mode, g.pictures) == ("fault-1", 3, "depth", "empty", 2)
    (h,) = parse_faults([{"when": {"after_event": "attach", "occurrence": {"among": 4}}, "do": "detach",
                          "from": "tool", "target": {"kind": "part"}}], "h")
    assert (h.when.event, h.when.among, h.detach_from) == ("attach", 4, "tool")


@pytest.mark.parametrize("entry, message", [
    ({"when": {"after": "pick"}, "do": "explode", "target": "box"}, r"f.yaml: fault 1: 'do' must be one of move"),
    ({"name": "x", "when": {"after": "pick"}, "do": "detach", "target": "box"},
     r"f.yaml: fault 1 \(x\): detach needs 'from': one of gripper, tool, seat, got None"),
    ({"when": {"after": "pick", "before": "place"}, "do": "remove", "target": "box"}, r"exactly one of after"),
    ({"when": {"after_step": 0}, "do": "remove", "target": "box"}, r"after_step must be a whole number >= 1"),
    ({"when": {"after_event": "explode"}, "do": "remove", "target": "box"}, r"after_event must be one of close"),
    ({"when": {"picture": 1}, "do": "remove", "target": "box"}, r"for spoil-camera faults only"),
    ({"when": {"after": "pick"}, "do": "move", "target": "box"}, r"distance_m must be a number or \[low, high\]"),
    ({"when": {"after": "pick"}, "do": "move", "target": "box", "distance_m": [0.09, 0.02]}, r"low <= high"),
    ({"when": {"after": "pick"}, "do": "remove", "target": {"name": "box"}}, r"'target' must be an object's name"),
    ({"when": {"after": "pick"}, "do": "remove", "target": "box", "to": [1, 2]}, r"to has no meaning for 'do: remove'"),
    ({"when": {"after": "pick"}, "do": "teleport", "target": "box", "to": [1]}, r"teleport needs 'to'"),
    ({"when": {"after": "pick"}, "do": "spoil-camera", "camera": "sonar"}, r"camera must be one of depth, wrist"),
    ({"when": {"after": "pick"}, "do": "remove", "target": "box", "colour": "red"}, r"unknown key\(s\) \['colour'\]"),
])
def test_a_bad_entry_is_refused_naming_file_and_entry(entry, message):
    with pytest.raises(FaultFileError, match=message):
        parse_faults({"faults": [entry]}, "f.yaml")


def test_a_bad_file_is_refused_naming_it(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("faults: [\n")
    with pytest.raises(FaultFileError, match=r"bad.yaml: not valid YAML"):
        load_fault_file(bad)
    with pytest.raises(FaultFileError, match=r"missing.yaml: cannot read the fault file"):
        load_fault_file(tmp_path / "missing.yaml")
    for data, message in [({"fault": []}, "unknown top-level key"), ({"faults": []}, "non-empty list"),
                          ([{"name": "a", "when": {"after": "p"}, "do": "remove", "target": "b"}] * 2,
                           "names must differ; repeated: a")]:
        with pytest.raises(FaultFileError, match=message):
            parse_faults(data, "f.yaml")
    bad.write_text("!!python/object/apply:os.system ['true']\n")        # safe_load only
    with pytest.raises(FaultFileError, match="not valid YAML"):
        load_fault_file(bad)


def test_a_held_object_shifts_in_the_hand_by_an_offset_in_the_gripper():
    (f,) = parse_faults([{"when": {"after": "assemble"}, "do": "shift-in-hand", "target": {"kind": "graspable"},
                          "shift_m": [0.015, 0, 0], "angle_deg": [5, 10]}], "s.yaml")
    assert (f.action, f.kind, f.shift_m, f.angle_deg) == ("shift-in-hand", "graspable", (0.015, 0.0, 0.0), (5.0, 10.0))
    with pytest.raises(FaultFileError, match=r"s.yaml: fault 1: shift-in-hand needs 'shift_m': \[dx, dy, dz\]"):
        parse_faults([{"when": {"after": "pick"}, "do": "shift-in-hand", "target": "box", "shift_m": 0.02}], "s.yaml")
    with pytest.raises(FaultFileError, match=r"shift_m has no meaning for 'do: move'"):
        parse_faults([{"when": {"after": "pick"}, "do": "move", "target": "box", "distance_m": 0.02,
                       "shift_m": [0, 0, 0.01]}], "s.yaml")
