"""Benchmark of `setplan view` (not a test): page weight and load time in headless Chromium.

Plans 1 and 60 screws through L0-L2 (or takes plan files), writes both pages into one folder
(they share assets/), then loads each page N times in Debian's chromium (playwright) and
reports the time from navigation to the first rendered 3D frame (`window.setplanReady`).
Targets (issue 17): 62 parts under 3 s and 20 MB; one screw under 2 MB plus shared assets.

Run: .venv/bin/python bench/bench_viewer.py [--screws 1,60] [--plans a.json,b.json] [--runs 5] [--out DIR]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]


def plan_file(screws: int, out: Path) -> Path:
    path = out / f"plan_{screws}.json"
    if not path.exists():
        setplan = Path(sys.executable).with_name("setplan")
        t0 = time.perf_counter()
        subprocess.run([str(setplan), "plan", "--screws", str(screws), "--levels", "L0,L1,L2",
                        "--json", str(path)], check=True, stdout=subprocess.DEVNULL)
        print(f"planned {screws} screws in {time.perf_counter() - t0:.1f} s -> {path}")
    return path


def load_times(page_path: Path, runs: int) -> tuple[list[float], list[float], list[str]]:
    from playwright.sync_api import sync_playwright
    ready, wall, errors = [], [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        for _ in range(runs):
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.on("pageerror", lambda e: errors.append(str(e)))
            t0 = time.perf_counter()
            page.goto(page_path.resolve().as_uri())
            page.wait_for_function("window.setplanReady !== undefined", timeout=60_000)
            wall.append(time.perf_counter() - t0)
            ready.append(page.evaluate("window.setplanReady") / 1000)
            page.close()
        browser.close()
    return ready, wall, errors


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--screws", default="1,60")
    ap.add_argument("--plans", default="", help="comma-separated plan JSON files instead of planning")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default="out/bench_viewer")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.json")
    plans = [Path(p) for p in a.plans.split(",") if p] or [plan_file(int(s), out) for s in a.screws.split(",")]
    from setplan_viewer.page import write_view

    from setplan.kernel import Kernel
    kernel = Kernel.discover()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cpus; chromium headless, SwiftShader WebGL")
    rows = []
    for path in plans:
        data = json.loads(path.read_text())
        t0 = time.perf_counter()
        page = write_view(data, out / "view" / path.stem, kernel=kernel)
        t_write = time.perf_counter() - t0
        assets = sum(f.stat().st_size for f in (page.parent / "assets").iterdir())
        ready, wall, errors = load_times(page, a.runs)
        rows.append({"plan": str(path), "steps": data.get("plan_length"), "plan_json_mb": path.stat().st_size / 1e6,
                     "page_mb": page.stat().st_size / 1e6, "assets_mb": assets / 1e6, "write_s": t_write,
                     "ready_median_s": statistics.median(ready), "ready_max_s": max(ready),
                     "wall_median_s": statistics.median(wall), "errors": errors[:3]})
        r = rows[-1]
        print(f"{path.name}: {r['steps']} steps | plan JSON {r['plan_json_mb']:.2f} MB | index.html "
              f"{r['page_mb']:.2f} MB + shared assets {r['assets_mb']:.2f} MB | written in {t_write:.1f} s | "
              f"first 3D frame median {r['ready_median_s']:.2f} s (max {r['ready_max_s']:.2f}) | goto->ready "
              f"median {r['wall_median_s']:.2f} s | page errors {len(errors)}")
    (out / "bench_viewer.json").write_text(json.dumps(rows, indent=1))
    print(f"wrote {out / 'bench_viewer.json'}")


if __name__ == "__main__":
    main()
