"""The "Learned rules" section: a plan file of a run with --learn lists each rule with its
evidence and one failed pose from it (a red ghost the page can draw); a plan without learning
has no such section."""
from __future__ import annotations

import json
import re

from setplan_viewer.learned import learned_rules
from setplan_viewer.page import build_page, write_view

RULE = {"id": "r1", "operator": "place", "level": "L1", "status": "adopted", "reason": "release pose in collision",
        "evidence": 4, "pruned": 39, "first_seen": "2026-01-01T00:00:00Z (seed 1)", "last_seen": "2026-01-01T00:00:05Z",
        "describe": "arm ∈ Manipulator(grasp: Symbol{'bottom'})",
        "condition": {"arm": {"base": "Manipulator", "roles": {"grasp": {"is": "bottom"}}}},
        "evidence_example": {"step": "place(arm=right)",
                             "detail": {"arm": "right", "what": "release pose in collision",
                                        "q": [0.1, 0.2, 0.3, -1.5, 0.0, 1.6, 0.7],
                                        "pairs": [["right_panda_link5_0", "table"]]}}}


def _data(html: str) -> dict:
    m = re.search(r'<script id="plan-data" type="application/json">(.*?)</script>', html, re.DOTALL)
    return json.loads(m.group(1))


def test_rules_with_evidence_and_a_failed_pose(plan_json, tmp_path):
    plan = dict(plan_json, extras=dict(plan_json["extras"], learning={"rules": [RULE], "events": []}))
    html, _ = build_page(plan, tmp_path)
    assert "assets/learned.js" in html
    (rule,) = _data(html)["learned"]
    assert (rule["id"], rule["status"], rule["evidence"], rule["example_step"]) == ("r1", "adopted", 4,
                                                                                     "place(arm=right)")
    assert rule["ghost"]["arm"] == "right" and len(rule["ghost"]["q"]) == 7
    assert rule["ghost"]["pairs"] == [["right_panda_link5_0", "table"]]


def test_no_learning_no_rules(plan_json):
    assert learned_rules(plan_json) == []
    assert learned_rules({"extras": {"learning": {"rules": [{"id": "r2", "evidence_example": None}]}}})[0]["id"] == "r2"


def test_the_failed_pose_of_a_rule_is_drawn_in_3d(plan_json, tmp_path):
    """In Debian's chromium: the section lists the rule; its button draws the right arm as the
    red ghost at the evidence's refuted joints (the same ghost a failed refinement shows)."""
    from test_viewer_browser import ARGS, CHROMIUM, _need_browser
    api = _need_browser()
    plan = dict(plan_json, extras=dict(plan_json["extras"], learning={"rules": [RULE], "events": []}))
    page_path = write_view(plan, tmp_path / "learned")
    with api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(page_path.resolve().as_uri())
        page.wait_for_function("window.setplanReady !== undefined", timeout=60_000)
        assert "r1 [adopted] L1 place" in page.locator("#learned").inner_text()
        page.click("#learned button.show3d")
        ghost = page.evaluate("window.setplanView.ghost()")
        browser.close()
    assert not errors
    assert ghost["arm"] == "right" and ghost["q"] == RULE["evidence_example"]["detail"]["q"] and ghost["meshes"] > 0
