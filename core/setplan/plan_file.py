"""Plan files (`setplan plan --json FILE`): written versioned and whole, read back checked.

The format is published as a JSON Schema (docs/schema/plan.schema.json, shipped with the
kernel as setplan/plan.schema.json). Every plan file a command writes carries
`schema_version` and goes through `write_plan_json` (strict JSON, written atomically).
Every reader goes through `load_plan_json`, which checks the file (a regular file within
MAX_PLAN_BYTES), parses it as strict JSON and validates it against the schema before any
work, so that a malformed file is one PlanFileError naming the file and the first bad field
instead of a traceback, a hang or a silent "None" later on.
"""
from __future__ import annotations

import functools
import json
import math
import re
from pathlib import Path
from typing import Any

from .files import ReadError, read_checked, write_atomic
from .json_schema import Schema
from .model_refs import is_reference, portable_path

SCHEMA_VERSION = 1
SCHEMA_FILE = Path(__file__).with_name("plan.schema.json")
MAX_PLAN_BYTES = 512 * 1024 * 1024   # a 60-part geometric plan with trajectories is ~50 MB
MAX_TREE_DEPTH = 64                  # plan trees are as deep as the number of levels (+ failures)


class PlanFileError(ReadError):
    """A plan file that cannot be read as a plan: `path: message` (exit code 2)."""


@functools.cache
def plan_schema() -> Schema:
    """The published plan schema, loaded once."""
    return Schema(json.loads(SCHEMA_FILE.read_text(encoding="utf-8")))


# --------------------------------------------------------------------------- writing
def plan_document(data: dict) -> dict:
    """`data` (a PlanResult's to_json()) as the plan file holds it: versioned, its scene's model
    files referred to by package and relative path (`portable_scene`)."""
    doc = {"schema_version": SCHEMA_VERSION, **{k: v for k, v in data.items() if k != "schema_version"}}
    extras = doc.get("extras")
    if isinstance(extras, dict) and isinstance(extras.get("scene"), dict):
        doc["extras"] = dict(extras, scene=portable_scene(extras["scene"]))
    return doc


MODEL_FIELDS = {"arms": ("urdf", "srdf"), "objects": ("mesh", "file", "path")}


def portable_scene(scene: dict) -> dict:
    """The scene with the model files of its arms (under their `package_dirs`) and objects (in a
    Python package) as `package://` references (model_refs.py), so that the plan file reads the
    same on another machine; `package_dirs` go once every model file of a mechanism is a reference."""
    out = dict(scene)
    for group, fields in MODEL_FIELDS.items():
        items = scene.get(group)
        if not isinstance(items, list):
            continue
        moved = []
        for item in items:
            if not isinstance(item, dict):
                moved.append(item)
                continue
            roots = [r for r in item.get("package_dirs") or () if isinstance(r, str)]
            new = dict(item, **{f: portable_path(item[f], roots) for f in fields if isinstance(item.get(f), str)})
            if "package_dirs" in new and all(is_reference(new[f]) for f in fields if isinstance(new.get(f), str)):
                del new["package_dirs"]
            moved.append(new)
        out[group] = moved
    return out


def _finite(value: Any) -> Any:
    """`value` with every NaN or infinity replaced by None (strict JSON has neither)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def write_plan_json(path: str | Path, data: dict) -> Path:
    """Write a plan file: `schema_version` first, strict JSON, all at once (files.write_atomic:
    a failed write leaves no partial file and raises WriteError naming the file)."""
    doc = plan_document(data)
    try:
        text = _lines(doc)
    except ValueError:                              # a NaN somewhere in what a plugin added
        text = _lines(_finite(json.loads(json.dumps(doc, default=str))))
    return write_atomic(path, text + "\n")


def _lines(doc: dict) -> str:
    """One top-level field per line and one element per line of a list (a plan step, a
    failure): readable and greppable, each line made by json's C encoder (an indented dump
    goes through the pure-Python one: 60 parts, 10 MB of trajectories, about five times slower)."""
    def one(v) -> str:
        return json.dumps(v, default=str, allow_nan=False)
    out = []
    for k, v in doc.items():
        if isinstance(v, list) and v:
            body = ",\n  ".join(one(e) for e in v)
            out.append(f" {one(k)}: [\n  {body}\n ]")
        else:
            out.append(f" {one(k)}: {one(v)}")
    return "{\n" + ",\n".join(out) + "\n}"


# --------------------------------------------------------------------------- reading
class _NotFinite(ValueError):
    """NaN, Infinity or a float literal out of range: strict JSON has no such numbers."""

    def __init__(self, token: str) -> None:
        self.token = token
        super().__init__(token)


def _no_constant(token: str) -> float:
    raise _NotFinite(token)


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _NotFinite(text)
    return value


def _where(text: str, token: str) -> str:
    """`field 'key' (line N)` of the first value `token` in `text` (or just the line)."""
    value = re.search(r'"((?:[^"\\]|\\.)*)"\s*:\s*' + re.escape(token) + r"(?![\w.])", text)
    at = value.start() if value else text.find(token)
    line = f"line {text.count(chr(10), 0, max(at, 0)) + 1}"
    return f"field {value.group(1)!r} ({line})" if value else line


def _tree_depth(nodes: Any) -> int:
    """How deep the plan tree nests (children and failed partial plans), without recursion."""
    deepest, todo = 0, [(nodes, 1)]
    while todo:
        items, depth = todo.pop()
        if not isinstance(items, list):
            continue
        deepest = max(deepest, depth) if items else deepest
        if depth > MAX_TREE_DEPTH:
            break
        for node in items:
            if isinstance(node, dict):
                todo.append((node.get("children"), depth + 1))
                for fail in node.get("failed") if isinstance(node.get("failed"), list) else ():
                    if isinstance(fail, dict):
                        todo.append((fail.get("partial"), depth + 1))
    return deepest


def _upgrade(data: dict) -> dict:
    """A file written before the format was versioned, read as version 1: the same fields,
    less `plan_optimized` (then null) and the levels' `reused` (then 0)."""
    data = dict(data, schema_version=SCHEMA_VERSION)
    data.setdefault("plan_optimized", None)
    if isinstance(data.get("levels"), dict):
        data["levels"] = {name: dict({"reused": 0}, **stats) if isinstance(stats, dict) else stats
                          for name, stats in data["levels"].items()}
    return data


def check_plan_data(data: Any, path: str | Path = "<plan>") -> dict:
    """`data` if it is a plan as the schema describes it; else PlanFileError naming the first
    bad field. A plan without `schema_version` is read as version 1 (see `_upgrade`)."""
    if not isinstance(data, dict):
        raise PlanFileError(path, f"is not a plan: a plan file holds a JSON object, this one "
                                  f"{'null' if data is None else 'a ' + type(data).__name__} "
                                  f"(write one with `setplan plan --json FILE`)")
    version = data.get("schema_version")
    if version is None and "schema_version" not in data:
        data = _upgrade(data)
    elif isinstance(version, int) and not isinstance(version, bool) and version > SCHEMA_VERSION:
        raise PlanFileError(path, f"is a plan file of format version {version}; this setplan reads "
                                  f"version {SCHEMA_VERSION} (update setplan)")
    depth = _tree_depth(data.get("tree"))
    if depth > MAX_TREE_DEPTH:
        raise PlanFileError(path, f"field 'tree': the plan tree is nested deeper than {MAX_TREE_DEPTH}")
    problem = plan_schema().first_error(data)
    if problem is not None:
        field, what = problem
        if not field and what.startswith("missing"):
            raise PlanFileError(path, f"is not a plan written by `setplan plan --json`: {what}")
        raise PlanFileError(path, f"field {field!r} {what}")
    return data


def load_plan_json(path: str | Path, product: str | None = None) -> dict:
    """Read and check a plan file; raise PlanFileError naming the file on any problem.

    With `product`, a plan of another product (its domain is `product@cell`) is refused."""
    try:
        raw = read_checked(path, "plan file", MAX_PLAN_BYTES)
    except ReadError as exc:
        raise PlanFileError(exc.path, exc.problem) from None
    if not raw.strip():
        raise PlanFileError(path, "is empty (write a plan with `setplan plan --json FILE`)")
    try:
        data = json.loads(raw.decode("utf-8"), parse_constant=_no_constant, parse_float=_finite_float)
    except UnicodeDecodeError as exc:
        raise PlanFileError(path, f"is not UTF-8 text (byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        opened = raw.count(b"{") + raw.count(b"[") - raw.count(b"}") - raw.count(b"]")
        cut = exc.pos >= len(raw.rstrip()) - 1 or exc.msg.startswith("Unterminated") or opened > 0
        raise PlanFileError(path, f"is not valid JSON{' (it looks truncated)' if cut else ''}: "
                                  f"{exc.msg} (line {exc.lineno}, column {exc.colno})") from None
    except _NotFinite as exc:
        raise PlanFileError(path, f"{_where(raw.decode('utf-8'), exc.token)}: {exc.token[:20]} is not a "
                                  f"finite number (a plan file holds finite numbers only)") from None
    except ValueError as exc:                 # an integer of 10^5 digits
        raise PlanFileError(path, f"is not a plan: unreadable value ({exc})") from None
    except RecursionError:
        raise PlanFileError(path, "is not a plan: JSON nested too deeply") from None
    data = check_plan_data(data, path)
    if product is not None:
        planned = data["domain"].split("@", 1)[0]
        if planned != product:
            raise PlanFileError(path, f"is a plan of product {planned!r} (domain {data['domain']!r}), "
                                      f"not of {product!r}")
    return data
