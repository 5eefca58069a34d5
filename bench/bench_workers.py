"""Benchmark: `setplan plan --workers K` against one process, L0-L2 (issue 25).

Each point runs `setplan plan --screws N --levels L0,L1,L2 [--no-optimize] --seed S --workers K
--json FILE` as its own process, one after the other, and reports the process's wall time and
CPU (its own and its helpers', from the OS), the planner's `planning_time_s` and
`planning_cpu_s` (the planner's process only), the plan length, whether the plan equals the
one-process plan step for step (operators, bindings, parameters), and what `extras.parallel`
counted. Wall-time ratios mean something only on an otherwise idle machine.

    .venv/bin/python bench/bench_workers.py --screws 16,60 --workers 1,2 --out docs/results/parallel

Writes DIR/workers.csv and DIR/workers.md. Not a test.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SETPLAN = str(Path(sys.executable).with_name("setplan"))
FIELDS = ("screws", "domain", "workers", "plan_length", "same_plan", "wall_s", "cpu_s", "planning_time_s",
          "planning_cpu_s", "helpers_cpu_s", "deferred", "peak_rss_mb", "valid")


def steps(doc: dict) -> list:
    return [(s["operator"], json.dumps(s.get("bindings"), sort_keys=True), json.dumps(s.get("params"), sort_keys=True))
            for s in doc.get("plan") or []]


def one(screws: int, domain: str, workers: int, seed: int, tmp: Path) -> dict:
    out = tmp / f"{screws}_{domain}_{workers}.json"
    cmd = [SETPLAN, "plan", "--screws", str(screws), "--levels", "L0,L1,L2", "--seed", str(seed), "--workers",
           str(workers), "--quiet", "--json", str(out)] + (["--no-optimize"] if domain == "original" else [])
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    doc = json.loads(out.read_text())
    par = (doc.get("extras") or {}).get("parallel") or {}
    own = doc.get("planning_cpu_s") or 0.0
    return {"screws": screws, "domain": domain, "workers": workers, "plan_length": doc.get("plan_length"),
            "wall_s": round(wall, 2), "cpu_s": round(cpu, 2), "planning_time_s": round(doc["planning_time_s"], 2),
            "planning_cpu_s": round(own, 2), "helpers_cpu_s": None, "deferred": par.get("deferred", 0),
            "peak_rss_mb": round(after.ru_maxrss / 1024), "valid": doc.get("valid"), "_steps": steps(doc)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--screws", default="16,60")
    ap.add_argument("--domains", default="optimized,original")
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--seed", type=int, default=4)
    ap.add_argument("--out", type=Path, default=Path("docs/results/parallel"))
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for screws in (int(v) for v in a.screws.split(",")):
            for domain in a.domains.split(","):
                alone = None
                for workers in (int(v) for v in a.workers.split(",")):
                    r = one(screws, domain, workers, a.seed, Path(tmp))
                    mine = r.pop("_steps")
                    alone = mine if alone is None else alone
                    r["same_plan"] = mine == alone
                    r["helpers_cpu_s"] = round(r["cpu_s"] - r["planning_cpu_s"], 2) if workers > 1 else 0.0
                    rows.append(r)
                    print({k: r[k] for k in FIELDS}, flush=True)
    a.out.mkdir(parents=True, exist_ok=True)
    with open(a.out / "workers.csv", "w", newline="") as f:
        w = csv.DictWriter(f, FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    lines = [f"Command: `python bench/bench_workers.py --screws {a.screws} --domains {a.domains} --workers {a.workers} "
             f"--seed {a.seed} --out {a.out}`  ",
             f"Machine: {platform.machine()} {os.cpu_count()} cpus, {platform.system()} {platform.release()}, "
             f"Python {platform.python_version()}", "",
             "| screws | domain | workers | steps | same plan | process wall s | process CPU s (all) | "
             "planning wall s | planner CPU s | helpers' CPU s | jobs | peak RSS MB | wall / 1 worker |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    base = {}
    for r in rows:
        key = (r["screws"], r["domain"])
        base.setdefault(key, r["wall_s"])
        lines.append(f"| {r['screws']} | {r['domain']} | {r['workers']} | {r['plan_length']} | {r['same_plan']} | "
                     f"{r['wall_s']} | {r['cpu_s']} | {r['planning_time_s']} | {r['planning_cpu_s']} | "
                     f"{r['helpers_cpu_s']} | {r['deferred']} | {r['peak_rss_mb']} | {r['wall_s'] / base[key]:.2f} |")
    (a.out / "workers.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
