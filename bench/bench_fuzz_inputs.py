"""Fuzz benchmark (not a test): structure-aware mutations of the shipped product file and of plan
files; counts what was accepted, refused with the one error type (naming the file), and what
escaped as any other exception (target: 0), with the slowest answer (target: none over 2 s).

Three parts:
- product file: mutations of the embedded box-assembly.yaml, loaded in-process;
- plan file (reader): mutations of a small hand-made plan, `load_plan_json` + `explain`;
- plan file (commands): mutations of a real one-screw L0-L2 plan file (scene, trajectories,
  failed refinements) written by `setplan plan` here, plus special files (FIFO, /dev/zero,
  /dev/urandom, a directory, a sparse file over the size limit, a missing file), each given
  to `setplan explain` and `setplan view` (setplan.cli.main, in-process: plugin discovery
  included, interpreter start-up not). An answer is right when the exit code is 0, or non-zero
  with exactly one line on stderr that names the file and no traceback.

Run: .venv/bin/python bench/bench_fuzz_inputs.py [--runs 3000] [--seed 0] [--parts product,reader,commands]
The same mutations, fewer of them, run as hypothesis tests (test_product_file_fuzz.py,
tests/test_plan_file.py, tests/test_json_schema.py).
"""
from __future__ import annotations

import argparse
import collections
import contextlib
import io
import json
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

SLOW_S = 2.0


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


def _command(argv: list[str], path: Path) -> tuple[int | str, float, str, float]:
    """(exit code or 'uncaught: ...', seconds, verdict, CPU seconds) of one in-process command
    on `path` (CPU seconds: what the answer costs on a machine shared with other work)."""
    from setplan.cli import main
    out, err = io.StringIO(), io.StringIO()
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code: int | str = main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 2
    except BaseException as exc:   # noqa: BLE001 - what the fuzzer counts
        return (f"uncaught: {type(exc).__name__}: {exc}"[:200], time.perf_counter() - t0, "uncaught",
                time.process_time() - c0)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    text = err.getvalue()
    lines = [line for line in text.splitlines() if line.strip()]
    if "Traceback" in text:
        return code, seconds, f"traceback: {text[-200:]}", cpu
    if code != 0 and not (len(lines) == 1 and str(path) in lines[0]):
        return code, seconds, f"not one line naming the file: {text[:200]!r}", cpu
    return code, seconds, "ok", cpu


def _real_plan(directory: Path) -> dict:
    """A one-screw L0-L2 plan file written by `setplan plan` (~5 s)."""
    from setplan.cli import main
    path = directory / "base.json"
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(["plan", "--screws", "1", "--levels", "L0,L1,L2", "--json", str(path)]) == 0
    return json.loads(path.read_text())


def run_commands(runs: int, seed: int, directory: Path) -> bool:
    base = _real_plan(directory)
    view_dir = directory / "view"
    codes = {c: collections.Counter() for c in ("explain", "view")}
    times: dict[tuple[str, bool], list[float]] = collections.defaultdict(list)
    slowest: tuple[float, str, int] = (0.0, "", -1)
    slowest_cpu: tuple[float, str, int] = (0.0, "", -1)
    wrong, specials = [], 0
    for cmd in ("explain", "view"):                 # warm imports and mesh assets: not a case
        _command([cmd, str(directory / "base.json")] + (["--out", str(view_dir)] if cmd == "view" else []),
                 directory / "base.json")
    t0 = time.perf_counter()
    for k in range(runs):
        rnd = random.Random(seed * 1_000_003 + k)
        if rnd.random() < 0.05:
            path, specials = plan_mutations.special_file(rnd, directory), specials + 1
        else:
            path = directory / f"case{k}.json"
            path.write_bytes(plan_mutations.mutate(rnd, base))
        for cmd in ("explain", "view"):
            argv = [cmd, str(path)] + (["--out", str(view_dir)] if cmd == "view" else [])
            code, seconds, verdict, cpu = _command(argv, path)
            codes[cmd][code if isinstance(code, int) else "uncaught"] += 1
            times[(cmd, code == 0)].append(seconds)
            if seconds > slowest[0]:
                slowest = (seconds, cmd, k)
            if cpu > slowest_cpu[0]:
                slowest_cpu = (cpu, cmd, k)
            if verdict != "ok":
                wrong.append((k, cmd, code, verdict))
        if path.is_file() and path.parent == directory:
            path.unlink()
    wall = time.perf_counter() - t0
    print(f"plan file (commands): {runs} cases ({runs - specials} mutations of a one-screw L0-L2 plan file, "
          f"{specials} special files) in {wall:.1f} s")
    for cmd in ("explain", "view"):
        shown = ", ".join(f"exit {c}: {n}" for c, n in sorted(codes[cmd].items(), key=str))
        line = f"  setplan {cmd}: {shown}"
        for ok, label in ((False, "refused"), (True, "accepted")):
            ts = times[(cmd, ok)]
            if ts:
                line += f"; {label} median {statistics.median(ts) * 1e3:.0f} ms, max {max(ts) * 1e3:.0f} ms"
        print(line)
    over = sum(t > SLOW_S for ts in times.values() for t in ts)
    over_refused = sum(t > SLOW_S for (_, ok), ts in times.items() if not ok for t in ts)
    print(f"  slowest answer {slowest[0]:.2f} s wall (setplan {slowest[1]}, case {slowest[2]}), "
          f"{slowest_cpu[0]:.2f} s CPU (setplan {slowest_cpu[1]}, case {slowest_cpu[2]}); "
          f"over {SLOW_S:.0f} s: {over} (of them refusals: {over_refused}); wrong answers (uncaught, traceback, not one line naming the file): "
          f"{len(wrong)}")
    for k, cmd, code, verdict in wrong[:10]:
        print(f"  case {k} setplan {cmd} -> {code}: {verdict}")
    return not wrong and over == 0


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--parts", default="product,reader,commands")
    args = ap.parse_args()
    parts = set(args.parts.split(","))
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        if "product" in parts:
            ok &= run("product file", product_mutations, args.runs, args.seed, Path(tmp))
        if "reader" in parts:
            ok &= run("plan file (reader)", plan_mutations, args.runs, args.seed, Path(tmp))
        if "commands" in parts:
            ok &= run_commands(args.runs, args.seed, Path(tmp))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
