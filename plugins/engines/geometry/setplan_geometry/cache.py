"""Memo of IK and motion-planning results keyed by their rounded inputs.

Why: the task planner re-asks the same geometric questions (same state, same skill) many times
while it searches; IK with restarts and RRTConnect are the expensive parts. Keys round floats
(1e-4 by default) so that numerically equal states hit. Failures are cached too.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np


def make_key(obj: Any, decimals: int = 4) -> Any:
    """A hashable, rounded version of nested numbers / arrays / dicts / sequences."""
    if isinstance(obj, np.ndarray):
        return tuple(np.round(obj.astype(float).ravel(), decimals).tolist()) + (obj.shape,)
    if isinstance(obj, float):
        return round(obj, decimals)
    if isinstance(obj, dict):
        return tuple(sorted((str(k), make_key(v, decimals)) for k, v in obj.items()))
    if isinstance(obj, (set, frozenset)):
        return tuple(sorted(make_key(v, decimals) for v in obj))
    if isinstance(obj, (list, tuple)):
        return tuple(make_key(v, decimals) for v in obj)
    return obj


@dataclass
class GeoCache:
    """Two dicts (ik, motion) with hit/miss counters."""

    decimals: int = 4
    store: dict[str, dict] = field(default_factory=lambda: {"ik": {}, "motion": {}})
    hits: dict[str, int] = field(default_factory=lambda: {"ik": 0, "motion": 0})
    misses: dict[str, int] = field(default_factory=lambda: {"ik": 0, "motion": 0})

    def get_or_compute(self, kind: str, key_parts: Any, compute: Callable[[], Any]) -> Any:
        key = make_key(key_parts, self.decimals)
        table = self.store[kind]
        if key in table:
            self.hits[kind] += 1
            return table[key]
        self.misses[kind] += 1
        val = compute()
        table[key] = val
        return val

    def put(self, kind: str, key_parts: Any, value: Any) -> None:
        """An answer computed elsewhere for this key (kept where one is known already)."""
        self.store[kind].setdefault(make_key(key_parts, self.decimals), value)

    def peek(self, kind: str, key_parts: Any) -> Any:
        """The stored value, or None; counts nothing (a prediction's look, not a query)."""
        return self.store[kind].get(make_key(key_parts, self.decimals))

    def stats(self) -> dict[str, dict[str, int]]:
        return {k: {"hits": self.hits[k], "misses": self.misses[k], "size": len(self.store[k])} for k in self.store}

    def clear(self) -> None:
        for k in self.store:
            self.store[k].clear()
            self.hits[k] = self.misses[k] = 0
