"""Validation against the subset of JSON Schema (draft-07) that setplan's file schemas use.

Why not the `jsonschema` package: it is general and slow on big documents (about 6 s for a
60-part plan file with trajectories, where this takes a fraction of a second), and readers
must answer fast. Why a schema at all: it is published (docs/schema/), so third parties can
check files with any validator; the tests check that `jsonschema` and this agree.

A schema using a keyword outside the subset is refused when it is loaded, so the subset
cannot silently ignore a rule. `first_error` returns the first problem in document order as
(field path, message), e.g. ("tree[0].children[2].level", "must be a string, got 3").
"""
from __future__ import annotations

import math
import reprlib
from collections.abc import Mapping
from typing import Any

SUPPORTED = {"$schema", "$id", "title", "description", "definitions", "$ref", "type", "const",
             "required", "properties", "additionalProperties", "items", "minimum", "minLength",
             "minItems", "maxItems"}
_NAMES = {dict: "an object", list: "an array", str: "a string", bool: "a boolean", type(None): "null",
          int: "a number", float: "a number"}
_short = reprlib.Repr()
_short.maxstring, _short.maxother, _short.maxlist, _short.maxdict, _short.maxlevel = 40, 40, 3, 3, 2


def _is(value: Any, kind: str) -> bool:
    if kind == "object":
        return isinstance(value, dict)
    if kind == "array":
        return isinstance(value, list)
    if kind == "string":
        return isinstance(value, str)
    if kind == "boolean":
        return isinstance(value, bool)
    if kind == "null":
        return value is None
    if isinstance(value, bool):
        return False
    if kind == "number":
        return isinstance(value, (int, float))
    if kind == "integer":
        return isinstance(value, int) or (isinstance(value, float) and value.is_integer())
    raise ValueError(f"unknown JSON Schema type {kind!r}")


def _shown(value: Any) -> str:
    kind = _NAMES.get(type(value), type(value).__name__)
    if isinstance(value, (dict, list)):
        return f"{kind} of {len(value)}"
    return f"{_short.repr(value)}" if value is not None else "null"


class Schema:
    """A loaded schema: checked for unsupported keywords, its `$ref`s resolved on use."""

    def __init__(self, schema: Mapping) -> None:
        self.root = schema
        self.definitions = dict(schema.get("definitions") or {})
        for where, sub in [("<root>", schema), *self.definitions.items()]:
            self._check(sub, where)

    def _check(self, sub: Any, where: str) -> None:
        if isinstance(sub, bool):
            return
        unknown = set(sub) - SUPPORTED
        if unknown:
            raise ValueError(f"schema {where}: keywords {sorted(unknown)} are outside the subset "
                             f"setplan.json_schema implements")
        ref = sub.get("$ref")
        if ref is not None and ref.removeprefix("#/definitions/") not in self.definitions:
            raise ValueError(f"schema {where}: $ref {ref!r} is not one of its definitions")
        for key in ("items", "additionalProperties"):
            if isinstance(sub.get(key), Mapping):
                self._check(sub[key], f"{where}.{key}")
        for name, prop in (sub.get("properties") or {}).items():
            self._check(prop, f"{where}.properties.{name}")

    def first_error(self, value: Any) -> tuple[str, str] | None:
        """(field path, what is wrong) of the first problem, or None when `value` is valid."""
        return self._first(value, self.root, "")

    def _first(self, value: Any, sub: Any, at: str) -> tuple[str, str] | None:
        if sub is True or sub == {}:
            return None
        if sub is False:
            return at, "is not allowed here"
        ref = sub.get("$ref")
        if ref is not None:                          # draft-07: a $ref's siblings are ignored
            return self._first(value, self.definitions[ref.removeprefix("#/definitions/")], at)
        kinds = sub.get("type")
        if kinds is not None:
            kinds = [kinds] if isinstance(kinds, str) else kinds
            if not any(_is(value, k) for k in kinds):
                return at, f"must be {' or '.join(_article(k) for k in kinds)}, got {_shown(value)}"
        if "const" in sub and not _equal(value, sub["const"]):
            return at, f"must be {sub['const']!r}, got {_shown(value)}"
        if isinstance(value, dict):
            return self._object(value, sub, at)
        if isinstance(value, list):
            return self._array(value, sub, at)
        if isinstance(value, str) and len(value) < sub.get("minLength", 0):
            return at, "must not be empty" if sub["minLength"] == 1 else f"must have {sub['minLength']}+ characters"
        if "minimum" in sub and _is(value, "number") and value < sub["minimum"]:
            return at, f"must be >= {sub['minimum']}, got {_shown(value)}"
        return None

    def _object(self, value: dict, sub: Mapping, at: str) -> tuple[str, str] | None:
        missing = [k for k in sub.get("required", ()) if k not in value]
        if missing:
            return at, f"missing {', '.join(missing)}"
        props, extra = sub.get("properties") or {}, sub.get("additionalProperties", True)
        for key, item in value.items():
            rule = props.get(key, extra)
            if rule is not True:
                found = self._first(item, rule, _join(at, key))
                if found:
                    return found
        return None

    def _array(self, value: list, sub: Mapping, at: str) -> tuple[str, str] | None:
        if len(value) < sub.get("minItems", 0):
            return at, f"must have at least {sub['minItems']} items, got {len(value)}"
        if len(value) > sub.get("maxItems", math.inf):
            return at, f"must have at most {sub['maxItems']} items, got {len(value)}"
        items = sub.get("items")
        if items is None:
            return None
        if items == {"type": "number"}:              # joint values: thousands of rows, checked fast
            if all(type(v) in (int, float) for v in value):
                return None
        for k, item in enumerate(value):
            found = self._first(item, items, f"{at}[{k}]")
            if found:
                return found
        return None


def _equal(a: Any, b: Any) -> bool:
    """JSON equality: true is not 1, 1.0 is 1."""
    return (a == b) and (isinstance(a, bool) == isinstance(b, bool))


def _article(kind: str) -> str:
    return {"object": "an object", "array": "an array", "integer": "an integer", "null": "null"}.get(kind, f"a {kind}")


def _join(at: str, key: str) -> str:
    plain = key.isidentifier()
    return (f"{at}.{key}" if at else key) if plain else f"{at}[{key!r}]"
