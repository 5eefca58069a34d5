"""Benchmark of the geometric level L2 (not a test): IK time, motion planning time per query,
and L0 -> L2 planning time, plan length, backtracks for growing screw counts, both domains.

Run: .venv/bin/python bench/bench_l2.py [--cell dualarm-cell] [--ns 1,2,4,8,16,32,60] [--limit 300] [--ik 40]
A domain's sweep stops after the first N whose planning took longer than --limit seconds.
Every plan run starts with the engine's memory cleared (GeoEngine.forget: no cache carried over).
"""
from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np


def stats(xs) -> str:
    if not len(xs):
        return "n 0"
    a = np.asarray(xs, float) * 1e3
    return f"median {np.median(a):8.2f} ms | p95 {np.percentile(a, 95):8.2f} ms | n {len(a)}"


def bench_ik(n: int, sk) -> tuple[list[float], int]:
    """IK on n random reachable targets of the engine's first arm: (times [s], how many solved)."""
    rng = np.random.default_rng(0)
    arm = next(iter(sk.kin))
    kin, ik = sk.kin[arm], sk.ik[arm]
    ts, ok = [], 0
    for _ in range(n):
        q_goal = kin.q_ready + 0.35 * rng.uniform(kin.lower - kin.q_ready, kin.upper - kin.q_ready)
        T = kin.fk(q_goal)
        t = time.perf_counter()
        ok += ik.solve(T) is not None
        ts.append(time.perf_counter() - t)
    return ts, ok


def _model(kernel, cell: str, n: int):
    """The cell's geometric model for n screws, from a composed domain's world instance."""
    d = kernel.compose("box-assembly", cell=cell, levels=["L0", "L1", "L2"], optimize=False, screws=n)
    return d.initial["world"]["geo"].model


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ns", default="1,2,4,8,16,32,60")
    ap.add_argument("--limit", type=float, default=300.0)
    ap.add_argument("--ik", type=int, default=40)
    ap.add_argument("--domains", default="optimized,original")
    ap.add_argument("--cell", default="dualarm-cell")
    args = ap.parse_args()
    ns = [int(x) for x in args.ns.split(",")]

    from setplan.cli import plan_once
    from setplan.kernel import Kernel
    print(f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | "
          f"os.cpu_count()={os.cpu_count()} | python {platform.python_version()} | cell {args.cell}", flush=True)
    kernel = Kernel.discover()
    ik_t, ik_ok = bench_ik(args.ik, _model(kernel, args.cell, 1).engine)
    print(f"IK (placo, random reachable targets, first arm): {stats(ik_t)} | solved {ik_ok}/{args.ik}", flush=True)

    rows, motions = [], {}
    for dom in args.domains.split(","):
        optimize = dom == "optimized"
        motions[dom] = []
        for n in ns:
            _model(kernel, args.cell, n).engine.forget()     # no cache carried over from earlier runs
            t = time.perf_counter()
            dom_, res, rep = plan_once(kernel, "box-assembly", {"screws": n}, optimize, ["L0", "L1", "L2"], 0,
                                       cell=args.cell)
            wall = time.perf_counter() - t
            eng = (dom_.original or dom_).initial["world"]["geo"].model.engine
            log = eng.motion_log
            motions[dom] += log
            how: dict[str, int] = {}
            for _, h, _ in log:
                how[h] = how.get(h, 0) + 1
            rows.append((dom, n, res.status, None if rep is None else rep.valid, res.plan_length, res.backtracks,
                         wall, stats([x[2] for x in log]), how, eng.cache.stats()))
            r = rows[-1]
            print(f"{dom:9s} N={n:2d} {r[2]:8s} valid={r[3]} len={r[4]:4d} backtracks={r[5]:3d} "
                  f"L0->L2 {wall:7.2f} s | motions: {r[7]} | {how}", flush=True)
            if wall > args.limit:
                print(f"{dom}: N={n} took {wall:.0f} s > {args.limit:.0f} s; sweep of this domain stopped", flush=True)
                break

    print()
    print(f"machine: {platform.platform()} | {platform.processor() or platform.machine()} | "
          f"os.cpu_count()={os.cpu_count()} | python {platform.python_version()}")
    print(f"IK (placo, random reachable targets): {stats(ik_t)} | solved {ik_ok}/{args.ik}")
    for dom, ms in motions.items():
        print(f"motion queries computed, {dom}: all {stats([m[2] for m in ms])}")
        rrt = [m[2] for m in ms if m[1] == "rrtconnect"]
        print(f"    of which RRTConnect: {stats(rrt)}")
    print(f"{'domain':9s} | {'N':>2s} | {'status':8s} | {'valid':5s} | {'len':>4s} | {'backtr':>6s} | "
          f"{'L0->L2 s':>8s} | motion planning per computed query")
    print("-" * 120)
    for dom, n, st, valid, ln, bt, wall, ms, _how, _ in rows:
        print(f"{dom:9s} | {n:2d} | {st:8s} | {valid!s:5s} | {ln:4d} | {bt:6d} | {wall:8.2f} | {ms}")


if __name__ == "__main__":
    main()
