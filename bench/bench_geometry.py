"""Benchmark of the geometry engine (not a test): IK, collision check, motion planning.

Works on any installed cell's geometric model (the engine is the cell's, built from its arms
and objects). Skill sequences and whole L2 plans are measured by bench_l2.py.

Run: .venv/bin/python bench/bench_geometry.py [--queries N] [--cell NAME]
"""
from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

# the same IK measurement in both benchmarks
from bench_l2 import _model, bench_ik, stats
from setplan_geometry.motion import plan


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--queries", type=int, default=30)
    ap.add_argument("--cell", default="dualarm-cell")
    args = ap.parse_args()
    n = args.queries
    rng = np.random.default_rng(0)
    from setplan.kernel import Kernel
    kernel = Kernel.discover()
    t0 = time.perf_counter()
    model = _model(kernel, args.cell, 4)
    eng = model.engine
    t_build = time.perf_counter() - t0
    s = model.initial_state()
    arm = next(iter(eng.kin))
    kin = eng.kin[arm]
    sc, _, _ = eng.scene(s, [arm])
    ik_t, ik_ok = bench_ik(n, eng)

    qs = [np.clip(kin.q_ready + rng.uniform(-0.8, 0.8, len(kin.q_ready)), kin.lower, kin.upper) for _ in range(300)]
    t = time.perf_counter()
    for q in qs:
        sc.valid(q)
    t_check = (time.perf_counter() - t) / len(qs)

    valid = [q for q in (np.clip(kin.q_ready + rng.uniform(-1.2, 1.2, len(kin.q_ready)), kin.lower, kin.upper)
                         for _ in range(20 * n)) if sc.valid(q)]
    mp_t, mp_ok, straight = [], 0, 0
    for i in range(min(n, len(valid) // 2)):
        t = time.perf_counter()
        r = plan(sc, valid[2 * i], valid[2 * i + 1], 5.0)
        mp_t.append(time.perf_counter() - t)
        mp_ok += r.ok
        straight += r.straight

    print(f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | "
          f"os.cpu_count()={os.cpu_count()} | python {platform.python_version()} | cell {args.cell}")
    print(f"{'item':34s} | result")
    print("-" * 90)
    print(f"{'compose L0-L2 (models, world)':34s} | {t_build * 1e3:8.1f} ms")
    print(f"{'IK (random reachable, ' + arm + ')':34s} | {stats(ik_t)} | solved {ik_ok}/{n}")
    print(f"{'collision check (fcl, 1 arm)':34s} | {t_check * 1e6:8.1f} us per configuration")
    print(f"{'motion plan (RRTConnect+simplify)':34s} | {stats(mp_t)} | solved {mp_ok}/{len(mp_t)}, "
          f"straight {straight}")


if __name__ == "__main__":
    main()
