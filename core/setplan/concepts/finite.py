"""Finite sets of atoms or instances, and the whole base (the top of a concept class)."""
from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from .base import ARRAY_PREFIX, VALUE_BASES, Concept, admits, is_value_base
from .instances import Instance, freeze

if TYPE_CHECKING:
    import numpy as np


class FiniteSet(Concept):
    """An explicitly enumerated subset: {"red", "green"}, {part_1, part_2}, {0, 1, 2}.

    Over a value base, membership also asks the base: `True` is not the integer 1."""

    def __init__(self, base: str, values: Iterable[Any]) -> None:
        self.base = base
        self.values = frozenset(freeze(v) for v in values)
        self._typed = is_value_base(base)
        # the types of the admitted values: a value found among them with one of these
        # types is admitted too (True == 1, but bool is not among an integer set's types)
        self._types = frozenset(type(v) for v in self.values if not self._typed or admits(base, v))

    def contains(self, value: Any) -> bool:
        try:
            if value not in self.values:
                return False
        except TypeError:
            return False
        if not self._typed or (type(value) in self._types and type(value) not in _CONTAINERS):
            return True
        return admits(self.base, value)

    def is_empty_set(self) -> bool:
        return not any(self.contains(v) for v in self.values)

    def finite_elements(self) -> frozenset | None:
        return frozenset(v for v in self.values if self.contains(v))

    def _included_in(self, other: Concept) -> bool | None:
        return all(other.contains(v) for v in self.values if self.contains(v))

    def _includes(self, other: Concept) -> bool | None:
        count = element_count(other)
        if count is NotImplemented:
            return None
        if count is None:
            return False       # other is infinite and non-empty; self is finite
        if count > len(self.values):
            return False       # more distinct elements than self has: exact, without listing
        elements = finite_elements(other)
        if elements is NotImplemented and hasattr(other, "enumerate_elements"):
            elements = other.enumerate_elements()     # no more than self has: safe to list
        if elements is NotImplemented or elements is None:
            return None
        return all(self.contains(e) for e in elements)

    def sample(self, rng: np.random.Generator) -> Any:
        ordered = sorted(self.finite_elements(), key=repr)
        return ordered[int(rng.integers(len(ordered)))]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, FiniteSet) and (self.base, self.values) == (other.base, other.values)

    def __hash__(self) -> int:
        return hash(("FiniteSet", self.base, self.values))

    def __repr__(self) -> str:
        shown = sorted(repr(v) for v in self.values)
        if len(shown) > 12:                 # error messages stay readable
            shown = shown[:12] + [f"... ({len(self.values)} values)"]
        return f"{self.base}{{{', '.join(shown)}}}"


_CONTAINERS = (tuple, list)      # their elements' types matter: checked in full


_FRESH = "\u2063fresh"


class Everything(Concept):
    """The whole concept base (its non-empty instances; with `with_empty` also the ∅ elements).

    A value base's whole set holds the values of its type (and None, "no value yet"); any
    other base's whole set holds the instances of that base."""

    def __init__(self, base: str, with_empty: bool = False) -> None:
        self.base = base
        self.with_empty = with_empty

    def contains(self, value: Any) -> bool:
        if isinstance(value, Instance):
            return value.base == self.base and (self.with_empty or not value.empty)
        return admits(self.base, value)

    def finite_elements(self) -> frozenset | None:
        if self.base == "Bool":
            return frozenset({False, True, None})
        return None

    def _includes(self, other: Concept) -> bool | None:
        if isinstance(other, Everything):
            return self.with_empty or not other.with_empty
        if getattr(other, "empty", False) and not self.with_empty:
            return False
        if is_value_base(self.base):
            elements = finite_elements(other)
            if elements is not NotImplemented and elements is not None:
                return all(self.contains(e) for e in elements)
        return True

    def _included_in(self, other: Concept) -> bool | None:
        from .composite import Composite
        if isinstance(other, Everything):
            return other.with_empty or not self.with_empty
        elements = self.finite_elements()
        if elements is not None:
            return all(other.contains(e) for e in elements)
        # a witness the whole base holds but `other` misses disproves inclusion exactly
        for witness in self.witnesses():
            if not other.contains(witness):
                return False
        if isinstance(other, Composite):
            return not other.roles and other.ids is None and not other.empty
        return None

    def witnesses(self) -> list:
        """Members of the whole base that narrower concepts usually leave out."""
        if self.base.startswith(ARRAY_PREFIX):
            out: list = [None, ()]
        elif self.base in VALUE_BASES:
            out = [None, {"Bool": True, "Integer": 10**18, "Real": 1e300, "Symbol": _FRESH,
                          "Vector": (1e300,)}.get(self.base, None)]
            if self.base == "Pose":
                from .instances import Pose
                out.append(Pose(_FRESH, (0.0, 0.0, 0.0)))
        else:
            out = [Instance(self.base, _FRESH + "-id")]
            if self.with_empty:
                out.append(Instance(self.base, _FRESH + "-id", empty=True))
        return [w for w in out if self.contains(w)]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Everything) and (self.base, self.with_empty) == (other.base, other.with_empty)

    def __hash__(self) -> int:
        return hash(("Everything", self.base, self.with_empty))

    def __repr__(self) -> str:
        return f"{self.base}*" if self.with_empty else f"{self.base}"


def finite_elements(concept: Concept) -> frozenset | None:
    """The elements of a finite concept, None for an infinite one, NotImplemented if unknown
    (or finite but too many to list: see `element_count`)."""
    method = getattr(concept, "finite_elements", None)
    if method is None:
        return NotImplemented
    return method()


def element_count(concept: Concept) -> int | None:
    """How many elements a concept has: None for infinitely many, NotImplemented if unknown.
    Kinds whose elements are too many to list (long arrays) count them instead."""
    method = getattr(concept, "element_count", None)
    if method is not None:
        return method()
    elements = finite_elements(concept)
    if elements is NotImplemented or elements is None:
        return elements
    return len(elements)
