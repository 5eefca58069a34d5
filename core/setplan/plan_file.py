"""Reading a plan file (`setplan plan --json FILE`) back, for `setplan explain` and other readers.

A plan file on disk may be empty, truncated, not JSON, JSON of another kind, or a plan of
another product: every such case is one PlanFileError that names the file and says what is
wrong, so commands answer with a message instead of a traceback or a silent "None".
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

MAX_PLAN_BYTES = 512 * 1024 * 1024   # a 60-part geometric plan with trajectories is ~50 MB
MAX_TREE_DEPTH = 64                  # plan trees are as deep as the number of levels (+ failures)
REQUIRED = {"success": bool, "status": str, "domain": str, "plan_length": int, "backtracks": int,
            "planning_time_s": (int, float), "levels": dict, "tree": list}


class PlanFileError(ValueError):
    """A plan file that cannot be read as a plan: `path: message`."""

    def __init__(self, path: str | Path, message: str) -> None:
        self.path, self.problem = str(path), message
        super().__init__(f"{path}: {message}")

    def __reduce__(self):           # crosses process pools intact
        return type(self), (self.path, self.problem)


def _is(value: Any, kind: type | tuple) -> bool:
    if isinstance(value, bool) and kind is not bool:
        return False
    if not isinstance(value, kind):
        return False
    return not isinstance(value, float) or math.isfinite(value)


def _check_nodes(path: Path, nodes: Any, where: str, depth: int) -> None:
    """Each node needs what a reader prints: its level and step; children and failures nest."""
    if depth > MAX_TREE_DEPTH:
        raise PlanFileError(path, f"{where}: the plan tree is nested deeper than {MAX_TREE_DEPTH}")
    if not isinstance(nodes, list):
        raise PlanFileError(path, f"{where} must be a list, got {type(nodes).__name__}")
    for k, node in enumerate(nodes):
        here = f"{where}[{k}]"
        if not isinstance(node, dict):
            raise PlanFileError(path, f"{here} must be an object, got {type(node).__name__}")
        for key in ("level", "step"):
            if not isinstance(node.get(key), str):
                raise PlanFileError(path, f"{here}.{key} must be a string")
        _check_nodes(path, node.get("children", []), f"{here}.children", depth + 1)
        failed = node.get("failed", [])
        if not isinstance(failed, list):
            raise PlanFileError(path, f"{here}.failed must be a list")
        for j, fail in enumerate(failed):
            if not isinstance(fail, dict) or not all(isinstance(fail.get(x), str) for x in ("step", "level", "reason")):
                raise PlanFileError(path, f"{here}.failed[{j}] needs step, level and reason strings")
            _check_nodes(path, fail.get("partial", []), f"{here}.failed[{j}].partial", depth + 1)


def check_plan_data(data: Any, path: str | Path = "<plan>") -> dict:
    """`data` if it has the shape `setplan plan --json` writes; else PlanFileError."""
    path = Path(path)
    if not isinstance(data, dict):
        raise PlanFileError(path, f"is not a plan: a plan file holds a JSON object, this one a "
                                  f"{type(data).__name__} (write one with `setplan plan --json FILE`)")
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise PlanFileError(path, f"is not a plan written by `setplan plan --json`: missing "
                                  f"{', '.join(missing)}")
    for key, kind in REQUIRED.items():
        if not _is(data[key], kind):
            raise PlanFileError(path, f"field {key!r} has the wrong type ({type(data[key]).__name__})")
    for name, stats in data["levels"].items():
        if not isinstance(stats, dict) or not all(_is(stats.get(k), (int, float)) for k in ("steps", "backtracks", "time_s")):
            raise PlanFileError(path, f"levels.{name} needs numbers steps, backtracks and time_s")
    _check_nodes(path, data["tree"], "tree", 0)
    for key in ("plan", "plan_optimized"):          # flat bottom-level plans, when present
        steps = data.get(key)
        if steps is None:                           # absent, or an original run's plan_optimized
            continue
        if not isinstance(steps, list):
            raise PlanFileError(path, f"field {key!r} must be a list of steps")
        for k, step in enumerate(steps):
            if not isinstance(step, dict) or not all(isinstance(step.get(x, {}), dict) for x in ("bindings", "params")):
                raise PlanFileError(path, f"{key}[{k}] must be a step object (bindings and params objects)")
    return data


def load_plan_json(path: str | Path, product: str | None = None) -> dict:
    """Read and check a plan file; raise PlanFileError naming the file on any problem.

    With `product`, a plan of another product (its domain is `product@cell`) is refused."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_PLAN_BYTES:
            raise PlanFileError(path, f"is {size / 2**20:.0f} MiB, more than a plan file can be "
                                      f"({MAX_PLAN_BYTES // 2**20} MiB)")
        raw = path.read_bytes()
    except FileNotFoundError:
        raise PlanFileError(path, "no such file") from None
    except IsADirectoryError:
        raise PlanFileError(path, "is a directory, not a plan file") from None
    except OSError as exc:
        raise PlanFileError(path, f"cannot be read: {exc.strerror or exc}") from None
    if not raw.strip():
        raise PlanFileError(path, "is empty (write a plan with `setplan plan --json FILE`)")
    try:
        data = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise PlanFileError(path, f"is not UTF-8 text (byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        opened = raw.count(b"{") + raw.count(b"[") - raw.count(b"}") - raw.count(b"]")
        cut = exc.pos >= len(raw.rstrip()) - 1 or exc.msg.startswith("Unterminated") or opened > 0
        raise PlanFileError(path, f"is not valid JSON{' (it looks truncated)' if cut else ''}: "
                                  f"{exc.msg} (line {exc.lineno}, column {exc.colno})") from None
    except ValueError as exc:                 # e.g. an integer of 10^5 digits
        raise PlanFileError(path, f"is not a plan: unreadable value ({exc})") from None
    except RecursionError:
        raise PlanFileError(path, "is not a plan: JSON nested too deeply") from None
    check_plan_data(data, path)
    if product is not None:
        planned = data["domain"].split("@", 1)[0]
        if planned != product:
            raise PlanFileError(path, f"is a plan of product {planned!r} (domain {data['domain']!r}), "
                                      f"not of {product!r}")
    return data
