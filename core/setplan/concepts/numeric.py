"""Numeric intervals, axis-aligned boxes and balls in R^n."""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from .base import VALUE_BASES, Concept, _is_int, _is_real, _numpy_is

if TYPE_CHECKING:
    import numpy as np

_LISTED = 10_000        # finite sets up to this size are listed; larger ones are counted

_EPS = 1e-12


def _is_number(v: Any) -> bool:
    """An integer or a real, Python's or numpy's; no boolean."""
    return _is_real(v)


class Interval(Concept):
    """A closed interval [lo, hi] (infinite ends allowed) of the numbers of its base.

    Over "Integer" it holds the integers in [lo, hi], so [0.5, 3] is {1, 2, 3} and equals
    [1, 3]; over "Real" (or a base of one's own) every number in it. A value of another type
    (a symbol, a boolean, a real in an integer interval) is never a member."""

    def __init__(self, base: str, lo: float, hi: float) -> None:
        self.base, self.lo, self.hi = base, float(lo), float(hi)
        self.integer = base == "Integer"

    def _bounds(self) -> tuple[float, float]:
        """The bounds the members reach: integer bounds over the integers."""
        if not self.integer:
            return self.lo, self.hi
        lo = self.lo if math.isinf(self.lo) else float(math.ceil(self.lo))
        hi = self.hi if math.isinf(self.hi) else float(math.floor(self.hi))
        return lo, hi

    def contains(self, value: Any) -> bool:
        if not _is_number(value):
            return False
        if self.integer and not _is_int(value):
            return False
        if self.base in VALUE_BASES and not VALUE_BASES[self.base](value):
            return False
        return math.isfinite(float(value)) and self.lo <= float(value) <= self.hi

    def is_empty_set(self) -> bool:
        if self.base in VALUE_BASES and self.base not in ("Integer", "Real"):
            return True                       # no number is a symbol, a pose, ...
        lo, hi = self._bounds()
        return lo > hi or lo == math.inf or hi == -math.inf    # the numbers are finite

    def element_count(self) -> int | None:
        if self.is_empty_set():
            return 0
        lo, hi = self._bounds()
        if self.integer:
            return None if math.isinf(lo) or math.isinf(hi) else int(hi - lo) + 1
        return 1 if lo == hi else None

    def finite_elements(self) -> frozenset | None:
        count = self.element_count()
        if count is None:
            return None
        if count > _LISTED:
            return NotImplemented             # finite, but counted rather than listed
        lo, hi = self._bounds()
        if count == 0:
            return frozenset()
        if self.integer:
            return frozenset(range(int(lo), int(hi) + 1))
        return frozenset({lo})

    def _included_in(self, other: Concept) -> bool | None:
        if isinstance(other, Interval):
            lo, hi = self._bounds()
            olo, ohi = other._bounds()
            return olo <= lo and hi <= ohi
        if isinstance(other, (Box, Ball)):
            return False        # values of different shapes: disjoint sets
        return None

    def _includes(self, other: Concept) -> bool | None:
        if isinstance(other, (Box, Ball)):
            return False
        return None

    def sample(self, rng: np.random.Generator) -> float:
        """A member (never a clamped bound outside the interval)."""
        lo, hi = self._bounds()
        if math.isinf(lo) and math.isinf(hi):
            lo, hi = -1e6, 1e6
        elif math.isinf(lo):
            lo = hi - 1e6
        elif math.isinf(hi):
            hi = lo + 1e6
        if self.integer:
            return int(rng.integers(int(lo), int(hi) + 1))
        return float(rng.uniform(lo, hi)) if hi > lo else lo

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Interval) and (self.base, self.lo, self.hi) == (other.base, other.lo, other.hi)

    def __hash__(self) -> int:
        return hash(("Interval", self.base, self.lo, self.hi))

    def __repr__(self) -> str:
        return f"{self.base}[{self.lo:g}, {self.hi:g}]"


def _vector(value: Any, n: int) -> np.ndarray | None:
    if not (isinstance(value, (tuple, list)) or _numpy_is(value, "ndarray")) or len(value) != n:
        return None
    if not all(_is_number(v) for v in value):
        return None
    import numpy as np  # on first use: a discrete model never loads it
    return np.asarray(value, dtype=float)


class Box(Concept):
    """An axis-aligned box {x in R^n : lo <= x <= hi}; values are n-tuples."""

    def __init__(self, base: str, lo: Sequence[float], hi: Sequence[float]) -> None:
        if len(lo) != len(hi):
            raise ValueError("Box: lo and hi differ in dimension")
        self.base = base
        self.lo = tuple(float(v) for v in lo)
        self.hi = tuple(float(v) for v in hi)

    @property
    def dim(self) -> int:
        return len(self.lo)

    def contains(self, value: Any) -> bool:
        x = _vector(value, self.dim)
        return x is not None and bool((x >= self.lo).all() and (x <= self.hi).all())

    def is_empty_set(self) -> bool:
        return any(l > h for l, h in zip(self.lo, self.hi))

    def finite_elements(self) -> frozenset | None:
        return frozenset({self.lo}) if self.lo == self.hi else None

    def corners(self) -> np.ndarray:
        import numpy as np
        grids = np.array(np.meshgrid(*[(l, h) for l, h in zip(self.lo, self.hi)], indexing="ij"))
        return grids.reshape(self.dim, -1).T

    def _included_in(self, other: Concept) -> bool | None:
        if isinstance(other, Box):
            return other.dim == self.dim and all(
                ol <= l and h <= oh for l, h, ol, oh in zip(self.lo, self.hi, other.lo, other.hi))
        if isinstance(other, Ball):
            if other.dim != self.dim:
                return False
            import numpy as np
            far = np.max(np.linalg.norm(self.corners() - np.asarray(other.center), axis=1))
            return bool(far <= other.radius + _EPS)
        if isinstance(other, Interval):
            return False
        return None

    def sample(self, rng: np.random.Generator) -> tuple[float, ...]:
        return tuple(float(rng.uniform(l, h)) if h > l else l for l, h in zip(self.lo, self.hi))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Box) and (self.base, self.lo, self.hi) == (other.base, other.lo, other.hi)

    def __hash__(self) -> int:
        return hash(("Box", self.base, self.lo, self.hi))

    def __repr__(self) -> str:
        return f"{self.base}Box({self.lo} .. {self.hi})"


class Ball(Concept):
    """A closed ball {x in R^n : |x - center| <= radius}; values are n-tuples."""

    def __init__(self, base: str, center: Sequence[float], radius: float) -> None:
        self.base = base
        self.center = tuple(float(v) for v in center)
        self.radius = float(radius)

    @property
    def dim(self) -> int:
        return len(self.center)

    def contains(self, value: Any) -> bool:
        x = _vector(value, self.dim)
        if x is None:
            return False
        import numpy as np
        return float(np.linalg.norm(x - self.center)) <= self.radius + _EPS

    def is_empty_set(self) -> bool:
        return self.radius < 0

    def finite_elements(self) -> frozenset | None:
        return frozenset({self.center}) if self.radius == 0 else None

    def _included_in(self, other: Concept) -> bool | None:
        if isinstance(other, Ball):
            if other.dim != self.dim:
                return False
            import numpy as np
            gap = float(np.linalg.norm(np.subtract(self.center, other.center)))
            return gap + self.radius <= other.radius + _EPS
        if isinstance(other, Box):
            return other.dim == self.dim and all(
                ol <= c - self.radius and c + self.radius <= oh
                for c, ol, oh in zip(self.center, other.lo, other.hi))
        if isinstance(other, Interval):
            return False
        return None

    def sample(self, rng: np.random.Generator) -> tuple[float, ...]:
        import numpy as np
        d = rng.normal(size=self.dim)
        d /= max(np.linalg.norm(d), 1e-12)
        r = self.radius * rng.uniform() ** (1.0 / self.dim)
        return tuple(float(v) for v in np.asarray(self.center) + r * d)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Ball) and (self.base, self.center, self.radius) == (other.base, other.center, other.radius)

    def __hash__(self) -> int:
        return hash(("Ball", self.base, self.center, self.radius))

    def __repr__(self) -> str:
        return f"{self.base}Ball({self.center}, r={self.radius:g})"


def angle_between(u: Sequence[float], v: Sequence[float]) -> float:
    import numpy as np
    a, b = np.asarray(u, float), np.asarray(v, float)
    c = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.acos(max(-1.0, min(1.0, c)))
