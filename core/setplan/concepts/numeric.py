"""Numeric intervals, axis-aligned boxes and balls in R^n."""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .base import Concept

_EPS = 1e-12


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool)


class Interval(Concept):
    """A closed interval [lo, hi] of reals (infinite ends allowed)."""

    def __init__(self, base: str, lo: float, hi: float) -> None:
        self.base, self.lo, self.hi = base, float(lo), float(hi)

    def contains(self, value: Any) -> bool:
        return _is_number(value) and self.lo <= float(value) <= self.hi

    def is_empty_set(self) -> bool:
        return self.lo > self.hi

    def finite_elements(self) -> frozenset | None:
        return frozenset({self.lo}) if self.lo == self.hi else None

    def _included_in(self, other: Concept) -> bool | None:
        if isinstance(other, Interval):
            return other.lo <= self.lo and self.hi <= other.hi
        if isinstance(other, (Box, Ball)):
            return False        # values of different shapes: disjoint sets
        return None

    def _includes(self, other: Concept) -> bool | None:
        if isinstance(other, (Box, Ball)):
            return False
        return None

    def sample(self, rng: np.random.Generator) -> float:
        lo = max(self.lo, -1e6)
        hi = min(self.hi, 1e6)
        return float(rng.uniform(lo, hi)) if hi > lo else lo

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Interval) and (self.base, self.lo, self.hi) == (other.base, other.lo, other.hi)

    def __hash__(self) -> int:
        return hash(("Interval", self.base, self.lo, self.hi))

    def __repr__(self) -> str:
        return f"{self.base}[{self.lo:g}, {self.hi:g}]"


def _vector(value: Any, n: int) -> np.ndarray | None:
    if not isinstance(value, (tuple, list, np.ndarray)) or len(value) != n:
        return None
    if not all(_is_number(v) for v in value):
        return None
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
        return x is not None and bool(np.all(x >= self.lo) and np.all(x <= self.hi))

    def is_empty_set(self) -> bool:
        return any(l > h for l, h in zip(self.lo, self.hi))

    def finite_elements(self) -> frozenset | None:
        return frozenset({self.lo}) if self.lo == self.hi else None

    def corners(self) -> np.ndarray:
        grids = np.array(np.meshgrid(*[(l, h) for l, h in zip(self.lo, self.hi)], indexing="ij"))
        return grids.reshape(self.dim, -1).T

    def _included_in(self, other: Concept) -> bool | None:
        if isinstance(other, Box):
            return other.dim == self.dim and all(
                ol <= l and h <= oh for l, h, ol, oh in zip(self.lo, self.hi, other.lo, other.hi))
        if isinstance(other, Ball):
            if other.dim != self.dim:
                return False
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
        return x is not None and float(np.linalg.norm(x - self.center)) <= self.radius + _EPS

    def is_empty_set(self) -> bool:
        return self.radius < 0

    def finite_elements(self) -> frozenset | None:
        return frozenset({self.center}) if self.radius == 0 else None

    def _included_in(self, other: Concept) -> bool | None:
        if isinstance(other, Ball):
            if other.dim != self.dim:
                return False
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
    a, b = np.asarray(u, float), np.asarray(v, float)
    c = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.acos(max(-1.0, min(1.0, c)))
