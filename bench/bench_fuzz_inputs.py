"""Fuzz benchmark (not a test): structure-aware mutations of the shipped product file and of a
plan file, loaded in-process; counts what was accepted, refused with the one error type
(naming the file), and what escaped as any other exception (target: 0).

Run: .venv/bin/python bench/bench_fuzz_inputs.py [--runs 3000] [--seed 0]
The same mutations, fewer of them, run as hypothesis tests (test_product_file_fuzz.py,
tests/test_plan_file.py).
"""
from __future__ import annotations

import argparse
import collections
import random
import statistics
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "plugins/designers/box-assembly/tests"), str(ROOT / "tests")]

import plan_mutations
import product_mutations


def run(name: str, module, runs: int, seed: int, directory: Path) -> bool:
    counts: collections.Counter = collections.Counter()
    times, escaped = [], []
    tracemalloc.start()
    t0 = time.perf_counter()
    for k in range(runs):
        rnd = random.Random(seed * 1_000_003 + k)
        outcome, seconds = module.check(module.mutate(rnd), directory)
        times.append(seconds)
        counts[outcome.split(":")[0]] += 1
        if outcome.startswith("uncaught"):
            escaped.append((k, outcome))
    wall = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(f"{name}: {runs} mutations in {wall:.1f} s: accepted {counts['ok']}, refused {counts['refused']}, "
          f"uncaught {counts['uncaught']}; per case median {statistics.median(times) * 1e3:.1f} ms, "
          f"max {max(times) * 1e3:.1f} ms; peak traced memory {peak / 2**20:.1f} MiB")
    for k, outcome in escaped[:10]:
        print(f"  case {k}: {outcome}")
    return not escaped


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        ok = run("product file", product_mutations, args.runs, args.seed, Path(tmp))
        ok &= run("plan file", plan_mutations, args.runs, args.seed, Path(tmp))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
