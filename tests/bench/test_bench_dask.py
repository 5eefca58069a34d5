"""`setplan bench --scheduler` on a Dask LocalCluster: a geometric (L0-L2) sweep runs each run
in a process of its own, so its rows are what a direct plan with the same seed gives whatever
the worker ran before; a worker killed in the middle of a sweep loses no row."""
from __future__ import annotations

import csv
import os
import signal
import threading
import time
from pathlib import Path

import pytest

from setplan.cli import main, plan_once

distributed = pytest.importorskip("dask.distributed")

PRODUCT = "box-assembly"
FIELDS = ("success", "plan_length", "backtracks", "valid")


def rows_of(path: Path) -> dict[tuple, dict]:
    with open(path, newline="") as fh:
        return {(int(r["screws"]), r["domain"], int(r["seed"])): r for r in csv.DictReader(fh)}


_KERNEL: list = []


def direct(screws: int, domain: str, seed: int, levels: list[str]) -> dict:
    """What `plan_once` gives in this process for one sweep point (the sweep's defaults)."""
    from setplan.kernel import Kernel
    if not _KERNEL:
        _KERNEL.append(Kernel.discover())
    run = plan_once(_KERNEL[0], PRODUCT, {"screws": screws}, domain == "optimized", levels, seed,
                    reuse=False)
    return {"success": str(run.result.success), "plan_length": str(run.result.plan_length),
            "backtracks": str(run.result.backtracks), "valid": str(run.valid)}


def test_geometric_rows_on_one_worker_are_fresh_runs(tmp_path):
    """Two L0-L2 runs one after the other on one worker: each equals a direct plan."""
    levels = ["L0", "L1", "L2"]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        out = tmp_path / "l2"
        assert main(["bench", "--product", PRODUCT, "--screws", "1", "--runs", "2", "--levels", ",".join(levels),
                     "--domains", "original", "--seed", "3", "--out", str(out), "-q",
                     "--scheduler", cluster.scheduler_address]) == 0
    rows = rows_of(out / "runs.csv")
    assert sorted(rows) == [(1, "original", 3), (1, "original", 4)]
    for (screws, domain, seed), row in rows.items():
        assert {f: row[f] for f in FIELDS} == direct(screws, domain, seed, levels), (screws, domain, seed)


def _kill_a_busy_worker(cluster, runs_csv: Path, killed: list) -> None:
    """Once the first row is in, SIGKILL a worker process the scheduler has a run on."""
    with distributed.Client(cluster.scheduler_address) as client:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if runs_csv.exists() and len(runs_csv.read_text().splitlines()) >= 2:
                busy = {addr for addr, keys in client.processing().items() if keys}
                for nanny in cluster.workers.values():
                    if nanny.worker_address in busy and nanny.process is not None:
                        os.kill(nanny.process.pid, signal.SIGKILL)
                        killed.append(nanny.worker_address)
                        return
            time.sleep(0.05)


def test_a_worker_killed_mid_sweep_loses_no_row(tmp_path):
    levels = ["L0", "L1"]
    points = [(s, d, seed) for s in (60, 80) for d in ("original", "optimized") for seed in (0, 1)]
    out = tmp_path / "killed"
    killed: list = []
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        killer = threading.Thread(target=_kill_a_busy_worker, args=(cluster, out / "runs.csv", killed))
        killer.start()
        try:
            assert main(["bench", "--product", PRODUCT, "--screws", "60,80", "--runs", "2", "--levels",
                         ",".join(levels), "--out", str(out), "-q", "--scheduler", cluster.scheduler_address]) == 0
        finally:
            killer.join()
    assert killed, "no worker was busy once the first row was in"
    rows = rows_of(out / "runs.csv")
    assert sorted(rows) == sorted(points)
    for key in points:
        assert {f: rows[key][f] for f in FIELDS} == direct(*key, levels), key
