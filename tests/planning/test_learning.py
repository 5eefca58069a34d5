"""Rules learned from failed refinements (planning/learning.py), on a small two-level domain.

chutes: crates go from the dock to the yard. On L1 a crate is slid down the chute (cheap) or
carried (dearer); on L2, a black box, the chute jams for heavy crates. Without rules every
heavy crate costs a backtrack; with learning, after `adopt_after` jams the rule "slide is not
refined where the crate is heavy" is adopted and the later crates are carried at once.
"""
from __future__ import annotations

import pytest
import yaml

from setplan import BLACK_BOX, Composite, Domain, Everything, FiniteSet, InputRole, Instance, Operator, OutputRole
from setplan.concepts import ConceptBase
from setplan.operators import OperatorFailure
from setplan.planning import plan
from setplan.planning.learning import Learner
from setplan.planning.lifting import concept, generalize_binding, lift_binding, matches_binding
from setplan.planning.rules_file import RulesFileError, load_rules
from setplan.state import State

SYM = Everything("Symbol")
AT_DOCK = Composite("Crate", {"at": FiniteSet("Symbol", ["dock"])}, name="crate at the dock")
MOVED = Composite("Crate", {"at": FiniteSet("Symbol", ["yard"]), "by": SYM}, name="crate in the yard")


def _moved_by(how: str):
    return lambda b, ctx: {"crate": b["crate"].with_roles(at="yard", by=how)}


def _heavy(crate: Instance) -> bool:
    return crate["weight"] == "heavy"


def _chute(jams):
    def slide(b, ctx):
        if jams(b["crate"]):
            raise OperatorFailure("slide: the chute jams", detail={"what": "chute jammed", "crate": b["crate"].id})
        return {"crate": b["crate"].with_roles(at="yard", by="slide")}
    return slide


def chutes(crates: dict[str, str], learner: Learner | None = None, jams=_heavy) -> Domain:
    """Crates (id -> weight) at the dock; the goal: all in the yard. `jams`: where the chute
    jams on L2 (a heavy crate, by default)."""
    ops = [
        Operator("slide", "L1", (InputRole("crate", AT_DOCK),), (OutputRole("crate", MOVED),), _moved_by("slide")),
        Operator("carry", "L1", (InputRole("crate", AT_DOCK),), (OutputRole("crate", MOVED),), _moved_by("carry"),
                 cost=3.0),
        Operator("slide", "L2", (InputRole("crate", AT_DOCK),), (OutputRole("crate", MOVED),), _chute(jams),
                 kind=BLACK_BOX),
        Operator("carry", "L2", (InputRole("crate", AT_DOCK),), (OutputRole("crate", MOVED),), _moved_by("carry"),
                 kind=BLACK_BOX),
    ]
    if learner is not None:
        ops = learner.fold(ops)
    initial = State([Instance("Crate", cid, {"at": "dock", "weight": w, "by": None}) for cid, w in crates.items()])
    goal = [Composite("Crate", {"at": FiniteSet("Symbol", ["yard"])}, ids=[cid]) for cid in crates]
    return Domain("chutes", {"Crate": ConceptBase("Crate")}, ["L1", "L2"], ops, initial, goal)


CRATES = {f"c{k}": "heavy" if k % 2 else "light" for k in range(1, 9)}     # four heavy, four light


def test_lifted_condition_names_no_identity_and_matches_its_instance():
    crate = Instance("Crate", "c7", {"at": "dock", "weight": "heavy", "size": (0.3, 0.2), "tags": ("a", "b")})
    cond = lift_binding({"crate": crate})
    assert "c7" not in repr(cond)                    # lifted from the instance
    assert "size" not in cond["crate"]["roles"]      # continuous values are no concept-level condition
    assert matches_binding(cond, {"crate": crate})
    assert concept(cond["crate"]).contains(crate)    # the kernel's own membership agrees
    other = crate.with_roles(weight="light")
    assert not matches_binding(cond, {"crate": other})
    wider = generalize_binding(cond, lift_binding({"crate": other}))
    assert "weight" not in wider["crate"]["roles"] and matches_binding(wider, {"crate": other})


def test_learning_within_a_run_cuts_backtracks_and_keeps_the_plan_valid():
    off = plan(chutes(CRATES))
    learner = Learner(adopt_after=2)
    on = plan(chutes(CRATES, learner), learner=learner)
    assert off.success and on.success
    assert off.backtracks >= 4                   # every heavy crate jams at least once
    assert on.backtracks == 2                    # two jams, then the rule
    rule = next(r for r in learner.rules if r.status == "adopted")
    assert (rule.operator, rule.level, rule.reason, rule.evidence) == ("slide", "L1", "chute jammed", 2)
    assert rule.condition["crate"]["roles"]["weight"] == {"is": "heavy"}
    assert rule.pruned > 0 and any("adopted rule" in e for e in learner.events)
    assert sorted(s.operator.name for s in on.plan) == sorted(s.operator.name for s in off.plan)


def test_rules_carried_to_a_bigger_problem_prune_from_the_start(tmp_path):
    path = tmp_path / "rules.yaml"
    first = Learner(adopt_after=2)
    plan(chutes({"a1": "heavy", "a2": "heavy", "a3": "light"}, first), learner=first)
    first.save(path)
    data = yaml.safe_load(path.read_text())
    assert all("evidence" in r and r["first_seen"] and r["last_seen"] for r in data["rules"])
    carried = Learner.from_file(path)
    result = plan(chutes(CRATES, carried), learner=carried)
    assert result.success and result.backtracks == 0      # other ids, more crates: the same concept


def test_a_candidate_that_a_refined_step_meets_is_dropped():
    learner = Learner(adopt_after=2)
    # the chute jams once, on one particular crate: a failure of that situation, not of a
    # concept; the next crate like it slides, and the candidate goes
    result = plan(chutes({"c1": "light", "c2": "light"}, learner, jams=lambda c: c.id == "c1"), learner=learner)
    assert result.success and result.backtracks >= 1
    assert learner.rules == []
    assert any(e.startswith("dropped candidate rule r1") for e in learner.events)


def test_a_wrong_rule_is_retracted_with_a_message_and_the_plan_found(tmp_path):
    path = tmp_path / "rules.yaml"
    wrong = {"id": "r1", "operator": "carry", "level": "L1", "status": "adopted", "reason": "planted",
             "evidence": 9, "condition": {"crate": {"base": "Crate", "roles": {"weight": {"is": "heavy"}}}}}
    path.write_text(yaml.safe_dump({"adopt_after": 2, "rules": [wrong]}))
    learner = Learner.from_file(path)
    from setplan.planning.learning import plan_with_rules
    crates = {"h1": "heavy", "l1": "light"}
    result = plan_with_rules(lambda: plan(chutes(crates, learner), learner=learner), learner)
    assert result.success
    assert "carry" in [s.operator.name for s in result.plan]
    r1 = next(r for r in learner.rules if r.id == "r1")
    assert r1.status == "retracted" and "which it forbids" in r1.note
    assert any(e.startswith("retracted rule r1") for e in learner.events)
    assert any("planning again without them" in e for e in learner.events)
    learner.save(path)
    assert load_rules(path)[0][0].status == "retracted"      # and so it stays
    again = Learner.from_file(path)
    assert plan(chutes(crates, again), learner=again).success


@pytest.mark.parametrize("text, words", [("rules: 3", "'rules' list"), ("rules: [{id: r1}]", "lacks"),
                                          (": : :", "not a readable YAML")])
def test_a_bad_rules_file_is_an_error_naming_it(tmp_path, text, words):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(RulesFileError, match=words) as info:
        load_rules(path)
    assert str(path) in str(info.value)
