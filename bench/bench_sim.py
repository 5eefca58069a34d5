"""Benchmark of the L3 simulation and localization (not a test).

Prints: scene build, physics step, render per frame (static depth cloud, wrist RGB, GIF
frame), and localization time and error per object over seeds (error vs ground truth).
Run:  .venv/bin/python bench/bench_sim.py [n_seeds]
      .venv/bin/python bench/bench_sim.py --run 1,4 [--cell dualarm-cell] [--record DIR]
        closed-loop runs (plan + execute in the cell with the "sim" executor): whole-run time,
        execution time per step (by skill), render times, localization time and error.
"""
from __future__ import annotations

import os
import platform
import sys
import time

import numpy as np
from setplan_dualarm_cell import layout as L
from setplan_dualarm_cell.sim import LOOSE, OBJECT_COLOR, SimCell
from setplan_panda.model import arm_model
from setplan_sim.se3 import make_T, pose_error, rot_z
from setplan_vision.localizer import ObjectSpec, localize

OBJECT_SIZES = {n: L.DEFAULT_SIZES[n] for n in LOOSE}


def _median_ms(fn, n=10):
    t = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(t))


def main(n_seeds: int = 5) -> None:
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}")
    t0 = time.perf_counter()
    cell = SimCell(n_screws=60, seed=0, arm=arm_model())
    print(f"scene build (60 screws, 2 Pandas, incl. 0.3 s settling): {cell.build_time:.2f} s")
    t0 = time.perf_counter()
    cell.render_static()
    print(f"first picture of the process (shader compile): {time.perf_counter() - t0:.2f} s")
    t0 = time.perf_counter()
    n = 1000
    cell.step(n)
    print(f"physics step (idle arms): {(time.perf_counter() - t0) / n * 1e3:.3f} ms")
    q = cell.arms["left"].q_cmd
    out = cell.execute_many({"left": [q + 0.3], "right": [cell.arms["right"].q_cmd - 0.3]}, duration=2.0, settle=0.0)
    print(f"physics step (both arms moving, execute loop incl.): {out.wall_time / out.n_steps * 1e3:.3f} ms "
          f"({out.duration:.1f} s simulated in {out.wall_time:.2f} s)")
    cell.reset(0)
    print(f"render static depth {cell.static_cam.width}x{cell.static_cam.height} -> world cloud: "
          f"{_median_ms(cell.render_static):.1f} ms/frame")
    w = cell.wrist_cams["left"]
    print(f"render wrist RGB {w.width}x{w.height}: {_median_ms(lambda: cell.render_wrist('left')):.1f} ms/frame")
    print(f"render GIF frame {cell.overview_cam.width}x{cell.overview_cam.height}: "
          f"{_median_ms(cell.render_overview):.1f} ms/frame")

    specs = [ObjectSpec(n, OBJECT_SIZES[n], OBJECT_COLOR[n]) for n in OBJECT_SIZES]
    priors = {n: make_T(rot_z(p.yaw), p.xyz) for n, p in L.NOMINAL.items()}
    rows, times = {n: [] for n in OBJECT_SIZES}, []
    for seed in range(n_seeds):
        cell.reset(seed)
        cloud = cell.render_static()
        t0 = time.perf_counter()
        est = localize(cloud.points, specs, priors, cell.workspace_bounds, cloud.camera_position)
        times.append(time.perf_counter() - t0)
        for n in OBJECT_SIZES:
            et, er = pose_error(est[n].pose, cell.ground_truth_pose(n))
            init = np.linalg.norm(cell.ground_truth_pose(n)[:2, 3] - priors[n][:2, 3])
            rows[n].append((et, np.degrees(er), init, est[n].fitness))
    print(f"\nlocalization over {n_seeds} seeds (noise {cell.noise * 100:.0f} cm, yaw +-{np.degrees(cell.yaw_noise):.0f} deg): "
          f"{np.median(times) * 1e3:.0f} ms median for all 4 objects (max {max(times) * 1e3:.0f} ms)")
    print(f"{'object':12s} {'err mean mm':>11s} {'err max mm':>10s} {'rot mean deg':>12s} {'rot max deg':>11s} "
          f"{'init off mm':>11s} {'fitness':>7s}")
    for n, r in rows.items():
        r = np.array(r)
        print(f"{n:12s} {r[:, 0].mean() * 1e3:11.2f} {r[:, 0].max() * 1e3:10.2f} {r[:, 1].mean():12.2f} "
              f"{r[:, 1].max():11.2f} {r[:, 2].mean() * 1e3:11.1f} {r[:, 3].min():7.2f}")


def run(ns: list[int], record_dir: str | None = None, seed: int = 0, cell: str = "dualarm-cell") -> None:
    """Closed-loop runs: L0..L2 planning with every L2 step executed in the cell."""
    from setplan_sim.executor import SimExecutor

    from setplan import Kernel
    from setplan.planning import plan
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, cell {cell}")
    kernel = Kernel.discover()
    for n in ns:
        t0 = time.perf_counter()
        domain = kernel.compose("box-assembly", cell=cell, levels=["L0", "L1", "L2"], screws=n, noise=0.05, seed=seed)
        record = os.path.join(record_dir, f"run_{n}.gif") if record_dir else None
        ex = SimExecutor(domain, seed=seed, record=record)
        result = plan(domain, executor=ex)
        rep = ex.finish()
        wall = time.perf_counter() - t0
        print(f"\nN = {n}: {result.status} {result.reason[:200]}; plan length {result.plan_length}, backtracks "
              f"{result.backtracks}; whole run {wall:.1f} s (planning {result.planning_time_s:.1f} s, execution "
              f"{result.execution_time_s:.1f} s incl. sensing), goal in sim {rep['goal_in_sim']}")
        by: dict[str, list] = {}
        for st in rep["steps"]:
            by.setdefault(st["skill"], []).append(st)
        print(f"  {'skill':18s} {'n':>3s} {'wall s/step':>11s} {'sim s/step':>10s} {'failed':>6s}")
        for k, v in by.items():
            print(f"  {k:18s} {len(v):3d} {np.mean([x['wall_s'] for x in v]):11.2f} "
                  f"{np.mean([x['sim_s'] for x in v]):10.2f} {sum(not x.get('ok') for x in v):6d}")
        r = rep["render"]
        print(f"  render: static depth {r['static_mean_s']} s/frame over {r['static_n']} (first of the process "
              f"incl. shader compile), GIF frames {r['frames']}; physics {rep['physics_s']} s for "
              f"{rep['physics_steps']} steps")
        loc = rep["localization"]
        if loc:
            print(f"  localization: {len(loc)} estimates, error max {max(x['error_mm'] for x in loc):.2f} mm / "
                  f"{max(x['error_deg'] for x in loc):.2f} deg, mean {np.mean([x['error_mm'] for x in loc]):.2f} mm; "
                  f"time {np.mean([x['time_s'] for x in loc]):.3f} s per object (registration)")
        if rep["events"]:
            print("  events:", "; ".join(rep["events"])[:600])


if __name__ == "__main__":
    if "--run" in sys.argv:
        args = sys.argv[1:]
        ns = [int(x) for x in args[args.index("--run") + 1].split(",")]
        rec = args[args.index("--record") + 1] if "--record" in args else None
        run(ns, rec, cell=args[args.index("--cell") + 1] if "--cell" in args else "dualarm-cell")
    else:
        main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
