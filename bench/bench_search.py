"""Benchmark: independent items (expansions and times, with and without the partial-order
reduction), node expansions per second of one level's search, and kernel discovery + compose.

Run:  .venv/bin/python bench/bench_search.py [--items 1,2,4,8] [--rooms N] [--parcels N]
Not a test. Prints the machine, the command and the figures.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "planning"))
from domains import courier, workshop

from setplan import Kernel
from setplan.planning import Limits, plan, search, validate_plan, validate_tree
from setplan.planning.heuristics import goal_count


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rooms", type=int, default=6)
    ap.add_argument("--parcels", type=int, default=3)
    ap.add_argument("--robots", type=int, default=2)
    ap.add_argument("--algorithm", default="astar")
    ap.add_argument("--max-expansions", type=int, default=60_000)
    ap.add_argument("--items", default="1,2,3,4,5,6,7,8", help="independent-item counts (workshop domain)")
    ap.add_argument("--unreduced-up-to", type=int, default=6,
                    help="also plan without the reduction up to this many items (it explodes)")
    args = ap.parse_args()
    print("command:", " ".join([Path(sys.executable).name] + sys.argv))
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cpus, "
          f"{platform.system()} {platform.release()}, Python {platform.python_version()}")
    independent_items([int(x) for x in args.items.split(",") if x.strip()], args.algorithm,
                      args.unreduced_up_to)
    rooms = tuple(f"R{i}" for i in range(args.rooms))
    parcels = tuple((f"p{i}", rooms[i % len(rooms)], rooms[(i * 3 + 1) % len(rooms)])
                    for i in range(args.parcels))
    robots = tuple((f"r{i}", rooms[(i * 2) % len(rooms)]) for i in range(args.robots))
    domain = courier(parcels, robots, rooms)
    ops = domain.operators_at("L1")
    h = goal_count(domain.goal, domain.goal_holds)
    t0 = time.perf_counter()
    res = search(domain.initial, ops, domain.goal_holds, h, args.algorithm,
                 Limits(max_expansions=args.max_expansions, max_time_s=60))
    dt = time.perf_counter() - t0
    print(f"level L1 of courier({args.rooms} rooms, {args.parcels} parcels, {args.robots} robots), "
          f"{args.algorithm}: status {res.status}, plan {len(res.steps)} steps, "
          f"{res.expansions} expansions, {res.generated} generated in {dt:.2f} s")
    print(f"expansions/s: {res.expansions / dt:,.0f}   generated/s: {res.generated / dt:,.0f}")

    t0 = time.perf_counter()
    kernel = Kernel.discover()
    t_discover = time.perf_counter() - t0
    print(f"Kernel.discover(): {t_discover * 1000:.1f} ms, {len(kernel.plugins())} plugins, "
          f"{len(kernel.errors)} plugin errors")
    products = kernel.products()
    if not products:
        print("compose(): skipped, no product registered")
        return
    t0 = time.perf_counter()
    try:
        d = kernel.compose(products[0])
        print(f"compose({products[0]!r}): {(time.perf_counter() - t0) * 1000:.1f} ms, "
              f"{len(d.operators)} operators on levels {d.levels}")
    except Exception as exc:  # noqa: BLE001 - a benchmark reports, it does not fail on others' plugins
        print(f"compose({products[0]!r}) failed after {(time.perf_counter() - t0) * 1000:.1f} ms: "
              f"{type(exc).__name__}: {str(exc).splitlines()[0]} ({len(str(exc).splitlines()) - 1} problems)")
    print(f"discover + compose: {(time.perf_counter() - t0 + t_discover) * 1000:.1f} ms")


def independent_items(counts, algorithm: str, unreduced_up_to: int) -> None:
    """The workshop domain (tests/planning/domains.py): items of three L0 stages each, two L1
    steps per stage, no operator binding two items. L0 expansions per item and L0-L1 time."""
    print(f"\nindependent items (workshop), {algorithm}, levels L0,L1")
    print(f"{'items':>5} {'reduction':>9} {'plan':>5} {'L0 exp':>7} {'L0 exp/item':>11} {'L1 exp':>7} "
          f"{'L0-L1 [s]':>9} {'valid':>5}")
    for n in counts:
        for reduced in (True, False):
            if not reduced and n > unreduced_up_to:
                continue
            domain = workshop(n)
            t0 = time.perf_counter()
            res = plan(domain, algorithm=algorithm, reduction=reduced, limits=Limits(max_time_s=60))
            dt = time.perf_counter() - t0
            valid = res.success and bool(validate_plan(domain, res.plan)) and bool(validate_tree(res))
            l0, l1 = res.levels["L0"], res.levels["L1"]
            print(f"{n:>5} {'on' if reduced else 'off':>9} {res.plan_length:>5} {l0.expansions:>7} "
                  f"{l0.expansions / n:>11.1f} {l1.expansions:>7} {dt:>9.3f} {valid!s:>5}")


if __name__ == "__main__":
    main()
