"""Instances: immutable, hashable elements of a concept base.

Search states hold instances by the thousand and compare them constantly, so an instance
precomputes its hash and stores its roles as a sorted tuple. Role values may be atoms
(str, int, float, bool, None), tuples of values, poses, or nested instances (a holder
whose array role holds other instances).
"""
from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

Value = Any


def freeze(value: Value) -> Value:
    """Turn lists and dicts into tuples so that a value can live in a hashable instance."""
    if type(value) is tuple:
        # already frozen (the common case: with_roles re-freezes unchanged roles): keep it,
        # instead of copying a holder's array of instances on every change of the holder;
        # a tuple of atoms (1000 filled slots of one part) is told at C speed
        if set(map(type, value)) <= _ATOMS:
            return value
        for v in value:
            if isinstance(v, (list, tuple, dict)):
                break
        else:
            return value
    if isinstance(value, list):
        return tuple(freeze(v) for v in value)
    if isinstance(value, tuple):
        return tuple(freeze(v) for v in value)
    if isinstance(value, dict):
        raise TypeError("mappings are not role values; use a nested Instance")
    return value


class Instance:
    """An element of the concept base `base`, with an identity and role values.

    `empty=True` marks the "no object" element of a base extended with the empty set
    (paper, section 3.4): it carries the holder's roles but is no real object.
    """

    __slots__ = ("_hash", "_index", "_roles", "base", "empty", "id")

    def __init__(self, base: str, id: str, roles: Mapping[str, Value] | None = None,
                 empty: bool = False) -> None:
        object.__setattr__(self, "base", base)
        object.__setattr__(self, "id", id)
        items = tuple(sorted((k, freeze(v)) for k, v in (roles or {}).items()))
        object.__setattr__(self, "_roles", items)
        object.__setattr__(self, "empty", bool(empty))
        object.__setattr__(self, "_hash", hash((base, id, items, bool(empty))))
        object.__setattr__(self, "_index", None)

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError("Instance is immutable; use with_roles()")

    def __reduce__(self):  # safe, explicit pickling for process pools (our own data only)
        return (Instance, (self.base, self.id, dict(self._roles), self.empty))

    @property
    def roles(self) -> Mapping[str, Value]:
        index = self._index
        if index is None:
            index = dict(self._roles)
            object.__setattr__(self, "_index", index)
        return index

    def role_items(self) -> tuple[tuple[str, Value], ...]:
        return self._roles

    def __getitem__(self, role: str) -> Value:
        return self.roles[role]

    def get(self, role: str, default: Value = None) -> Value:
        return self.roles.get(role, default)

    def has(self, role: str) -> bool:
        return role in self.roles

    def with_roles(self, **changes: Value) -> Instance:
        """A copy with some roles replaced (None values are kept as None). Only the changed
        values are frozen: the others are already (a holder's array is not walked again)."""
        roles = dict(self._roles)
        for k, v in changes.items():
            roles[k] = freeze(v)
        return Instance._frozen(self.base, self.id, tuple(sorted(roles.items())), self.empty)

    def without_roles(self, *names: str) -> Instance:
        return Instance._frozen(self.base, self.id, tuple((k, v) for k, v in self._roles if k not in names),
                                self.empty)

    @staticmethod
    def _frozen(base: str, id: str, items: tuple, empty: bool) -> Instance:
        """An instance from role items that are frozen and sorted already."""
        inst = object.__new__(Instance)
        object.__setattr__(inst, "base", base)
        object.__setattr__(inst, "id", id)
        object.__setattr__(inst, "_roles", items)
        object.__setattr__(inst, "empty", bool(empty))
        object.__setattr__(inst, "_hash", hash((base, id, items, bool(empty))))
        object.__setattr__(inst, "_index", None)
        return inst

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if not isinstance(other, Instance) or self._hash != other._hash:
            return False
        return (self.base, self.id, self._roles, self.empty) == (
            other.base, other.id, other._roles, other.empty)

    def __iter__(self) -> Iterator[tuple[str, Value]]:
        return iter(self._roles)

    def __repr__(self) -> str:
        mark = "∅ " if self.empty else ""
        inner = ", ".join(f"{k}={v!r}" for k, v in self._roles)
        return f"{mark}{self.base}:{self.id}({inner})"

    def to_json(self) -> dict:
        """A JSON-able form (nested instances become dicts)."""
        return {"base": self.base, "id": self.id, "empty": self.empty,
                "roles": {k: value_to_json(v) for k, v in self._roles}}

    @staticmethod
    def from_json(data: Mapping[str, Any]) -> Instance:
        return Instance(data["base"], data["id"],
                        {k: value_from_json(v) for k, v in data.get("roles", {}).items()},
                        bool(data.get("empty", False)))


@dataclass(frozen=True)
class Pose:
    """A rigid pose in a named frame: position (x, y, z) and unit quaternion (w, x, y, z)."""

    frame: str
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    def to_json(self) -> dict:
        return {"pose": {"frame": self.frame, "position": list(self.position),
                         "quaternion": list(self.quaternion)}}


def value_to_json(value: Value) -> Any:
    if isinstance(value, Instance):
        return {"instance": value.to_json()}
    if isinstance(value, Pose):
        return value.to_json()
    if isinstance(value, tuple):
        return [value_to_json(v) for v in value]
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def value_from_json(data: Any) -> Value:
    if isinstance(data, list):
        return tuple(value_from_json(v) for v in data)
    if isinstance(data, dict):
        if "instance" in data:
            return Instance.from_json(data["instance"])
        if "pose" in data:
            p = data["pose"]
            return Pose(p["frame"], tuple(p["position"]), tuple(p["quaternion"]))
        raise ValueError(f"unknown value form: {sorted(data)}")
    return data


_ATOMS = frozenset({int, float, str, bool, type(None), Instance})   # exact types that need no freezing
