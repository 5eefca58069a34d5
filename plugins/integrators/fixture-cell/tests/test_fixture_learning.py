"""The fixture cell learns with the kernel's learner, which names no cell: at 20 cm noise the
box can lie out of the single arm's reach for a grasp, and a rules file that adopts after one
failure turns that into a rule about this cell's own `pick`. Such a rule is wrong (the box is
picked once it is localized where it lies), so it blocks every plan: the run plans again
without it, retracts it with its reason, and the plan is found and valid."""
from __future__ import annotations

import yaml

from setplan.kernel import Kernel
from setplan.run import plan_once


def test_the_fixture_cell_learns_and_retracts_its_own_rule(tmp_path):
    rules = tmp_path / "rules.yaml"
    rules.write_text(yaml.safe_dump({"adopt_after": 1, "rules": []}))
    run = plan_once(Kernel.discover(), "box-assembly", {"screws": 1}, True, ["L0", "L1", "L2"], 0,
                    cell="fixture-cell", noise=0.2, learn=str(rules))
    assert run.result.success and run.valid
    learning = run.result.extras["learning"]
    assert any(e.startswith("adopted rule r1: pick") for e in learning["events"])
    assert any("planning again without them" in e for e in learning["events"])
    saved = yaml.safe_load(rules.read_text())["rules"]
    r1 = next(r for r in saved if r["id"] == "r1")
    assert r1["operator"] == "pick" and r1["status"] == "retracted" and "which it forbids" in r1["note"]
    assert r1["evidence"] >= 1 and r1["evidence_example"]["detail"]["arm"] == "arm"   # the cell's one arm
