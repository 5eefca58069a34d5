"""The page in a real browser: Debian's chromium (scripts/setup.sh installs it) driven by
playwright with the system executable; nothing is downloaded. One browser per module."""
from __future__ import annotations

import io
import os
import shutil

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]


def _need_browser():
    if os.environ.get("SETPLAN_SKIP_BROWSER") == "1":
        pytest.skip("SETPLAN_SKIP_BROWSER=1")
    if not os.path.exists(CHROMIUM):
        pytest.fail("no chromium: scripts/setup.sh installs Debian's chromium for these tests "
                    "(or set SETPLAN_SKIP_BROWSER=1)")
    return pytest.importorskip("playwright.sync_api", reason="pip install 'setplan-viewer[test]'")


@pytest.fixture(scope="module")
def browser():
    api = _need_browser()
    with api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _open(browser, page_path):
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("request", lambda r: errors.append(f"network: {r.url}") if not r.url.startswith("file:") else None)
    page.goto(page_path.resolve().as_uri())
    page.wait_for_function("window.setplanReady !== undefined", timeout=60_000)
    return page, errors


def _canvas(page) -> np.ndarray:
    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(page.locator("#stage canvas").screenshot())).convert("L"), float)


@pytest.fixture(scope="module")
def planned(browser, view_dir):
    page, errors = _open(browser, view_dir / "planned" / "index.html")
    yield page, errors
    page.close()


def test_loads_offline_without_console_errors(planned):
    page, errors = planned
    assert page.evaluate("window.setplanView.steps()") == 13
    assert errors == []


def test_tree_lists_every_step(planned, plan_json):
    page, _ = planned
    text = page.locator("#tree").inner_text()
    labels = [n["step"] for top in plan_json["tree"] for l1 in top["children"] for n in l1["children"]]
    assert len(labels) == plan_json["plan_length"]
    for label in labels:
        assert label in text
    assert page.locator("#tree .label.seekable").count() >= plan_json["plan_length"]


def test_click_on_a_step_moves_the_replay(planned):
    page, _ = planned
    before = _canvas(page)
    seekable = page.locator("#tree .node.leaf .label.seekable")
    target = seekable.nth(seekable.count() - 2)            # a late step: both arms elsewhere
    target.click()
    page.wait_for_timeout(200)
    after = _canvas(page)
    assert page.evaluate("window.setplanView.currentStep()") > 0
    assert "current" in (target.locator("xpath=..").get_attribute("class") or "")
    changed = np.mean(np.abs(after - before) > 8)
    assert changed > 0.01, f"only {changed:.2%} of the canvas changed"


def test_failed_refinement_is_visible_with_its_reason(planned):
    page, _ = planned
    failed = page.locator("#tree .failed").first
    failed.scroll_into_view_if_needed()
    assert failed.is_visible()
    assert "no collision-free IK" in failed.inner_text()
    assert page.locator("#tree .tag.backtrack").count() >= 1


def test_screenshot_is_not_blank(planned, tmp_path):
    from PIL import Image, ImageStat
    page, _ = planned
    path = tmp_path / "shot.png"
    page.screenshot(path=str(path))
    assert ImageStat.Stat(Image.open(path).convert("L")).stddev[0] > 20
    assert _canvas(page).std() > 10                          # the 3D view itself draws something


def test_browser_kinematics_match_pinocchio(planned, plan_json):
    """The page's FK (from the URDF's kinematic tree) against pinocchio at random joints."""
    from setplan_viewer.robot import ArmFK, ArmSpec
    page, _ = planned
    rng = np.random.default_rng(0)
    for spec in plan_json["extras"]["scene"]["arms"]:
        fk = ArmFK(ArmSpec.from_json(spec))
        for _ in range(5):
            q = rng.uniform(-2.5, 2.5, 7).tolist()
            js = np.array(page.evaluate(f"window.setplanView.tcp({spec['name']!r}, {q})")).reshape(4, 4).T
            assert np.allclose(js, fk.tcp(q), atol=1e-6)


def test_executed_run_shows_estimates_against_truth(browser, view_dir):
    page, errors = _open(browser, view_dir / "executed" / "index.html")
    try:
        table = page.locator("#execution table").first
        assert table.is_visible()
        text = table.inner_text()
        assert "error [mm]" in text and "box" in text
        assert page.locator("#tree .tag.executed").count() == 13
        assert "wrist-camera checks" in page.locator("#execution").inner_text()
        assert errors == []
    finally:
        page.close()


def test_play_pause_and_speed(planned):
    page, _ = planned
    page.evaluate("window.setplanView.seekStep(0)")
    page.select_option("#speed", "8")
    page.click("#play")
    page.wait_for_timeout(600)
    page.click("#play")                                       # pause
    t_paused = page.evaluate("window.setplanView.time()")
    assert t_paused > 0.5                                     # 8x: about 4.8 s of plan time in 0.6 s
    page.wait_for_timeout(300)
    assert page.evaluate("window.setplanView.time()") == t_paused
    page.fill("#scrubber", "1000")
    page.dispatch_event("#scrubber", "input")
    assert page.evaluate("window.setplanView.currentStep()") == page.evaluate("window.setplanView.steps()") - 1


def test_estimates_and_truth_drawn_when_the_run_has_poses(browser, executed_json, tmp_path):
    """Localization entries with 'estimate' and 'truth' poses (4x4, world) become wire boxes
    that a checkbox shows; here a 2 cm error of the box, on a synthetic copy of the run."""
    import json

    from setplan_viewer.page import write_view
    run = json.loads(json.dumps(executed_json))
    box = next(o for o in run["extras"]["scene"]["objects"] if o["name"] == "box")
    truth = np.asarray(box["pose"], float)
    estimate = truth.copy()
    estimate[0, 3] += 0.02
    entry = run["extras"]["execution"]["localization"][0]
    entry.update(estimate=estimate.tolist(), truth=truth.tolist())
    page, errors = _open(browser, write_view(run, tmp_path / "v"))
    try:
        before = _canvas(page)
        page.check("#ghosts")
        page.wait_for_timeout(200)
        assert np.mean(np.abs(_canvas(page) - before) > 8) > 0.0005
        assert errors == []
    finally:
        page.close()


def test_tree_collapses_per_level(planned):
    page, _ = planned
    page.click("text=expand to L1")
    open_levels = page.evaluate("[...document.querySelectorAll('#tree details.node')].filter(d => d.open).map(d => d.dataset.level)")
    assert open_levels and set(open_levels) == {"L0"}
    page.click("text=failures only")
    assert page.locator("#tree .failed").first.is_visible()
    page.click("text=expand to L2")


def test_a_failed_refinement_is_shown_in_3d_with_the_colliding_pair_in_red(browser, plan_json, tmp_path):
    """'show in 3D' on a failed refinement: the replay goes to the state it was tried in and
    the bodies its reason names (an arm's link against the table) turn red."""
    import json

    from setplan_viewer.page import write_view
    plan = json.loads(json.dumps(plan_json))
    node = plan["tree"][0]["children"][-1]
    node.setdefault("failed", []).append({
        "step": "place(arm=right)", "level": "L1", "partial": [],
        "reason": "L2: no plan: place: phase 'release', arm right: every placement failed: "
                  "{\"release pose in collision ([('right_panda_link5_0', 'table')])\": 1}"})
    page, errors = _open(browser, write_view(plan, tmp_path / "v"))
    try:
        before = _canvas(page)
        button = page.locator("#tree .failed button.show3d").last
        button.scroll_into_view_if_needed()
        button.click()
        page.wait_for_timeout(200)
        red = page.evaluate("window.setplanView.highlighted()")
        assert "table" in red and any(n.startswith("right/panda_link5") for n in red), red
        assert "right_panda_link5_0, table" in page.locator("#failure-note").inner_text()
        assert np.mean(np.abs(_canvas(page) - before) > 8) > 0.005
        assert errors == []
    finally:
        page.close()


def test_a_failed_refinement_with_its_refuted_pose_shows_a_ghost_of_the_arm(browser, plan_json, tmp_path):
    """'show in 3D' on a failed refinement whose detail has the refuted joints: a red ghost of
    that arm at them (the replayed arm stays where it stood), the pair in red, the caption
    naming the arm and what was refuted; another failure without a detail draws no ghost."""
    from setplan_viewer.page import write_view
    from test_viewer_page import _with_refuted_pose
    page, errors = _open(browser, write_view(_with_refuted_pose(plan_json), tmp_path / "v"))
    try:
        button = page.locator("#tree .failed button.show3d").last
        button.scroll_into_view_if_needed()
        before = _canvas(page)
        button.click()
        page.wait_for_timeout(200)
        ghost = page.evaluate("window.setplanView.ghost()")
        assert ghost and ghost["arm"] == "right" and len(ghost["q"]) == 7 and ghost["meshes"] > 5, ghost
        red = page.evaluate("window.setplanView.highlighted()")
        # the pair's arm link red on the ghost, not on the arm where it stands
        assert "table" in red and any(n.startswith("ghost/right/panda_hand") for n in red), red
        assert not any(n.startswith("right/") for n in red), red
        note = page.locator("#failure-note").inner_text()
        assert "right arm at the refuted pose (release pose in collision)" in note, note
        assert np.mean(np.abs(_canvas(page) - before) > 8) > 0.005
        first = page.locator("#tree .failed button.show3d").first
        first.scroll_into_view_if_needed()
        first.click()
        page.wait_for_timeout(100)
        assert page.evaluate("window.setplanView.ghost()") is None
        assert errors == []
    finally:
        page.close()


def test_reset_view_labels_and_a_framing_with_both_arms(planned):
    page, _ = planned
    home = page.evaluate("window.setplanView.cameraPosition()")
    page.mouse.move(900, 300)
    page.mouse.down()
    page.mouse.move(1000, 360)                               # orbit away
    page.mouse.up()
    assert page.evaluate("window.setplanView.cameraPosition()") != home
    page.click("#reset-view")
    assert np.allclose(page.evaluate("window.setplanView.cameraPosition()"), home)
    assert page.evaluate("window.setplanView.labels()").count("arm") == 2
    assert {"box", "lid", "screwdriver"} <= set(page.evaluate("window.setplanView.labels()"))
    # both arms' bases and their ready height are in the camera's view at the default framing
    inside = page.evaluate("""(() => {
        const V = JSON.parse(document.getElementById('plan-data').textContent).view3d;
        return V.arms.map(a => [0, 1.0].map(dz => {
          const p = new THREE.Vector3(a.base[0][3], a.base[1][3], a.base[2][3] + dz);
          return window.setplanView.project(p);
        }));
      })()""")
    for arm in inside:
        for x, y, z in arm:
            assert -1 <= x <= 1 and -1 <= y <= 1 and z < 1, arm


def test_bottom_level_steps_show_their_original_ids(browser, plan_json, tmp_path):
    """A harmonized plan's L2 steps carry the original domain's ids beside the harmonized ones."""
    import json

    from setplan_viewer.page import write_view
    plan = json.loads(json.dumps(plan_json))
    plan["plan_optimized"] = json.loads(json.dumps(plan["plan"]))
    plan["plan"][0]["bindings"] = dict(plan["plan"][0]["bindings"], arm="left-original")
    page, errors = _open(browser, write_view(plan, tmp_path / "v"))
    try:
        origs = page.locator("#tree .orig")
        assert origs.count() == 1 and "arm=left-original" in origs.first.inner_text()
        assert errors == []
    finally:
        page.close()
