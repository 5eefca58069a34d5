"""Reading the designer's declarative product file (YAML, safe loader only).

Errors name the file, the line and the field, and nothing is registered from a bad file.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

DEFAULT_FILE = Path(__file__).with_name("box-assembly.yaml")


class ProductFileError(ValueError):
    def __init__(self, path: str, line: int | None, field: str, message: str) -> None:
        self.path, self.line, self.field = path, line, field
        where = f"{path}:{line}" if line else path
        super().__init__(f"{where}: field {field!r}: {message}")


@dataclass(frozen=True)
class ProductSpec:
    name: str
    description: str
    part_sizes: dict[str, tuple[float, float, float]]
    default_screws: int
    min_screws: int
    max_screws: int
    lid_attached: bool
    source: str


def _lines(node: yaml.Node, prefix: str = "") -> dict[str, int]:
    """field path -> 1-based line, from the YAML node tree."""
    out = {}
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            path = f"{prefix}.{key.value}" if prefix else str(key.value)
            out[path] = key.start_mark.line + 1
            out.update(_lines(value, path))
    elif isinstance(node, yaml.SequenceNode):
        for k, item in enumerate(node.value):
            out[f"{prefix}[{k}]"] = item.start_mark.line + 1
            out.update(_lines(item, f"{prefix}[{k}]"))
    return out


def load_product_file(path: str | Path = DEFAULT_FILE) -> ProductSpec:
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise ProductFileError(str(path), mark.line + 1 if mark else None, "<syntax>", str(exc)) from exc
    lines = _lines(node) if node is not None else {}

    def fail(field: str, message: str) -> ProductFileError:
        parent = field
        while parent and parent not in lines:
            parent = parent.rpartition(".")[0]
        return ProductFileError(str(path), lines.get(parent), field, message)

    if not isinstance(data, dict):
        raise fail("<root>", "the product file must be a mapping")

    def need(mapping: Any, key: str, field: str, kind: type | tuple) -> Any:
        if not isinstance(mapping, dict) or key not in mapping:
            raise fail(field, "is missing")
        value = mapping[key]
        if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
            names = kind.__name__ if isinstance(kind, type) else "/".join(k.__name__ for k in kind)
            raise fail(field, f"must be {names}, got {type(value).__name__} {value!r}")
        return value

    name = need(data, "product", "product", str)
    parts = need(data, "parts", "parts", dict)
    sizes = {}
    for part in ("box", "lid", "screw"):
        spec = need(parts, part, f"parts.{part}", dict)
        size = need(spec, "size", f"parts.{part}.size", list)
        if len(size) != 3 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0 for v in size):
            raise fail(f"parts.{part}.size", f"must be three positive lengths in metres, got {size!r}")
        sizes[part] = tuple(float(v) for v in size)
    screws = need(data, "screws", "screws", dict)
    lo = need(screws, "min", "screws.min", int)
    hi = need(screws, "max", "screws.max", int)
    default = need(screws, "default", "screws.default", int)
    if not 1 <= lo <= default <= hi:
        raise fail("screws", f"need 1 <= min <= default <= max, got min={lo} default={default} max={hi}")
    goal = need(data, "goal", "goal", dict)
    lid = need(goal, "lid_attached", "goal.lid_attached", bool)
    inserted = goal.get("screws_inserted", "all")
    if inserted != "all":
        raise fail("goal.screws_inserted", f"only 'all' is supported, got {inserted!r}")
    return ProductSpec(name, str(data.get("description", "")), sizes, default, lo, hi, lid, str(path))
