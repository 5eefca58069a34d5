"""Arrays of a concept with a length range: what a holder holds (empty or several)."""
from __future__ import annotations

from collections.abc import Iterable
from itertools import product
from typing import TYPE_CHECKING, Any

from .base import Concept, more_detailed
from .finite import element_count, finite_elements

if TYPE_CHECKING:
    import numpy as np

_LISTED = 10_000        # tuples listed up to this many; more are counted


def array_base(element_base: str) -> str:
    return f"Array[{element_base}]"


class ArrayOf(Concept):
    """Tuples of `min_len..max_len` elements, each in `element` (max_len None: unbounded).

    `inherits` names roles of the holder (the instance whose role this array is) that an
    element takes while it is held here, e.g. ("at",): a held element is where its holder
    is. It is a modelling declaration for optimizers (the harmonizer reads it); it does not
    change the set, so equality, hashing and inclusion ignore it.
    """

    def __init__(self, element: Concept, min_len: int = 0, max_len: int | None = None,
                 inherits: Iterable[str] = ()) -> None:
        self.element = element
        self.base = array_base(element.base)
        self.min_len = int(min_len)
        self.max_len = None if max_len is None else int(max_len)
        if isinstance(inherits, str):
            raise TypeError("ArrayOf(inherits=...) takes a tuple of role names, not a string")
        self.inherits = tuple(inherits)

    @property
    def effective_max(self) -> int | None:
        return 0 if self.element.is_empty_set() else self.max_len

    def may_be_empty(self) -> bool:
        return self.min_len == 0

    def contains(self, value: Any) -> bool:
        if not isinstance(value, tuple):
            return False
        if len(value) < self.min_len or (self.max_len is not None and len(value) > self.max_len):
            return False
        return all(self.element.contains(v) for v in value)

    def is_empty_set(self) -> bool:
        top = self.effective_max
        return top is not None and self.min_len > top

    def element_count(self) -> int | None:
        """Σ_{n=min}^{max} |element|^n tuples (None: infinitely many; counted, not listed)."""
        top = self.effective_max
        if top == 0:
            return 1 if self.min_len == 0 else 0
        k = element_count(self.element)
        if k is NotImplemented:
            return NotImplemented
        if k == 0:
            return 1 if self.min_len == 0 else 0
        if self.is_empty_set():
            return 0
        if k is None or top is None:
            return None
        return sum(k ** n for n in range(self.min_len, top + 1))

    def finite_elements(self) -> frozenset | None:
        count = self.element_count()
        if count is None or count is NotImplemented:
            return count
        if count > _LISTED:
            return NotImplemented      # finite, but too many to list: see element_count
        return self.enumerate_elements()

    def enumerate_elements(self) -> frozenset:
        """Every tuple of a finite array, however many (callers bound the count first)."""
        if not self.element_count():
            return frozenset()
        top = self.effective_max
        elems = finite_elements(self.element) if top else frozenset()
        top = top if elems else 0
        return frozenset(t for n in range(self.min_len, top + 1)
                         for t in product(sorted(elems, key=repr), repeat=n))

    def _included_in(self, other: Concept) -> bool | None:
        if not isinstance(other, ArrayOf):
            return None
        top, other_top = self.effective_max, other.max_len
        if self.min_len < other.min_len:
            return False
        if other_top is not None and (top is None or top > other_top):
            return False
        if top == 0:
            return True
        return more_detailed(self.element, other.element)

    def sample(self, rng: np.random.Generator) -> tuple:
        top = self.effective_max if self.effective_max is not None else self.min_len + 3
        n = int(rng.integers(self.min_len, top + 1))
        return tuple(self.element.sample(rng) for _ in range(n))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ArrayOf) and (self.element, self.min_len, self.max_len) == (
            other.element, other.min_len, other.max_len)

    def __hash__(self) -> int:
        return hash(("ArrayOf", self.element, self.min_len, self.max_len))

    def __repr__(self) -> str:
        top = "∞" if self.max_len is None else self.max_len
        return f"[{self.element!r}]×{self.min_len}..{top}"
