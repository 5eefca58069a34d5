"""Reading the designer's declarative product file: YAML in, a validated ProductSpec out.

A product file comes from a user, so it is untrusted input. It is read within a size limit,
decoded strictly as UTF-8, parsed with a safe loader that refuses anchors and aliases (a
product file needs none, and they are how a few lines expand to gigabytes), refuses duplicate
keys and deep nesting, and is then checked against a strict schema (pydantic): unknown or
misspelt keys are refused with a suggestion, numbers must be finite and within range. Every
problem is one exception type, ProductFileError, naming the file, the line and the field.
"""
from __future__ import annotations

import difflib
import functools
import hashlib
import re
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Annotated, Any, Literal

import yaml

from setplan.files import ReadError, read_checked
from setplan.shapes import BoxShape, CylinderShape, MeshShape, ShapeError, Solid

DEFAULT_FILE = Path(__file__).with_name("box-assembly.yaml")
MAX_FILE_BYTES = 64 * 1024          # the shipped file is 400 bytes
MAX_DEPTH = 8                       # nesting the schema needs: 4
MAX_SCREWS = 100_000                # a bound on what a file may ask for (the L0-L1 model is O(n);
                                    # the geometric level's hole layout has its own, smaller limit)
MAX_SIDE_M = 0.5                    # no part of this product is larger than half a metre
MIN_SIDE_M = 0.001                  # nor smaller than a millimetre


class ProductFileError(ValueError):
    """A product file that cannot be used, with where and what: `path:line: field 'f': ...`."""

    def __init__(self, path: str, line: int | None, field: str, message: str) -> None:
        self.path, self.line, self.field, self.problem = path, line, field, message
        where = f"{path}:{line}" if line else path
        super().__init__(f"{where}: field {field!r}: {message}")

    def __reduce__(self):           # crosses process pools (bench workers) intact
        return type(self), (self.path, self.line, self.field, self.problem)


# ---------------------------------------------------------------------------- the schema
# sha256 of the embedded file's bytes, which the schema accepts (the designer's tests check
# both): a file with exactly these bytes is read without building the schema, so discovery
# does not import pydantic (a large share of start-up); any other file - the embedded one
# edited included - is validated in full
SHIPPED_SHA256 = "04d6b10c1b7969b53b2bec96568c357b9c55e68caafc093c2b034b22eed5853f"
PART_NAMES = ("box", "lid", "screw")     # PartsSchema's fields, in order


@functools.cache
def schema() -> SimpleNamespace:
    """The strict schema (pydantic models), built on first use: ProductFileSchema and its
    parts, with pydantic's ValidationError and BaseModel."""
    from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

    Length = Annotated[float, Field(ge=MIN_SIDE_M, le=MAX_SIDE_M, allow_inf_nan=False)]
    Count = Annotated[int, Field(ge=1, le=MAX_SCREWS)]

    class _Strict(BaseModel):
        model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    Finite = Annotated[float, Field(allow_inf_nan=False)]

    class PartSchema(_Strict):
        shape: Literal["box", "cylinder", "mesh"] = "box"
        size: list[Length] | None = Field(default=None, min_length=3, max_length=3,
                                          description="x, y, z side lengths [m] (a cylinder: diameter, "
                                                      "diameter, length along z)")
        mesh: str | None = Field(default=None, min_length=1, max_length=500,
                                 description="a mesh part's OBJ or STL file, relative to the product file")
        scale: Annotated[float, Field(gt=0, le=1000, allow_inf_nan=False)] = 1.0
        mass: Annotated[float, Field(gt=0, le=100, allow_inf_nan=False)] | None = None
        grasps: list[Annotated[list[Annotated[list[Finite], Field(min_length=4, max_length=4)]],
                               Field(min_length=4, max_length=4)]] = Field(default_factory=list, max_length=64)

        @model_validator(mode="after")
        def _one_shape(self) -> PartSchema:
            if self.shape == "mesh":
                if self.mesh is None:
                    raise ValueError("a mesh part names its file: mesh: FILE.obj")
                if self.size is not None:
                    raise ValueError("a mesh part's size is its file's: leave size out")
            else:
                if self.size is None:
                    raise ValueError(f"a {self.shape} part needs size: [x, y, z]")
                if self.mesh is not None:
                    raise ValueError(f"mesh: is for shape: mesh, not a {self.shape}")
                if self.shape == "cylinder" and abs(self.size[0] - self.size[1]) > 1e-9:
                    raise ValueError(f"a cylinder's size is [diameter, diameter, length], got x {self.size[0]} "
                                     f"and y {self.size[1]}")
            return self

    class PartsSchema(_Strict):
        box: PartSchema
        lid: PartSchema
        screw: PartSchema

    class ScrewsSchema(_Strict):
        default: Count
        min: Count
        max: Count

        @model_validator(mode="after")
        def _ordered(self) -> ScrewsSchema:
            if not self.min <= self.default <= self.max:
                raise ValueError(f"need min <= default <= max, got min={self.min} default={self.default} "
                                 f"max={self.max}")
            return self

    class GoalSchema(_Strict):
        lid_attached: bool
        screws_inserted: Literal["all"] = "all"

        @field_validator("lid_attached")
        @classmethod
        def _buildable(cls, value: bool) -> bool:
            # every goal field must change the goal or be refused: the screws go through the
            # lid's holes, so a box with screws but no lid is not a product this designer builds
            if not value:
                raise ValueError("false cannot be built: the screws fasten the lid, so every goal of "
                                 "this product has the lid attached")
            return value

    class ProductFileSchema(_Strict):
        product: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
        description: str = Field(default="", max_length=1000)
        parts: PartsSchema
        screws: ScrewsSchema
        goal: GoalSchema

    return SimpleNamespace(ProductFileSchema=ProductFileSchema, PartsSchema=PartsSchema,
                           ValidationError=ValidationError, BaseModel=BaseModel)


@dataclass(frozen=True)
class ProductSpec:
    name: str
    description: str
    part_sizes: dict[str, tuple[float, float, float]]       # each part's extent (its body's)
    default_screws: int
    min_screws: int
    max_screws: int
    lid_attached: bool
    source: str
    bodies: dict[str, Solid] = field(default_factory=dict)    # shape, mass, grasp frames by part


# ---------------------------------------------------------------------------- safe YAML
class _Refused(yaml.MarkedYAMLError):
    """What the loader refuses before anything is built (aliases, duplicates, depth)."""

    def __init__(self, problem: str, problem_mark, field: str = "<syntax>") -> None:
        super().__init__(problem=problem, problem_mark=problem_mark)
        self.field = field


class _ProductLoader(yaml.SafeLoader):
    """SafeLoader that refuses anchors and aliases at the event level, before the composer
    resolves any alias, and bounds the nesting depth (the composer recurses)."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
            raise _Refused(problem="anchors and aliases (&name, *name) are not allowed in a product "
                                   "file", problem_mark=event.start_mark)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Refused(problem=f"nested deeper than {MAX_DEPTH} levels", problem_mark=event.start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


# YAML 1.1 reads `1e-3` (no dot, no exponent sign) as a string; a product file means a number
_ProductLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


_TAGS = {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "seq", "map")}


def _lines(node: yaml.Node, prefix: str, out: dict[str, int]) -> None:
    """field path -> 1-based line; refuses duplicate and non-name keys and any type beyond
    text, numbers, booleans, null, lists and mappings (dates, binary, sets, python/...). The
    loader refused aliases, so this walk visits each node once (a tree, no shared subtrees)."""
    if node.tag not in _TAGS:
        kind = node.tag.rsplit(":", 1)[-1]
        raise _Refused(problem=f"a {kind} value is not allowed in a product file (quote it to make it "
                               "text)", problem_mark=node.start_mark, field=prefix or "<root>")
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            if not isinstance(key, yaml.ScalarNode) or key.tag != "tag:yaml.org,2002:str":
                raise _Refused(problem=f"keys must be plain names, got a {key.tag.rsplit(':', 1)[-1]} key",
                               problem_mark=key.start_mark, field=prefix or "<root>")
            path = f"{prefix}.{key.value}" if prefix else str(key.value)
            if path in out:
                raise _Refused(problem=f"duplicate key {key.value!r} (first on line {out[path]})",
                               problem_mark=key.start_mark, field=path)
            out[path] = key.start_mark.line + 1
            _lines(value, path, out)
    elif isinstance(node, yaml.SequenceNode):
        for k, item in enumerate(node.value):
            out[f"{prefix}[{k}]"] = item.start_mark.line + 1
            _lines(item, f"{prefix}[{k}]", out)


def _parse(path: Path, text: str) -> tuple[Any, dict[str, int]]:
    loader = None
    try:
        loader = _ProductLoader(text)          # the reader refuses control characters here
        node = loader.get_single_node()
        lines: dict[str, int] = {}
        if node is not None:
            _lines(node, "", lines)
        data = None if node is None else loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = " ".join(p for p in (exc.context, exc.problem) if p) or str(exc)
        field = getattr(exc, "field", "<syntax>")
        raise ProductFileError(str(path), mark.line + 1 if mark else None, field, problem) from None
    except yaml.reader.ReaderError as exc:
        line = text[:exc.position].count("\n") + 1
        raise ProductFileError(str(path), line, "<syntax>", f"character {exc.character!r} is not "
                               "allowed in YAML (control characters are not)") from None
    except yaml.YAMLError as exc:
        raise ProductFileError(str(path), None, "<syntax>", str(exc)) from None
    except Exception as exc:    # noqa: BLE001 - a constructor's error on a value (an integer of 10^5 digits)
        raise ProductFileError(str(path), None, "<syntax>", f"unreadable value: {type(exc).__name__}: {exc}") from None
    finally:
        if loader is not None:
            loader.dispose()
    return data, lines


# ---------------------------------------------------------------------------- errors
def _allowed_keys(model: Any, loc: tuple) -> list[str]:
    """The field names the schema allows at `loc` (for did-you-mean suggestions)."""
    base_model = schema().BaseModel
    for part in loc:
        field = model.model_fields.get(part) if isinstance(part, str) else None
        annotation = getattr(field, "annotation", None)
        if not (isinstance(annotation, type) and issubclass(annotation, base_model)):
            return []
        model = annotation
    return list(model.model_fields)


def _field_name(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "<root>"


def _describe(error: dict) -> str:
    loc, kind, value = tuple(error["loc"]), error["type"], error.get("input")
    if kind == "extra_forbidden":
        allowed = _allowed_keys(schema().ProductFileSchema, loc[:-1])
        close = difflib.get_close_matches(str(loc[-1]), allowed, n=1, cutoff=0.6)
        hint = f"did you mean {close[0]!r}?" if close else f"allowed here: {', '.join(allowed)}"
        return f"unknown field {loc[-1]!r} ({hint})"
    if kind == "missing":
        return "is missing"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return f"must be a mapping of fields, got {type(value).__name__}"
    shown = repr(value)
    shown = shown if len(shown) <= 60 else shown[:57] + "..."
    message = error["msg"].removeprefix("Value error, ").replace("Input should be", "should be")
    return f"{message}, got {type(value).__name__} {shown}" if kind != "value_error" else message


def _explained(errors: list[dict]) -> list[dict]:
    """Without the 'missing' errors that a misspelt key beside them explains (lid_atached
    given, lid_attached missing: one mistake, one message)."""
    meant = set()
    for e in errors:
        if e["type"] == "extra_forbidden":
            loc = tuple(e["loc"])
            meant |= {loc[:-1] + (m,) for m in difflib.get_close_matches(
                str(loc[-1]), _allowed_keys(schema().ProductFileSchema, loc[:-1]), n=1, cutoff=0.6)}
    return [e for e in errors if not (e["type"] == "missing" and tuple(e["loc"]) in meant)] or errors


def _first(errors: list[dict]) -> dict:
    """The most telling error first: a misspelt key explains the 'missing' one beside it."""
    rank = {"extra_forbidden": 0, "missing": 2}
    return min(errors, key=lambda e: rank.get(e["type"], 1))


def _line_of(lines: dict[str, int], field: str) -> int | None:
    while field:
        if field in lines:
            return lines[field]
        field = field[:max(field.rfind("."), field.rfind("["), 0)]
    return min(lines.values(), default=None)


# ---------------------------------------------------------------------------- loading
def load_product_file(path: str | Path = DEFAULT_FILE, expected_name: str | None = None) -> ProductSpec:
    """Read and validate a product file; raise ProductFileError (a ValueError) on any problem.

    `expected_name` is the product the file is given for: a file that describes another
    product is refused rather than silently built under the wrong name."""
    path = Path(path)
    try:                                  # a regular file within the limit (a FIFO would block)
        raw = read_checked(path, "product file", MAX_FILE_BYTES)
    except ReadError as exc:
        raise ProductFileError(str(path), None, "<file>", exc.problem) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ProductFileError(str(path), line, "<encoding>",
                               f"is not valid UTF-8 (byte {exc.start}: {raw[exc.start:exc.start + 1]!r})") from None
    data, lines = _parse(path, text)
    if data is None:
        raise ProductFileError(str(path), None, "<root>", "the file is empty; a product file is a mapping "
                               "with product, parts, screws and goal")
    if hashlib.sha256(raw).hexdigest() == SHIPPED_SHA256:
        spec = _shipped(data, path)
    else:
        spec = _validated(data, lines, path)
    if expected_name is not None and spec.name != expected_name:
        raise ProductFileError(str(path), lines.get("product"), "product",
                               f"the file describes product {spec.name!r}, but it was given for "
                               f"{expected_name!r}")
    return spec


def _validated(data: Any, lines: dict[str, int], path: Path) -> ProductSpec:
    """The spec of a parsed file that the strict schema accepts; ProductFileError otherwise."""
    s = schema()
    try:
        parsed = s.ProductFileSchema.model_validate(data)
    except s.ValidationError as exc:
        errors = _explained(exc.errors(include_url=False))
        first = _first(errors)
        field = _field_name(tuple(first["loc"]))
        more = f" (and {len(errors) - 1} more problem{'s' * (len(errors) > 2)})" if len(errors) > 1 else ""
        raise ProductFileError(str(path), _line_of(lines, field), field, _describe(first) + more) from None
    bodies = {name: _body(getattr(parsed.parts, name).model_dump(), name, path, lines)
              for name in s.PartsSchema.model_fields}
    return ProductSpec(parsed.product, parsed.description, {n: b.extent for n, b in bodies.items()},
                       parsed.screws.default, parsed.screws.min, parsed.screws.max, parsed.goal.lid_attached,
                       str(path), bodies)


def _body(part: dict, name: str, path: Path, lines: dict[str, int] | None = None) -> Solid:
    """A part's Solid from its validated fields: a mesh file is read (relative to the product
    file) and its extent checked like a size; ProductFileError naming the field otherwise."""
    kind = part.get("shape", "box")
    size = tuple(part["size"]) if part.get("size") is not None else None
    if kind == "box":
        shape = BoxShape(size)
    elif kind == "cylinder":
        shape = CylinderShape(size[0] / 2, size[2])
    else:
        field_name = f"parts.{name}.mesh"
        line = (lines or {}).get(field_name)
        shape = MeshShape(str((path.parent / part["mesh"]).resolve()), float(part.get("scale", 1.0)))
        try:
            extent = shape.extent
        except ShapeError as exc:
            raise ProductFileError(str(path), line, field_name, str(exc)) from None
        if not all(MIN_SIDE_M <= v <= MAX_SIDE_M for v in extent):
            raise ProductFileError(str(path), line, field_name, f"the mesh measures {[round(v, 4) for v in extent]} m; "
                                   f"every side must be {MIN_SIDE_M}..{MAX_SIDE_M} m (scale: converts its units)")
    grasps = tuple(tuple(tuple(float(v) for v in row) for row in g) for g in part.get("grasps") or ())
    return Solid(shape, part.get("mass"), grasps)


def _shipped(data: dict, path: Path) -> ProductSpec:
    """The spec of the embedded file's exact bytes, which the schema accepts (SHIPPED_SHA256):
    what `_validated` builds from it, read without the schema."""
    parts, screws = data["parts"], data["screws"]
    bodies = {name: _body(parts[name], name, path) for name in PART_NAMES}
    return ProductSpec(data["product"], data.get("description", ""), {n: b.extent for n, b in bodies.items()},
                       screws["default"], screws["min"], screws["max"], data["goal"]["lid_attached"], str(path),
                       bodies)
