"""The screenshots of docs/viewer.md, taken in Debian's chromium (headless, SwiftShader WebGL)
through playwright, as the browser tests drive it. From a plan file of an original-domain run
(its failed placements name colliding pairs):

    .venv/bin/setplan plan --screws 1 --levels L0,L1,L2 --no-optimize --json /tmp/orig.json
    .venv/bin/python plugins/viewer/tests/make_screenshots.py /tmp/orig.json docs/

writes viewer.png (the page as it opens: tree, levels, the replay with labels) and
viewer_failure.png (the first failed refinement shown in 3D: a red ghost of the arm at the
refuted pose, from the plan file's failed[].detail, its colliding pair in red).
"""
from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

from setplan_viewer.page import write_view

ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]


def main(plan_path: str, out: str) -> None:
    from playwright.sync_api import sync_playwright
    plan = json.loads(Path(plan_path).read_text())
    folder = Path(tempfile.mkdtemp(prefix="setplan-shots-"))
    page_path = write_view(plan, folder)
    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 820})
        page.goto(page_path.resolve().as_uri())
        page.wait_for_function("window.setplanReady !== undefined", timeout=60_000)
        page.wait_for_timeout(500)
        page.screenshot(path=str(Path(out) / "viewer.png"))
        page.click("text=failures only")
        button = page.locator("#tree .failed button.show3d").first
        button.scroll_into_view_if_needed()
        button.click()
        page.wait_for_timeout(500)
        page.screenshot(path=str(Path(out) / "viewer_failure.png"))
        print("highlighted:", page.evaluate("window.setplanView.highlighted()"))
        browser.close()
    shutil.rmtree(folder, ignore_errors=True)
    print(Path(out) / "viewer.png", Path(out) / "viewer_failure.png")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else "docs")
