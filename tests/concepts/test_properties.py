"""Property tests of the more-detailed-than relation on generated concepts of every kind."""
from __future__ import annotations

import copy

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import (
    BASES,
    any_concept,
    composites,
    concepts,
    narrower,
    pair_same_base,
    triple_same_base,
)

from setplan.concepts import (
    ArrayOf,
    Composite,
    Concept,
    Interval,
    UndecidableInclusion,
    Union,
    more_detailed,
)
from setplan.concepts.finite import finite_elements

SETTINGS = settings(max_examples=80, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
seeds = st.integers(0, 2**32 - 1)


def documented_undecidable(a: Concept, b: Concept) -> bool:
    """The only documented undecidable case, wherever it occurs in the comparison: a Union
    superset of a non-finite concept that no single member covers (intervals excepted)."""
    if a.base != b.base or a.is_empty_set():
        return False
    if isinstance(a, Union):
        return any(documented_undecidable(m, b) for m in a.members)
    if isinstance(b, Union):
        if finite_elements(a) is not None:
            return False
        if isinstance(a, Interval) and all(isinstance(m, Interval) for m in b.members):
            return False
        for m in b.members:
            try:
                if more_detailed(a, m):
                    return False
            except UndecidableInclusion:
                pass
        return True
    if isinstance(a, Composite) and isinstance(b, Composite):
        return any(documented_undecidable(a.roles[r], c) for r, c in b.roles.items() if r in a.roles)
    if isinstance(a, ArrayOf) and isinstance(b, ArrayOf):
        return documented_undecidable(a.element, b.element)
    return False


def md(a: Concept, b: Concept) -> bool | None:
    """more_detailed, or None where it is undecidable, which must be a documented case."""
    try:
        return more_detailed(a, b)
    except UndecidableInclusion:
        assert documented_undecidable(a, b), f"undocumented undecidable pair: {a!r} ⊆? {b!r}"
        return None


def samples(c: Concept, seed: int, n: int = 8) -> list:
    if c.is_empty_set():
        return []
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        try:
            out.append(c.sample(rng))
        except NotImplementedError:          # Everything: a whole base cannot be sampled
            return out
    return out


@SETTINGS
@given(any_concept(), seeds)
def test_samples_are_members(a, seed):
    for x in samples(a, seed):
        assert a.contains(x), f"{a!r} sampled {x!r}, not a member"


@SETTINGS
@given(any_concept())
def test_reflexive(a):
    assert more_detailed(a, a)
    twin = copy.deepcopy(a)
    assert twin is not a and md(twin, a) in (True, None)
    assert md(a, twin) in (True, None)


@SETTINGS
@given(pair_same_base(), seeds)
def test_sound(pair, seed):
    a, b = pair
    if md(a, b):
        for x in samples(a, seed):
            assert b.contains(x), f"{a!r} ⊆ {b!r} but sample {x!r} is not in b"


@SETTINGS
@given(st.sampled_from(BASES).flatmap(lambda base: concepts(base).flatmap(
    lambda c: st.tuples(st.just(c), narrower(c)))), seeds)
def test_narrower_is_more_detailed_and_sound(pair, seed):
    wide, narrow = pair
    assert more_detailed(narrow, wide), f"{narrow!r} should be ⊆ {wide!r}"
    for x in samples(narrow, seed):
        assert wide.contains(x)


@SETTINGS
@given(pair_same_base(), seeds)
def test_antisymmetric_up_to_set_equality(pair, seed):
    a, b = pair
    if md(a, b) and md(b, a):
        probes = samples(a, seed) + samples(b, seed + 1)
        for x in probes:
            assert a.contains(x) == b.contains(x), f"{a!r} = {b!r} as sets, but differ on {x!r}"


@SETTINGS
@given(triple_same_base())
def test_transitive_random(triple):
    a, b, c = triple
    if md(a, b) and md(b, c):
        assert md(a, c) in (True, None), f"{a!r} ⊆ {b!r} ⊆ {c!r} but not {a!r} ⊆ {c!r}"


@SETTINGS
@given(st.sampled_from(BASES).flatmap(lambda base: concepts(base).flatmap(
    lambda c: st.tuples(st.just(c), narrower(c)))).flatmap(
    lambda cb: st.tuples(st.just(cb[0]), st.just(cb[1]), narrower(cb[1]))))
def test_transitive_chain(chain):
    c, b, a = chain
    assert more_detailed(b, c) and more_detailed(a, b)
    assert more_detailed(a, c)


@SETTINGS
@given(composites(1).flatmap(lambda c: st.tuples(st.just(c), narrower(c))))
def test_composite_with_more_or_narrower_roles_is_more_detailed(pair):
    wide, narrow = pair
    assert more_detailed(narrow, wide)
    if not wide.is_empty_set() and set(narrow.roles) - set(wide.roles):
        assert not more_detailed(wide, narrow), "an added role must make the concept narrower"


@SETTINGS
@given(st.lists(st.sampled_from(BASES), min_size=2, max_size=2, unique=True).flatmap(
    lambda bs: st.tuples(concepts(bs[0]), concepts(bs[1]))))
def test_different_bases_never_compare(pair):
    a, b = pair
    assert more_detailed(a, b) is False
    assert more_detailed(b, a) is False


def test_undecidable_is_raised_only_for_the_documented_case():
    from setplan.concepts import Box, FiniteSet, PoseRegion
    u = Union([Interval("Real", 0, 1), FiniteSet("Real", [2])])
    # a counterexample sampled from the subset decides "not included" exactly
    assert not more_detailed(Interval("Real", 0, 2), u)
    halves = Union([PoseRegion("Pose", "w", Box("Vector", (0, 0, 0), (1, 2, 1))),
                    PoseRegion("Pose", "w", Box("Vector", (1, 0, 0), (2, 2, 1)))])
    whole = PoseRegion("Pose", "w", Box("Vector", (0, 0, 0), (2, 2, 1)))
    with pytest.raises(UndecidableInclusion):      # covered, but by no single member
        more_detailed(whole, halves)
    assert documented_undecidable(whole, halves)
    assert more_detailed(Interval("Real", 0.2, 0.5), u)               # covered by a member
    assert more_detailed(FiniteSet("Real", [0.5, 2]), u)               # finite: decided
    assert more_detailed(Interval("Real", 0, 2), Union([Interval("Real", 0, 1),
                                                         Interval("Real", 1, 2)]))
