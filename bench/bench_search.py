"""Benchmark: node expansions per second of one level's search, and kernel discovery + compose.

Run:  .venv/bin/python bench/bench_search.py [--rooms N] [--parcels N]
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
from domains import courier  # noqa: E402  (the test domains, scaled up)

from setplan import Kernel  # noqa: E402
from setplan.planning import Limits, search  # noqa: E402
from setplan.planning.heuristics import goal_count  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rooms", type=int, default=6)
    ap.add_argument("--parcels", type=int, default=3)
    ap.add_argument("--robots", type=int, default=2)
    ap.add_argument("--algorithm", default="astar")
    ap.add_argument("--max-expansions", type=int, default=60_000)
    args = ap.parse_args()
    print("command:", " ".join([Path(sys.executable).name] + sys.argv))
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cpus, "
          f"{platform.system()} {platform.release()}, Python {platform.python_version()}")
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
    except Exception as exc:  # a benchmark reports, it does not fail on others' plugins
        print(f"compose({products[0]!r}) failed after {(time.perf_counter() - t0) * 1000:.1f} ms: "
              f"{type(exc).__name__}: {str(exc).splitlines()[0]} ({len(str(exc).splitlines()) - 1} problems)")
    print(f"discover + compose: {(time.perf_counter() - t0 + t_discover) * 1000:.1f} ms")


if __name__ == "__main__":
    main()
