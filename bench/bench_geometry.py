"""Benchmark of the L2 geometry (not a test): IK, collision check, motion planning, skill flow.

Run: .venv/bin/python bench/bench_geometry.py [--queries N]
"""
from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from setplan_dualarm_cell.geometry.motion import plan
from setplan_dualarm_cell.geometry.skills import GeoSkills, initial_state
from setplan_panda.kinematics import Q_READY

from bench_l2 import bench_ik   # the same IK measurement in both benchmarks


def stats(xs: list[float]) -> str:
    a = np.asarray(xs) * 1e3
    return f"median {np.median(a):8.2f} ms | p95 {np.percentile(a, 95):8.2f} ms | n {len(a)}"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--queries", type=int, default=30)
    n = ap.parse_args().queries
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    sk = GeoSkills(seed=0)
    t_build = time.perf_counter() - t0
    s = initial_state(4)
    snap = sk.snapshot(s)
    sc = sk.world.scene(snap, ["left"])
    kin = sk.kin["left"]
    ik_t, ik_ok = bench_ik(n, sk)

    qs = [np.clip(Q_READY + rng.uniform(-0.8, 0.8, 7), kin.lower, kin.upper) for _ in range(300)]
    t = time.perf_counter()
    for q in qs:
        sc.valid(q)
    t_check = (time.perf_counter() - t) / len(qs)

    valid = [q for q in (np.clip(Q_READY + rng.uniform(-1.2, 1.2, 7), kin.lower, kin.upper) for _ in range(20 * n))
             if sc.valid(q)]
    mp_t, mp_ok, straight = [], 0, 0
    for i in range(min(n, len(valid) // 2)):
        t = time.perf_counter()
        r = plan(sc, valid[2 * i], valid[2 * i + 1], 5.0)
        mp_t.append(time.perf_counter() - t)
        mp_ok += r.ok
        straight += r.straight

    seq = []
    steps = [("pick", lambda st: sk.pick(st, "left", "box", "top")),
             ("handover", lambda st: sk.handover(st, "left", "right", "box")),
             ("assemble", lambda st: sk.assemble(st, "right")),
             ("pick screwdriver", lambda st: sk.pick(st, "left", "screwdriver", "top")),
             ("pick_screw", lambda st: sk.pick_screw(st, "left", "screw_0")),
             ("screw", lambda st: sk.screw(st, "left", "right", "screw_0", 0))]
    t = time.perf_counter()
    st = s
    for name, f in steps:
        t1 = time.perf_counter()
        r = f(st)
        seq.append((name, r, time.perf_counter() - t1))
        if not r.ok:
            break
        st = r.state
    t_seq = time.perf_counter() - t
    t = time.perf_counter()
    sk.pick(s, "left", "box", "top")
    t_cached = time.perf_counter() - t

    print(f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | "
          f"os.cpu_count()={os.cpu_count()} | python {platform.python_version()}")
    print(f"{'item':34s} | result")
    print("-" * 90)
    print(f"{'build GeoSkills (models, IK, world)':34s} | {t_build * 1e3:8.1f} ms")
    print(f"{'IK (placo, random reachable)':34s} | {stats(ik_t)} | solved {ik_ok}/{n}")
    print(f"{'collision check (fcl, 1 arm)':34s} | {t_check * 1e6:8.1f} us per configuration")
    print(f"{'motion plan (RRTConnect+simplify)':34s} | {stats(mp_t)} | solved {mp_ok}/{len(mp_t)}, "
          f"straight {straight}")
    print(f"{'skill sequence (6 skills)':34s} | {t_seq * 1e3:8.1f} ms | " +
          ", ".join(f"{k} {'ok' if v.ok else 'FAIL'} {dt:.2f}s" for k, v, dt in seq))
    print(f"{'repeated pick (cache)':34s} | {t_cached * 1e3:8.2f} ms | cache {sk.cache.stats()}")


if __name__ == "__main__":
    main()
