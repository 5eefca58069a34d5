"""Unions of concepts over one base."""
from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from .base import Concept, UndecidableInclusion, more_detailed
from .finite import FiniteSet, element_count, finite_elements
from .numeric import Interval

if TYPE_CHECKING:
    import numpy as np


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

    def element_count(self) -> int | None:
        elements = self.finite_elements()
        if elements is None or isinstance(elements, frozenset):
            return None if elements is None else len(elements)
        counts = [element_count(m) for m in self.members if not m.is_empty_set()]
        return None if any(c is None for c in counts) else NotImplemented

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
        if isinstance(other, Interval) and all(_numeric_part(m) for m in self.members):
            lo, hi = other._bounds()
            return any(lo >= mlo and hi <= mhi for mlo, mhi in _merged(self.members, other.integer))
        # a member of `other` outside the union disproves inclusion exactly; a sample that
        # is not a member of `other` proves nothing, so it is checked before it counts
        import numpy as np  # only this undecided case samples: loaded on first use
        rng = np.random.default_rng(0)
        for _ in range(32):
            try:
                value = other.sample(rng)
            except NotImplementedError:
                break
            if other.contains(value) and not self.contains(value):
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


def _numeric_part(m: Concept) -> bool:
    """Intervals and finite sets of numbers: their union's coverage is decided exactly."""
    if isinstance(m, Interval):
        return True
    elements = finite_elements(m) if isinstance(m, FiniteSet) else None
    return isinstance(elements, frozenset) and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in elements)


def _merged(members: Iterable[Concept], integer: bool = False) -> list[tuple[float, float]]:
    """Maximal spans the members cover together: intervals, and the points of finite sets
    (over the integers [0, 2], {3} and [4, 5] cover [0, 5])."""
    spans: list[tuple[float, float]] = []
    for m in members:
        if m.is_empty_set():
            continue
        if isinstance(m, Interval):
            spans.append(m._bounds())
        else:
            spans += [(float(v), float(v)) for v in finite_elements(m)]
    gap = 1.0 if integer else 0.0
    out: list[list[float]] = []
    for lo, hi in sorted(spans):
        if out and lo <= out[-1][1] + gap:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return [(lo, hi) for lo, hi in out]
