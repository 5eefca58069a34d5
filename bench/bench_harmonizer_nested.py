"""Harmonizing a domain whose goal elements are nested two levels deep (item in crate on truck).

For 1..N items of the harmonizer's test domain `depot` (plugins/harmonizer/tests/domains):
plan the original and the harmonized domain (L0-L1, A* with goal count), validate every plan
against the ORIGINAL domain (replay: `validate_plan`; refinement relation: `validate_tree`),
and compare the harmonized plan with the shortest flat plan of the bottom level (uniform-cost
search on L1 alone) for the item counts where that search is affordable.

    .venv/bin/python bench/bench_harmonizer_nested.py                 # routes layout, 1..8
    .venv/bin/python bench/bench_harmonizer_nested.py --layout shared --items 1,2,3,4
    .venv/bin/python bench/bench_harmonizer_nested.py --ucs 1,2 --json out/nested.json

Layouts: "routes" (independent items, one truck and crate each) and "shared" (one truck
carries every crate; crates of two items). Figures are what this machine measured.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "plugins" / "harmonizer"))

from setplan_harmonizer import harmonize, translate_plan
from tests.domains import depot

from setplan.planning import Limits, plan, validate_plan, validate_tree


def run(domain, original, limits: Limits, algorithm: str = "astar", heuristic: str = "goal-count") -> dict:
    t0 = time.perf_counter()
    result = plan(domain, algorithm=algorithm, heuristic=heuristic, limits=limits)
    seconds = time.perf_counter() - t0
    row = {"status": result.status, "length": result.plan_length, "time_s": round(seconds, 3),
           "expansions": {lvl: s.expansions for lvl, s in result.levels.items()}}
    if result.success:
        refs = translate_plan(result.plan) if domain.original is not None else result.plan
        replay = validate_plan(original, refs)
        tree = validate_tree(result)
        row["valid_plan"], row["valid_tree"] = replay.valid, tree.valid
        row["problem"] = replay.problem or tree.problem
    else:
        row["reason"] = result.reason[:200]
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--layout", choices=["routes", "shared"], default="routes")
    ap.add_argument("--items", default="1,2,3,4,5,6,7,8")
    ap.add_argument("--ucs", default="1,2", help="item counts for the flat uniform-cost baseline")
    ap.add_argument("--no-original", action="store_true", help="skip planning the original domain")
    ap.add_argument("--max-time", type=float, default=120.0, help="seconds per search")
    ap.add_argument("--heuristic", default="goal-count",
                    help="for the harmonized domain: goal-count (default) or held-depth")
    ap.add_argument("--json", default=None, help="write the rows as JSON")
    args = ap.parse_args(argv)
    limits = Limits(max_time_s=args.max_time)
    counts = [int(x) for x in args.items.split(",") if x]
    ucs = {int(x) for x in args.ucs.split(",") if x}
    rows = []
    print(f"depot, layout {args.layout}: L0-L1, A* + goal count (harmonized: {args.heuristic}); "
          f"flat = UCS on L1 only")
    print("| items | original | harmonized | flat UCS | harmonized valid (plan, tree) | "
          "expansions L0/L1 | time [s] |")
    print("|---|---|---|---|---|---|---|")
    for n in counts:
        d = depot.domain(n, args.layout)
        row = {"items": n, "layout": args.layout}
        if not args.no_original:
            row["original"] = run(d, d, limits)
        row["harmonized"] = run(harmonize(d), d, limits, heuristic=args.heuristic)
        if n in ucs:
            row["flat_ucs"] = run(d.with_levels(["L1"]), d, limits, algorithm="ucs", heuristic="zero")
        rows.append(row)
        h = row["harmonized"]
        o = row.get("original", {})
        f = row.get("flat_ucs", {})
        exp = h["expansions"]
        print(f"| {n} | {o.get('length', '-') if o.get('status') == 'success' else o.get('status', '-')} "
              f"| {h['length'] if h['status'] == 'success' else h['status']} "
              f"| {f.get('length', '-') if f.get('status', 'success') == 'success' else f['status']} "
              f"| {h.get('valid_plan', '-')}, {h.get('valid_tree', '-')} "
              f"| {exp.get('L0', 0)}/{exp.get('L1', 0)} | {h['time_s']} |", flush=True)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(rows, indent=2), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
