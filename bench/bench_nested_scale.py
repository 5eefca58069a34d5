"""Benchmark: a third-party nested domain at scale, original and harmonized (issue 24).

The docs' warehouse example (docs/examples/warehouse: parcels packed into crates loaded onto
a truck, written from the docs alone), with the truck's capacity (1 crate) below the item
count, for 8/16/32/64 parcels. Each point plans L0-L1 with A* and goal count, original and
harmonized, and reports plan length, expansions and generated successors per level, CPU
seconds of `plan()` (time.process_time: a shared machine's load does not distort it; the
median of --repeat rounds over all points, so that a shared machine's load falls on every
point alike, each round's sample of a point the mean of as many runs in a row as span
--sample-s, so that a 0.05 s point is not one burst of the machine's load; the same plan each
time; and the fastest sample) and
whether the plan is valid in the ORIGINAL domain (replay: `validate_plan`; refinement
relation: `validate_tree`). The example's five plugins are loaded from their source folders
(Kernel.discover(extra=...)), so nothing is installed.

    .venv/bin/python bench/bench_nested_scale.py --items 8,16,32,64 --out docs/results/nested

Writes DIR/nested.csv and DIR/nested.md (the table, the command and the machine). Not a test.
"""
from __future__ import annotations

import argparse
import csv
import importlib
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "docs" / "examples" / "warehouse"
PLUGINS = ("parcels", "truck", "packer", "scanner", "site")
COLUMNS = ["items", "domain", "status", "plan_length", "backtracks", "L0_expansions", "L1_expansions",
           "L0_generated", "L1_generated", "cpu_s", "cpu_min_s", "valid"]


def kernel():
    """The kernel with the example's plugins (from source) and the harmonizer."""
    mods = []
    for name in PLUGINS:
        sys.path.insert(0, str(EXAMPLE / name))
        mods.append((name, importlib.import_module(f"warehouse_{name}")))
    from setplan import Kernel
    return Kernel.discover(allow=["harmonizer"], extra=mods)


def run_once(domain) -> tuple[object, float]:
    from setplan.planning import plan
    c0 = time.process_time()
    result = plan(domain)
    return result, time.process_time() - c0


def row(items: int, optimize: bool, domain, results: list, cpus: list[float]) -> dict:
    """One point's row from its runs (each the same plan, else the benchmark stops)."""
    from setplan.planning import validate_plan, validate_tree
    if len({repr([s.label() for s in r.plan]) for r in results}) != 1:
        raise SystemExit(f"{items} items: different plans in {len(results)} runs")
    result = results[0]
    valid = False
    if result.success:
        translate = domain.translation.plan if domain.translation else None
        steps = translate(result.plan) if translate else result.plan
        valid = validate_plan(domain.original or domain, steps).valid and validate_tree(result).valid
    lv = result.levels
    return {"items": items, "domain": "harmonized" if optimize else "original", "status": result.status,
            "plan_length": result.plan_length, "backtracks": result.backtracks,
            "L0_expansions": lv["L0"].expansions, "L1_expansions": lv["L1"].expansions,
            "L0_generated": lv["L0"].generated, "L1_generated": lv["L1"].generated,
            "cpu_s": round(statistics.median(cpus), 3), "cpu_min_s": round(min(cpus), 3), "valid": valid}


def point(k, items: int, optimize: bool) -> dict:
    """One run of one point (what tests/docs read)."""
    domain = k.compose("shipment", optimize=optimize, parcels=items)
    result, cpu = run_once(domain)
    return row(items, optimize, domain, [result], [cpu])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--items", default="8,16,32,64")
    ap.add_argument("--repeat", type=int, default=5, help="rounds over every point (CPU: their median)")
    ap.add_argument("--sample-s", type=float, default=0.25,
                    help="CPU seconds one sample of a point spans at least: a small point's sample is "
                         "the mean of as many runs in a row (each checked to give the same plan)")
    ap.add_argument("--out", type=Path, default=None, help="write nested.csv and nested.md here")
    ap.add_argument("--only", default=None, metavar="ITEMS:DOMAIN:RUNS",
                    help="compose one point (DOMAIN original or harmonized) and plan it RUNS times, "
                         "nothing measured or written: the instructions of one plan are those of "
                         "RUNS=3 less those of RUNS=1, halved, under `valgrind --tool=cachegrind "
                         "--cache-sim=no` (a count the machine's load does not change)")
    args = ap.parse_args(argv)
    if args.only:
        items, domain, count = args.only.split(":")
        from setplan.planning import plan
        composed = kernel().compose("shipment", optimize=domain == "harmonized", parcels=int(items))
        for _ in range(int(count)):
            plan(composed)
        return 0
    command = " ".join([Path(sys.executable).name] + sys.argv)
    machine = (f"{platform.machine()} {os.cpu_count()} cpus, {platform.system()} {platform.release()}, "
               f"Python {platform.python_version()}")
    print("command:", command)
    print("machine:", machine)
    k = kernel()
    if k.errors:
        print("plugin errors:", k.errors)
        return 2
    points = [(n, optimize) for n in [int(x) for x in args.items.split(",") if x.strip()]
              for optimize in (False, True)]
    domains = {p: k.compose("shipment", optimize=p[1], parcels=p[0]) for p in points}
    runs: dict[tuple, tuple[list, list]] = {p: ([], []) for p in points}
    inner = {}
    for p in points:                              # runs per sample: each sample spans --sample-s
        first = run_once(domains[p])
        runs[p][0].append(first[0])
        inner[p] = max(1, math.ceil(args.sample_s / max(first[1], 1e-6)))
    for _ in range(max(args.repeat, 1)):          # rounds over every point: the load is shared
        for p in points:
            cpus = []
            for _ in range(inner[p]):
                result, cpu = run_once(domains[p])
                runs[p][0].append(result)
                cpus.append(cpu)
            runs[p][1].append(sum(cpus) / len(cpus))
    rows = []
    for p in points:
        rows.append(row(p[0], p[1], domains[p], *runs[p]))
        print(" ".join(f"{c}={rows[-1][c]}" for c in COLUMNS), flush=True)
    by = {(r["items"], r["domain"]): r for r in rows}
    lines = [f"Command: `{command}`  ", f"Machine: {machine}; CPU seconds of plan(), median of "
             f"{args.repeat} rounds over every point (fastest in brackets), a round's sample of a point "
             f"the mean of runs in a row spanning at least {args.sample_s:g} s "
             f"({', '.join(f'{p[0]}: {inner[p]}' for p in points if p[1])} runs per sample harmonized, "
             f"{', '.join(f'{p[0]}: {inner[p]}' for p in points if not p[1])} original).", "",
             "| items | domain | status | length | backtracks | expansions L0/L1 | generated L0/L1 | CPU [s] | valid |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['items']} | {r['domain']} | {r['status']} | {r['plan_length']} | {r['backtracks']} "
                     f"| {r['L0_expansions']}/{r['L1_expansions']} | {r['L0_generated']}/{r['L1_generated']} "
                     f"| {r['cpu_s']:.3f} ({r['cpu_min_s']:.3f}) | {r['valid']} |")
    for domain in ("original", "harmonized"):
        if (8, domain) in by and (32, domain) in by:
            ratio = by[(32, domain)]["cpu_s"] / max(by[(8, domain)]["cpu_s"], 1e-6)
            fast = by[(32, domain)]["cpu_min_s"] / max(by[(8, domain)]["cpu_min_s"], 1e-6)
            lines.append(f"\n{domain}: CPU at 32 items / CPU at 8 items = {ratio:.1f} (fastest runs: {fast:.1f})")
    table = "\n".join(lines)
    print(table)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        with open(args.out / "nested.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, COLUMNS)
            w.writeheader()
            w.writerows(rows)
        (args.out / "nested.md").write_text(table + "\n", encoding="utf-8")
    return 0 if all(r["valid"] and r["status"] == "success" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
