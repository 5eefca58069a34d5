"""Structure-aware mutations of a plan file (`setplan plan --json`), for the property tests and
the fuzz benchmark (bench/bench_fuzz_inputs.py): drop keys, change types, extreme numbers,
deep nesting, truncation, bytes. `mutate(rnd)` is driven by a `random.Random`."""
from __future__ import annotations

import copy
import json
import random
import tempfile
import time
from pathlib import Path

from setplan.explain import explain_plan_json
from setplan.plan_file import PlanFileError, load_plan_json

STATS = {"steps": 2, "searches": 1, "expansions": 2, "generated": 4, "backtracks": 0, "time_s": 0.001,
         "reused": 0}
GOOD_PLAN = {
    "schema_version": 1,
    "success": True, "status": "success", "reason": "", "valid": True, "validation": "",
    "domain": "widget@cell", "optimized": False, "plan_length": 2, "backtracks": 0,
    "planning_time_s": 0.01, "execution_time_s": 0.0, "bottom_level": "L1",
    "levels": {"L0": dict(STATS), "L1": dict(STATS)},
    "plan": [{"operator": "move", "level": "L1", "bindings": {"item": "a"}, "params": {}}],
    "plan_optimized": None,
    "tree": [{"level": "L0", "step": "make(a)", "bindings": {"item": "a"}, "operator": "make", "params": {},
              "children": [{"level": "L1", "step": "move(a)", "bindings": {}, "children": [], "failed": []}],
              "failed": [{"step": "grab(a)", "level": "L1", "reason": "no grasp",
                          "partial": [{"level": "L1", "step": "look(a)", "bindings": {}, "children": [],
                                       "failed": []}]}]}],
}
DEEP_MARK = "<deep tree here>"
VALUES = [None, True, 0, -1, 10**30, 1e308, float("inf"), float("nan"), "", "x" * 1000, "\U0001F600",
          [], {}, [1], {"level": 1}, [{"level": "L0"}], [[[]]], {"steps": "many"}]


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def mutate(rnd: random.Random, base: dict | None = None) -> bytes:
    """The bytes of a mutated plan file: `base` (default GOOD_PLAN; a real plan file's data for the
    benchmark) with 1-3 structure-aware changes, then perhaps truncated or with a stray byte."""
    data = copy.deepcopy(GOOD_PLAN if base is None else base)
    for _ in range(rnd.randint(1, 3)):
        paths = [p for p in _paths(data) if p]
        if rnd.random() < 0.5:                 # joint values are most of a real plan: not only them
            paths = [p for p in paths if "q" not in p] or paths
        if not paths:
            break
        path = rnd.choice(paths)
        parent = data
        for part in path[:-1]:
            parent = parent[part]
        op = rnd.randrange(4)
        if op == 0:
            parent.pop(path[-1])
        elif op == 1:
            parent[path[-1]] = copy.deepcopy(rnd.choice(VALUES))
        elif op == 2 and isinstance(parent, dict):
            parent[rnd.choice(["extra", "tree", "levels", "level"])] = copy.deepcopy(rnd.choice(VALUES))
        else:                                  # a deep tree (as text: json.dumps recurses)
            parent[path[-1]] = DEEP_MARK
    depth = rnd.choice([3, 70, 5000])
    deep = '{"level": "L0", "step": "s", "children": [' * depth + "]}" * depth
    text = json.dumps(data, indent=rnd.choice([None, 1])).replace(json.dumps(DEEP_MARK), "[" + deep + "]")
    roll = rnd.random()
    if roll < 0.15:
        text = text[:rnd.randrange(len(text) + 1)]                       # truncated
    elif roll < 0.25:
        return rnd.choice([b"", b"\xff\xfe", b"[1,2]", b"null", b"[" * 100000, b"1" * 10000,
                           b'{"success": true}', text.encode("utf-16")])
    elif roll < 0.35:
        raw = bytearray(text.encode())
        raw.insert(rnd.randrange(len(raw) + 1), rnd.randrange(256))
        return bytes(raw)
    return text.encode()


def check(raw: bytes, directory: Path | None = None) -> tuple[str, float]:
    """'ok' (loaded and explained), 'refused' (a PlanFileError naming the file) or
    'uncaught: ...'; and the seconds it took."""
    t0 = time.perf_counter()
    with tempfile.NamedTemporaryFile("wb", suffix=".json", dir=directory, delete=False) as fh:
        fh.write(raw)
        path = Path(fh.name)
    try:
        explain_plan_json(load_plan_json(path))
        outcome = "ok"
    except PlanFileError as exc:
        outcome = "refused" if str(path) in str(exc) else f"uncaught: error without the file name: {exc}"
    except Exception as exc:        # noqa: BLE001 - what the fuzzer counts
        outcome = f"uncaught: {type(exc).__name__}: {exc}"[:300]
    finally:
        path.unlink()
    return outcome, time.perf_counter() - t0


def special_file(rnd: random.Random, directory: Path) -> Path:
    """A path that is not a plan file a reader may open and read: a FIFO (no writer), a device,
    a directory, a sparse file over the size limit, a missing file."""
    import os
    kind = rnd.choice(["fifo", "zero", "dir", "huge", "missing", "urandom"])
    path = directory / f"special-{kind}-{rnd.randrange(10**9)}.json"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "dir":
        path.mkdir()
    elif kind == "huge":
        from setplan.plan_file import MAX_PLAN_BYTES
        with open(path, "wb") as fh:
            fh.truncate(MAX_PLAN_BYTES + 1)   # sparse: no disk used
    elif kind in ("zero", "urandom"):
        return Path(f"/dev/{kind}")
    return path
