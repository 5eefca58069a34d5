"""The fault engine: named kinds are presets of the fault format, seeded, acting once."""
import numpy as np
import pytest
from setplan_sim.fault_kinds import KINDS, alias, check_kind, kinds
from setplan_sim.faults import Fault, FaultTargets, preset

TARGETS = FaultTargets(("box", "lid"), ("box",), ("magazine",), kinds={"tool": ("driver",)})


def test_the_five_kinds_and_a_clear_refusal_of_others():
    assert list(KINDS) == ["move-object", "drop-grasp", "lose-part", "move-fixture", "bad-localization"]
    with pytest.raises(ValueError, match="unknown fault 'earthquake'.*move-object, drop-grasp"):
        check_kind("earthquake")


def test_a_cell_may_keep_an_older_name_for_a_kind():
    alias("lose-thing", "lose-part")
    assert check_kind("lose-thing") == "lose-part" and "lose-thing" in kinds()
    assert preset("lose-thing", TARGETS, parts=3, estimates=8).name == "lose-thing"    # the asked name is reported
    with pytest.raises(ValueError, match="no fault kind 'flood'"):
        alias("deluge", "flood")


@pytest.mark.parametrize("kind", list(KINDS))
def test_injected_once_at_the_opportunity_drawn_from_the_seed(kind):
    draws = set()
    for seed in range(12):
        spec = preset(kind, TARGETS, parts=6, estimates=8)
        f = Fault(spec, seed)
        assert Fault(spec, seed).at == f.at                      # seeded
        hits = [k for k in range(10) if f.due() and not f.injected(f"step {k}", "")]
        assert hits == [f.at] and f.step == f"step {f.at}"
        assert not f.due()                                       # once
        draws.add(f.at)
    assert len(draws) > 1 or kind == "drop-grasp"                # the step varies with the seed


def test_presets_are_faults_of_the_format():
    move = preset("move-object", TARGETS, parts=1, estimates=8)
    assert (move.action, move.kind, move.when.event, move.when.among, move.distance_m) == \
        ("move", "movable", "localize", 2, (0.02, 0.09))
    bad = preset("bad-localization", TARGETS, parts=1, estimates=8)
    assert (bad.action, bad.camera, bad.mode, bad.offset_m, bad.when.moment) == \
        ("spoil-camera", "depth", "offset", (0.10, 0.40), "picture")


def test_the_record_says_what_happened():
    f = Fault(preset("lose-part", TARGETS, parts=1, estimates=8), 0)
    assert f.record(True) == {"kind": "lose-part", "action": "detach", "target": "kind part", "step": None,
                              "detected": False, "recovered": False, "injected": False, "opportunity": 0,
                              "detail": ""}
    assert f.due()
    f.injected("screw(...)", "part fell")
    f.detected = True
    assert f.record(True)["recovered"] and not f.record(False)["recovered"]


def test_an_offset_shift_is_within_its_range():
    f = Fault(preset("bad-localization", TARGETS, parts=1, estimates=8), 3)
    for _ in range(20):
        assert 0.10 <= np.linalg.norm(f.shift(*f.spec.offset_m)) <= 0.40


def test_kinds_name_the_cells_objects():
    from types import SimpleNamespace
    cell = SimpleNamespace(objects={"box": 0, "lid": 0}, part_names=["p1", "p2"])
    assert TARGETS.names("tool") == ("driver",) and TARGETS.names("part", cell) == ("p1", "p2")
    assert TARGETS.names("body", cell) == ("box", "lid")
    with pytest.raises(ValueError, match="no objects of kind 'gizmo'.*movable, graspable, fixture, tool"):
        TARGETS.names("gizmo")
