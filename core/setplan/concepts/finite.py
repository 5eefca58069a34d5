"""Finite sets of atoms or instances, and the whole base (the top of a concept class)."""
from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from .base import Concept
from .instances import Instance, freeze


class FiniteSet(Concept):
    """An explicitly enumerated subset: {"red", "green"}, {part_1, part_2}, {0, 1, 2}."""

    def __init__(self, base: str, values: Iterable[Any]) -> None:
        self.base = base
        self.values = frozenset(freeze(v) for v in values)

    def contains(self, value: Any) -> bool:
        try:
            return value in self.values
        except TypeError:
            return False

    def is_empty_set(self) -> bool:
        return not self.values

    def finite_elements(self) -> frozenset | None:
        return self.values

    def _included_in(self, other: Concept) -> bool | None:
        return all(other.contains(v) for v in self.values)

    def _includes(self, other: Concept) -> bool | None:
        elements = finite_elements(other)
        if elements is NotImplemented:
            return None
        if elements is None:
            return False       # other is infinite and non-empty; self is finite
        return elements <= self.values

    def sample(self, rng: np.random.Generator) -> Any:
        ordered = sorted(self.values, key=repr)
        return ordered[int(rng.integers(len(ordered)))]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, FiniteSet) and (self.base, self.values) == (other.base, other.values)

    def __hash__(self) -> int:
        return hash(("FiniteSet", self.base, self.values))

    def __repr__(self) -> str:
        shown = ", ".join(sorted(repr(v) for v in self.values))
        return f"{self.base}{{{shown}}}"


class Everything(Concept):
    """The whole concept base (its non-empty instances; with `with_empty` also the ∅ elements)."""

    def __init__(self, base: str, with_empty: bool = False) -> None:
        self.base = base
        self.with_empty = with_empty

    def contains(self, value: Any) -> bool:
        if isinstance(value, Instance):
            return value.base == self.base and (self.with_empty or not value.empty)
        return True

    def finite_elements(self) -> frozenset | None:
        return None

    def _includes(self, other: Concept) -> bool | None:
        if isinstance(other, Everything):
            return self.with_empty or not other.with_empty
        if getattr(other, "empty", False) and not self.with_empty:
            return False
        return True

    def _included_in(self, other: Concept) -> bool | None:
        from .composite import Composite
        if isinstance(other, Everything):
            return other.with_empty or not self.with_empty
        if isinstance(other, Composite):
            return (not other.roles and other.ids is None and not other.empty
                    and not self.with_empty)
        from .union import Union
        if isinstance(other, Union):
            # a witness the whole base holds but the union may miss disproves inclusion exactly
            for witness in self.witnesses():
                if not other.contains(witness):
                    return False
            return None
        return False

    def witnesses(self) -> list:
        """Members of the whole base that narrower concepts usually leave out."""
        out = ["\u2063fresh-symbol", Instance(self.base, "\u2063fresh-id")]
        if self.with_empty:
            out.append(Instance(self.base, "\u2063fresh-id", empty=True))
        return out

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Everything) and (self.base, self.with_empty) == (other.base, other.with_empty)

    def __hash__(self) -> int:
        return hash(("Everything", self.base, self.with_empty))

    def __repr__(self) -> str:
        return f"{self.base}*" if self.with_empty else f"{self.base}"


def finite_elements(concept: Concept) -> frozenset | None:
    """The elements of a finite concept, None for an infinite one, NotImplemented if unknown."""
    method = getattr(concept, "finite_elements", None)
    if method is None:
        return NotImplemented
    return method()
