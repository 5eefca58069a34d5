"""Benchmark of the L3 simulation and localization (not a test).

Prints: scene build, physics step, render per frame (static depth cloud, wrist RGB, GIF
frame), and localization time and error per object over seeds (error vs ground truth).
Run:  .venv/bin/python bench/bench_sim.py [n_seeds]
"""
from __future__ import annotations

import os
import platform
import sys
import time

import numpy as np

from setplan_dualarm_cell import layout as L
from setplan_dualarm_cell.sim import SimCell
from setplan_dualarm_cell.sim.placement import OBJECT_SIZES
from setplan_dualarm_cell.sim.scene import OBJECT_COLOR
from setplan_dualarm_cell.sim.se3 import make_T, pose_error, rot_z
from setplan_vision.localizer import ObjectSpec, localize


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
    cell = SimCell(n_screws=60, seed=0)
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


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
