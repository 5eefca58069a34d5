"""`setplan plan --learn FILE` and `setplan rules FILE` on the installed showcase (L0-L1: fast).

A wrong rule planted in the rules file ("the box is never picked") blocks every plan: the run
says so, plans again without the rules, retracts the rule with a message, finds the plan and
writes the file back with the rule retracted (and kept, with its note)."""
from __future__ import annotations

import json

import yaml

from setplan.cli import main

WRONG = {"adopt_after": 3, "rules": [
    {"id": "r1", "operator": "pick", "level": "L1", "status": "adopted", "reason": "planted by a test",
     "evidence": 5, "condition": {"object": {"base": "Object", "roles": {"kind": {"is": "box"}}}}}]}


def test_a_planted_wrong_rule_is_retracted_and_the_plan_found(tmp_path, capsys):
    rules, out = tmp_path / "rules.yaml", tmp_path / "plan.json"
    rules.write_text(yaml.safe_dump(WRONG))
    code = main(["plan", "--screws", "1", "--levels", "L0,L1", "--no-optimize", "-q",
                 "--learn", str(rules), "--json", str(out)])
    err = capsys.readouterr().err
    assert code == 0
    assert "no plan with the learned rules" in err
    assert "retracted rule r1" in err and "pick(arm=" in err and "which it forbids" in err
    data = json.loads(out.read_text())
    assert data["success"] and data["valid"]
    assert any(s["operator"] == "pick" and s["bindings"].get("object") == "box" for s in data["plan"])
    kept = yaml.safe_load(rules.read_text())["rules"]
    assert [(r["id"], r["status"]) for r in kept] == [("r1", "retracted")]
    assert "which it forbids" in kept[0]["note"] and kept[0]["evidence"] == 5

    assert main(["rules", str(rules)]) == 0
    listed = capsys.readouterr().out
    assert "r1 [retracted] L1 pick" in listed and "evidence 5" in listed


def test_a_rules_file_that_is_not_one_is_refused_and_left_alone(tmp_path, capsys):
    rules = tmp_path / "rules.yaml"
    rules.write_text("rules: 3\n")
    assert main(["plan", "--screws", "1", "--levels", "L0,L1", "-q", "--learn", str(rules)]) == 2
    assert str(rules) in capsys.readouterr().err
    assert rules.read_text() == "rules: 3\n"
    assert main(["rules", str(rules)]) == 2


RIGHT = {"rules": [
    {"id": "r1", "operator": "place", "level": "L1", "status": "adopted", "reason": "release pose in collision",
     "evidence": 3, "condition": {"arm": {"base": "Manipulator", "roles": {"grasp": {"is": "bottom"}}}}}]}


def test_a_rule_on_the_original_operator_holds_in_the_harmonized_domain(tmp_path, capsys):
    """The rule is folded in before the harmonizer wraps `place`: the wrapper hands it the
    original binding, so it prunes there too (the arm holding the box from below hands it over
    first), and the plan stays valid in the original domain."""
    rules, out = tmp_path / "rules.yaml", tmp_path / "plan.json"
    rules.write_text(yaml.safe_dump(RIGHT))
    assert main(["plan", "--screws", "2", "--levels", "L0,L1", "-q", "--learn", str(rules), "--json", str(out)]) == 0
    with_rule = json.loads(out.read_text())
    assert main(["plan", "--screws", "2", "--levels", "L0,L1", "-q", "--json", str(out)]) == 0
    without = json.loads(out.read_text())
    capsys.readouterr()
    assert with_rule["optimized"] and with_rule["valid"]
    assert with_rule["plan_length"] > without["plan_length"]
    (kept,) = yaml.safe_load(rules.read_text())["rules"]
    assert kept["status"] == "adopted" and kept["pruned"] > 0
    assert with_rule["extras"]["learning"]["pruned"]["r1"]
