"""The fault injector: known kinds only (the error lists them), seeded, exactly once."""
import numpy as np
import pytest
from setplan_sim.faults import KINDS, FaultInjector, FaultTargets, check_kind

TARGETS = FaultTargets(("box", "lid"), ("box",), ("magazine",))


def test_the_five_kinds_and_a_clear_refusal_of_others():
    assert list(KINDS) == ["move-object", "drop-grasp", "lose-screw", "move-fixture", "bad-localization"]
    with pytest.raises(ValueError, match="unknown fault 'earthquake'.*move-object, drop-grasp"):
        check_kind("earthquake")


@pytest.mark.parametrize("kind", list(KINDS))
def test_injected_once_at_the_opportunity_drawn_from_the_seed(kind):
    draws = set()
    for seed in range(12):
        f = FaultInjector(kind, seed, TARGETS, parts=6, estimates=8)
        assert FaultInjector(kind, seed, TARGETS, parts=6, estimates=8).at == f.at     # seeded
        hits = [k for k in range(10) if f.due(kind) and not f.injected(f"step {k}", "")]
        assert hits == [f.at] and f.step == f"step {f.at}"
        assert not f.due(kind)                                   # once
        draws.add(f.at)
    assert len(draws) > 1 or kind == "drop-grasp"                # the step varies with the seed


def test_other_kinds_are_no_opportunity_and_the_record_says_what_happened():
    f = FaultInjector("lose-screw", 0, TARGETS, parts=1, estimates=8)
    assert not f.due("move-object") and f.seen == 0
    assert f.record(True) == {"kind": "lose-screw", "step": None, "detected": False, "recovered": False,
                              "injected": False, "opportunity": 0, "detail": ""}
    assert f.due("lose-screw")
    f.injected("screw(...)", "screw_0 fell")
    f.detected = True
    assert f.record(True)["recovered"] and not f.record(False)["recovered"]


def test_a_bad_estimate_is_10_to_40_cm_off():
    f = FaultInjector("bad-localization", 3, TARGETS, parts=1, estimates=8)
    for _ in range(20):
        d = np.linalg.norm(f.bad_estimate(np.eye(4))[:3, 3])
        assert 0.10 <= d <= 0.40
