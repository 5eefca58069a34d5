"""Inclusion is exact or explicitly undecidable, never a wrong False; membership respects bases."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from setplan.concepts import (
    ArrayOf,
    Composite,
    Everything,
    FiniteSet,
    Instance,
    Interval,
    Pose,
    UndecidableInclusion,
    Union,
    more_detailed,
    same_set,
)
from setplan.concepts.base import admits
from setplan.concepts.finite import element_count, finite_elements

BOUNDS = st.sampled_from([-math.inf, -1e9, -2e6, -3.5, 0.0, 0.5, 2.0, 2e6, 1e9, math.inf])


def md(a, b):
    try:
        return more_detailed(a, b)
    except UndecidableInclusion:
        return None


# ------------------------------------------------------------------ sampling and unions
@settings(max_examples=200, deadline=None)
@given(st.sampled_from(["Real", "Integer"]), BOUNDS, BOUNDS, st.integers(0, 2**31))
def test_interval_samples_are_members_however_far_out(base, a, b, seed):
    interval = Interval(base, min(a, b), max(a, b))
    if interval.is_empty_set():
        return
    rng = np.random.default_rng(seed)
    for _ in range(5):
        x = interval.sample(rng)
        assert interval.contains(x), f"{interval!r} sampled {x!r}"


def test_a_true_inclusion_below_minus_a_million_is_not_reported_false():
    far = Interval("Real", -math.inf, -2e6)
    # covered by no single member, and not by intervals alone: once decided by sampling
    cover = Union([Interval("Real", -math.inf, -3e6), Interval("Real", -3e6, -2e6),
                   FiniteSet("Real", [5.0])])
    assert more_detailed(far, cover) is True
    assert more_detailed(Interval("Real", -5e6, -2e6), cover) is True
    assert more_detailed(Interval("Real", -5e6, 0), cover) is False     # (-2e6, 0] is missing


@settings(max_examples=150, deadline=None)
@given(st.lists(st.floats(-1e7, 1e7), min_size=1, max_size=4), st.sampled_from(["Real", "Integer"]),
       st.booleans())
def test_split_intervals_cover_the_whole_exactly(cuts, base, with_point):
    """[lo, hi] cut into pieces (over the integers: at integer steps) is covered by them."""
    lo, hi = -1e7 - 5, 1e7 + 5
    points = sorted(math.floor(c) for c in cuts)
    pieces, start = [], lo
    for p in points:
        end = p if base == "Real" else p - 1
        if end >= start:
            pieces.append(Interval(base, start, end))
        start = p
    pieces.append(Interval(base, start, hi))
    members = pieces + ([FiniteSet(base, [0] if base == "Integer" else [0.0])] if with_point else [])
    assert md(Interval(base, lo, hi), Union(members)) is True
    assert md(Interval(base, lo, hi + 10), Union(members)) is False


class Opaque(FiniteSet):
    """A kind that knows its members but not how to compare itself."""

    def _included_in(self, other):
        return None

    def _includes(self, other):
        return None

    def finite_elements(self):
        return NotImplemented

    def sample(self, rng):
        raise NotImplementedError


def test_union_disproof_uses_only_verified_members():
    class Liar(Interval):          # samples a value outside itself: it must not count
        def sample(self, rng):
            return 100.0
    union = Union([Interval("Real", 0, 1), Opaque("Real", [7.0])])
    with pytest.raises(UndecidableInclusion):
        more_detailed(Liar("Real", 0, 2), union)


# ------------------------------------------------------------------ large finite arrays
def test_arrays_of_more_than_ten_thousand_tuples_compare_exactly_with_finite_sets():
    digits = FiniteSet("Integer", range(11))
    array = ArrayOf(digits, 0, 4)               # 1 + 11 + 121 + 1331 + 14641 = 16105 tuples
    assert element_count(array) == 16105 and finite_elements(array) is NotImplemented
    from itertools import product
    tuples = [tuple(int(v) for v in t) for n in range(5) for t in product(range(11), repeat=n)]
    assert more_detailed(array, FiniteSet("Array[Integer]", tuples)) is True
    assert more_detailed(array, FiniteSet("Array[Integer]", tuples[:-1])) is False
    assert more_detailed(ArrayOf(digits, 0, 5), FiniteSet("Array[Integer]", tuples)) is False


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 4), st.integers(0, 2), st.integers(0, 3))
def test_array_counts_match_listings(k, lo, extra):
    array = ArrayOf(FiniteSet("Symbol", "abcd"[:k]), lo, lo + extra)
    listed = finite_elements(array)
    assert element_count(array) == len(listed)
    assert more_detailed(array, FiniteSet(array.base, listed)) is True


# ------------------------------------------------------------------ bases
def test_membership_respects_bases():
    ints = Interval("Integer", 0, 3)
    assert ints.contains(2) and ints.contains(np.int64(1))
    assert not ints.contains(1.5) and not ints.contains(True) and not ints.contains("1")
    assert not Interval("Real", 0, 3).contains(True) and Interval("Real", 0, 3).contains(1.5)
    assert not Everything("Real").contains("hello") and Everything("Real").contains(2.5)
    assert not Everything("Symbol").contains(3) and Everything("Symbol").contains("x")
    assert not Everything("Object").contains("x")
    assert Everything("Object").contains(Instance("Object", "o"))
    assert not Everything("Object").contains(Instance("Robot", "r"))
    assert not FiniteSet("Integer", [1]).contains(True) and FiniteSet("Integer", [1]).contains(1)
    assert Everything("Array[Symbol]").contains(("a", "b")) and not Everything("Array[Symbol]").contains((1,))
    assert Everything("Pose").contains(Pose("world", (0, 0, 0))) and not Everything("Pose").contains((0, 0, 0))
    assert admits("Symbol", None)                       # "no value yet" is in every value base


def test_integer_intervals_are_sets_of_integers():
    assert same_set(Interval("Integer", 0.5, 3), Interval("Integer", 1, 3))
    assert more_detailed(Interval("Integer", 0, 3), FiniteSet("Integer", [0, 1, 2, 3]))
    assert not more_detailed(Interval("Integer", 0, 4), FiniteSet("Integer", [0, 1, 2, 3]))
    assert Interval("Integer", 0.2, 0.8).is_empty_set()
    assert more_detailed(Interval("Integer", 0, 5), Union([Interval("Integer", 0, 2),
                                                           Interval("Integer", 3, 5)]))
    assert more_detailed(Interval("Integer", 0, 5), Union([Interval("Integer", 0, 2), FiniteSet("Integer", [3]),
                                                           Interval("Integer", 4, 5)]))
    assert not more_detailed(Interval("Real", 0, 5), Union([Interval("Real", 0, 2), Interval("Real", 3, 5)]))


def test_whole_bases_compare_exactly():
    assert more_detailed(Everything("Bool"), FiniteSet("Bool", [True, False, None]))
    assert not more_detailed(Everything("Bool"), FiniteSet("Bool", [True, False]))
    assert not more_detailed(Everything("Real"), Interval("Real", -math.inf, math.inf))  # None
    assert not more_detailed(Everything("Object"), Composite("Object", {"at": Everything("Symbol")}))
    assert more_detailed(Everything("Object"), Composite("Object"))
    assert more_detailed(Interval("Real", 0, 1), Everything("Real"))
    assert FiniteSet("Real", ["hello"]).is_empty_set()        # "hello" is no real number
