"""Property tests: the isomorphism round-trips and preserves membership both ways."""
from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from setplan_harmonizer import Reformulation, Translator, translate_concept

from setplan import ArrayOf, Composite, Everything, FiniteSet, Instance, State

ATOMS = st.sampled_from(["a", "b", "c"])
ROLE_NAMES = st.sampled_from(["x", "y", "z"])


def elements(n_max):
    def build(vals):
        return tuple(Instance("E", f"e{k}", roles) for k, roles in enumerate(vals))
    return st.lists(st.dictionaries(ROLE_NAMES, ATOMS, max_size=3), max_size=n_max).map(build)


@st.composite
def holder_case(draw):
    array = draw(st.booleans())
    others = draw(st.dictionaries(st.sampled_from(["at", "mode"]), ATOMS, max_size=2))
    if array:
        elems = draw(elements(3))
        value = elems
    else:
        elems = draw(elements(1).filter(len))
        value = elems[0]
    ref = Reformulation("H", "slot", "E", array, array)
    return ref, Instance("H", "h", {**others, "slot": value})


def role_concepts():
    return st.dictionaries(ROLE_NAMES, st.lists(ATOMS, min_size=1, max_size=3).map(
        lambda v: FiniteSet("Symbol", v)), max_size=2)


@st.composite
def concept_for(draw, ref):
    elem = Composite("E", draw(role_concepts()))
    sub = ArrayOf(elem, draw(st.integers(0, 1)), draw(st.sampled_from([1, 3, None]))) if ref.array else elem
    holder_roles = draw(st.dictionaries(st.sampled_from(["at", "mode"]), st.lists(ATOMS, min_size=1).map(
        lambda v: FiniteSet("Symbol", v)), max_size=2))
    roles = dict(holder_roles)
    if draw(st.booleans()):
        roles["slot"] = sub
    ids = draw(st.sampled_from([None, {"h"}, {"other"}]))
    return Composite("H", roles, ids=ids)


@settings(max_examples=300, deadline=None)
@given(holder_case())
def test_round_trip_instances_and_states(case):
    ref, holder = case
    tr = Translator([ref])
    parts = tr.forward_instance(holder)
    assert tr.back_group(parts) == holder
    plain = Instance("E", "free", {"x": "a"})
    other = Instance("Other", "o", {"k": 1})
    state = State([holder, plain, other])
    fwd = tr.forward_state(state)
    assert tr.back_state(fwd) == state
    assert tr.forward_state(tr.back_state(fwd)) == fwd
    elems = holder["slot"] if ref.array else (holder["slot"],)
    if not elems:
        assert len(parts) == 1 and parts[0].empty and parts[0].id == "∅.h.slot"
    else:
        assert [p.id for p in parts] == [e.id for e in elems]
        assert [p["holder.index"] for p in parts] == list(range(len(elems)))
    assert all(p["holder.id"] == "h" and p.base == "E" for p in parts)


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_membership_preserved_both_ways(data):
    ref, holder = data.draw(holder_case())
    concept = data.draw(concept_for(ref))
    tr = Translator([ref])
    translated = translate_concept(concept, tr)
    assert translated.base == "E"
    parts = tr.forward_instance(holder)
    inside = concept.contains(holder)
    per_instance = all(translated.contains(p) for p in parts)
    if inside:                       # original member -> every image is a member
        assert per_instance
    sub = concept.roles.get("slot")
    n = len(holder["slot"]) if ref.array else 1
    length_ok = not isinstance(sub, ArrayOf) or (
        sub.min_len <= n and (sub.max_len is None or n <= sub.max_len))
    if per_instance and length_ok:   # images are members (lengths aside) -> original member
        assert inside
    # back: a member of the translated concept reads back as a member of the original
    assert all(translated.contains(p) for p in tr.forward_instance(tr.back_group(parts))) == per_instance


def test_everything_over_holder_base_covers_all_images():
    ref = Reformulation("H", "slot", "E", True, True)
    tr = Translator([ref])
    c = translate_concept(Everything("H"), tr)
    for value in [(), (Instance("E", "e0"),), (Instance("E", "e0"), Instance("E", "e1"))]:
        assert all(c.contains(p) for p in tr.forward_instance(Instance("H", "h", {"slot": value})))
    assert not c.contains(Instance("E", "free"))
