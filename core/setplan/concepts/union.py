"""Unions of concepts over one base."""
from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from .base import Concept, UndecidableInclusion, more_detailed
from .finite import finite_elements
from .numeric import Interval


class Union(Concept):
    def __init__(self, members: Iterable[Concept]) -> None:
        self.members = tuple(members)
        if not self.members:
            raise ValueError("Union needs at least one member")
        bases = {m.base for m in self.members}
        if len(bases) != 1:
            raise ValueError(f"Union over different bases: {sorted(bases)}")
        self.base = bases.pop()

    def contains(self, value: Any) -> bool:
        return any(m.contains(value) for m in self.members)

    def is_empty_set(self) -> bool:
        return all(m.is_empty_set() for m in self.members)

    def finite_elements(self) -> frozenset | None:
        parts = [finite_elements(m) for m in self.members if not m.is_empty_set()]
        if any(p is NotImplemented for p in parts):
            return NotImplemented
        if any(p is None for p in parts):
            return None
        return frozenset().union(*parts)

    def _included_in(self, other: Concept) -> bool | None:
        return all(more_detailed(m, other) for m in self.members if not m.is_empty_set())

    def _includes(self, other: Concept) -> bool | None:
        for m in self.members:
            try:
                if more_detailed(other, m):
                    return True
            except UndecidableInclusion:
                pass
        elements = finite_elements(other)
        if elements is not NotImplemented and elements is not None:
            return all(self.contains(e) for e in elements)
        if isinstance(other, Interval) and all(isinstance(m, Interval) for m in self.members):
            return any(other.lo >= lo and other.hi <= hi for lo, hi in _merged(self.members))
        # a sampled member of `other` outside the union disproves inclusion exactly
        rng = np.random.default_rng(0)
        for _ in range(32):
            try:
                value = other.sample(rng)
            except NotImplementedError:
                break
            if not self.contains(value):
                return False
        return None

    def sample(self, rng: np.random.Generator) -> Any:
        live = [m for m in self.members if not m.is_empty_set()]
        return live[int(rng.integers(len(live)))].sample(rng)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Union) and set(self.members) == set(other.members)

    def __hash__(self) -> int:
        return hash(("Union", frozenset(self.members)))

    def __repr__(self) -> str:
        return " ∪ ".join(repr(m) for m in self.members)


def _merged(intervals: Iterable[Interval]) -> list[tuple[float, float]]:
    spans = sorted((i.lo, i.hi) for i in intervals if not i.is_empty_set())
    out: list[list[float]] = []
    for lo, hi in spans:
        if out and lo <= out[-1][1]:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return [(lo, hi) for lo, hi in out]
