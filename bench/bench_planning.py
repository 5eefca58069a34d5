"""Benchmark: in-process planning time of a product against one integer parameter, the
growth ratio between the largest and smallest value, the whole `setplan plan` process, and
(optionally) the cProfile top entries.

Run:  .venv/bin/python bench/bench_planning.py [--product P] [--param NAME] [--values 15,60]
          [--levels L0,L1] [--repeat 5] [--no-optimize] [--process] [--profile N]
Not a test. Prints the machine, the command and what it measured (medians over --repeat runs;
wall time is what `planning_time_s` reports, CPU time is the process's, less sensitive to
other load on the machine).
"""
from __future__ import annotations

import argparse
import cProfile
import io
import os
import platform
import pstats
import statistics
import subprocess
import sys
import time
from pathlib import Path

from setplan import Kernel
from setplan.cli import plan_once


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--product", default=None)
    ap.add_argument("--param", default=None, help="default: the product's first integer parameter")
    ap.add_argument("--values", default="15,60")
    ap.add_argument("--levels", default="L0,L1")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-optimize", dest="optimize", action="store_false", default=True)
    ap.add_argument("--process", action="store_true", help="also time `setplan plan` as a whole process")
    ap.add_argument("--profile", type=int, default=0, help="print the cProfile top N at the largest value")
    args = ap.parse_args()
    print("command:", " ".join([Path(sys.executable).name] + sys.argv))
    print(f"machine: {platform.machine()} {os.cpu_count()} cpus, load {os.getloadavg()[0]:.1f}, "
          f"Python {platform.python_version()}")
    kernel = Kernel.discover()
    product = args.product or kernel.products()[0]
    params = kernel.product_params(product).params
    name = args.param or next(n for n, p in params.items() if p.type is int)
    values = [int(v) for v in args.values.split(",")]
    levels = args.levels.split(",")
    print(f"{product}, {name} in {values}, levels {args.levels}, "
          f"{'optimized' if args.optimize else 'original'}, {args.repeat} runs each (medians)")
    print(f"{name:>7} {'plan':>5} {'valid':>5} {'expansions':>10} {'wall [s]':>9} {'cpu [s]':>8}  per level [s]")
    walls = {}
    for v in values:
        rows = []
        for _ in range(args.repeat):
            c0 = time.process_time()
            domain, result, report = plan_once(kernel, product, {name: v}, args.optimize, levels, 0)
            rows.append((result.planning_time_s, time.process_time() - c0, result, report))
        wall = statistics.median(r[0] for r in rows)
        cpu = statistics.median(r[1] for r in rows)
        result, report = rows[-1][2], rows[-1][3]
        walls[v] = wall
        per = ", ".join(f"{lv} {st.time_s:.3f}" for lv, st in result.levels.items())
        exp = sum(st.expansions for st in result.levels.values())
        print(f"{v:>7} {result.plan_length:>5} {bool(report and report.valid)!s:>5} {exp:>10} "
              f"{wall:>9.3f} {cpu:>8.3f}  {per}")
    if len(values) > 1:
        lo, hi = min(values), max(values)
        print(f"t({hi})/t({lo}) = {walls[hi] / walls[lo]:.2f} (linear would be {hi / lo:.2f})")
    if args.process:
        exe = Path(sys.executable).with_name("setplan")
        flag = "--" + name.replace("_", "-")
        cmd = [str(exe), "plan", flag, str(max(values)), "--levels", args.levels] + \
            ([] if args.optimize else ["--no-optimize"])
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import setplan.cli"], check=True)
        print(f"whole process `{' '.join(cmd[1:])}`: median {statistics.median(times):.3f} s "
              f"(min {min(times):.3f}); `import setplan.cli` alone {time.perf_counter() - t0:.3f} s")
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        plan_once(kernel, product, {name: max(values)}, args.optimize, levels, 0)
        prof.disable()
        out = io.StringIO()
        pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(args.profile)
        print(out.getvalue())


if __name__ == "__main__":
    main()
