"""Composite concepts: products over roles, C ≅ ∏_{r∈R_C} C_r (paper, section 3.1).

A composite constrains the roles it names; an instance may carry more roles. So a
composite with more roles, or with narrower role concepts, is more detailed. `ids`
optionally restricts identities; `empty=True` gives the "no object" part {∅} × ∏ C_r of a
base extended with the empty set (section 3.4).
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

from .base import Concept, more_detailed
from .instances import Instance

if TYPE_CHECKING:
    import numpy as np


class Composite(Concept):
    def __init__(self, base: str, roles: Mapping[str, Concept] | None = None,
                 ids: Iterable[str] | None = None, empty: bool = False, name: str = "") -> None:
        self.base = base
        self.roles: dict[str, Concept] = dict(roles or {})
        self.ids = None if ids is None else frozenset(ids)
        self.empty = bool(empty)
        self.name = name

    def contains(self, value: Any) -> bool:
        if not isinstance(value, Instance) or value.base != self.base or value.empty != self.empty:
            return False
        if self.ids is not None and value.id not in self.ids:
            return False
        values = value.roles
        for role, concept in self.roles.items():
            if role not in values or not concept.contains(values[role]):
                return False
        return True

    def is_empty_set(self) -> bool:
        return self.ids == frozenset() or any(c.is_empty_set() for c in self.roles.values())

    def finite_elements(self) -> frozenset | None:
        return None       # open over unnamed roles, hence infinite unless empty

    def _included_in(self, other: Concept) -> bool | None:
        if not isinstance(other, Composite):
            return None
        if type(other).contains is not Composite.contains:
            return None           # a narrower kind of composite decides from its own side
        if self.empty != other.empty:
            return False
        if other.ids is not None and (self.ids is None or not self.ids <= other.ids):
            return False
        for role, concept in other.roles.items():
            mine = self.roles.get(role)
            if mine is None or not more_detailed(mine, concept):
                return False
        return True

    def narrowed(self, ids: Iterable[str] | None = None, **roles: Concept) -> Composite:
        """A more detailed composite: fewer identities and/or more or narrower roles."""
        merged = dict(self.roles)
        merged.update(roles)
        return Composite(self.base, merged, self.ids if ids is None else ids, self.empty, self.name)

    def sample(self, rng: np.random.Generator) -> Instance:
        if self.ids:
            ordered = sorted(self.ids)
            ident = ordered[int(rng.integers(len(ordered)))]
        else:
            ident = f"x{int(rng.integers(1_000_000))}"
        return Instance(self.base, ident, {r: c.sample(rng) for r, c in self.roles.items()}, self.empty)

    def describe(self) -> str:
        return repr(self)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Composite) and (self.base, self.roles, self.ids, self.empty) == (
            other.base, other.roles, other.ids, other.empty)

    def __hash__(self) -> int:
        return hash(("Composite", self.base, tuple(sorted(self.roles)), self.ids, self.empty))

    def __repr__(self) -> str:
        label = self.name or self.base
        mark = "∅×" if self.empty else ""
        ids = f" ids={sorted(self.ids)}" if self.ids is not None else ""
        inner = ", ".join(f"{r}: {c!r}" for r, c in sorted(self.roles.items()))
        return f"{mark}{label}({inner}){ids}"


class EmptyElement(Composite):
    """The "no object" element set {∅} of a base extended with the empty set."""

    def __init__(self, base: str, roles: Mapping[str, Concept] | None = None, name: str = "") -> None:
        super().__init__(base, roles, None, True, name)
