"""A wrapped operator gives the original's result under translation."""
from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from setplan_harmonizer import harmonize
from setplan_harmonizer.harmonize import translator_of
from setplan_harmonizer.plan_translation import translate_step

from setplan import Instance, State

from .domains import courier, crane

STAGES = st.integers(0, 3)
SPOTS = st.sampled_from(["A", "S1", "S2", "S3", "D"])


@st.composite
def courier_states(draw):
    n = draw(st.integers(0, 3))
    parcels = [Instance("Parcel", f"p{i}", {"stage": draw(STAGES), "at": draw(SPOTS)}) for i in range(n)]
    aboard = draw(st.integers(0, min(2, n)))
    cargo = tuple(p.with_roles(at="aboard") for p in parcels[:aboard])
    return State(parcels[aboard:] + [Instance("Vehicle", "v", {"at": draw(SPOTS), "cargo": cargo})])


def _outcomes(domain, state):
    out = {}
    for op in domain.operators:
        for step in op.ground(state):
            ref = translate_step(step)
            key = (op.name, tuple(sorted(ref.bindings.items())), tuple(sorted(step.params.items())))
            assert key not in out, f"duplicate grounding {key}"
            out[key] = op.apply(step, state)[0]
    return out


def _check(domain, state):
    h = harmonize(domain)
    tr = translator_of(h)
    original = _outcomes(domain, state)
    wrapped = _outcomes(h, tr.forward_state(state))
    aware = {op.name for op in h.operators if (op.wrapping.holder_aware if op.wrapping is not None else True)}
    # levels that model holders: exactly the original groundings; product-centric levels
    # additionally see held elements (the relaxation), and agree on the rest
    assert {k for k in original if k[0] in aware} == {k for k in wrapped if k[0] in aware}
    assert set(original) <= set(wrapped)
    for key, after in original.items():
        assert tr.forward_state(after) == wrapped[key], key
        assert tr.back_state(wrapped[key]) == after


@settings(max_examples=150, deadline=None)
@given(courier_states())
def test_courier_wrapped_operators_match_originals(state):
    _check(courier.domain(1), state)


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_crane_wrapped_operators_match_originals(data):
    n = data.draw(st.integers(0, 2))
    fin = st.sampled_from(["raw", "blasted", "primed", "painted"])
    zone = st.sampled_from(["yard", "blast", "prime", "paint", "store"])
    beams = [Instance("Beam", f"b{i}", {"finish": data.draw(fin), "at": data.draw(zone)}) for i in range(n)]
    held = data.draw(st.booleans()) and n > 0
    hook = (beams[0].with_roles(at="hook"),) if held else ()
    state = State(beams[int(held):] + [Instance("Crane", "c", {"zone": data.draw(zone), "hook": hook})])
    _check(crane.domain(1), state)


def test_wrappers_keep_name_level_cost_kind_and_originals_untouched():
    d = courier.domain(2)
    before = list(d.operators)
    h = harmonize(d)
    assert d.operators == before and h.original is d
    for old, new in zip(d.operators, h.operators):
        assert (new.name, new.level, new.cost, new.kind) == (old.name, old.level, old.cost, old.kind)
        assert new.wraps is old and new is not old


def test_multi_element_holder_binds_once_and_removes_siblings():
    d = courier.domain(2)
    h = harmonize(d)
    tr = translator_of(h)
    p1, p2 = (Instance("Parcel", f"p{i}", {"stage": 0, "at": "aboard"}) for i in (1, 2))
    state = tr.forward_state(State([Instance("Vehicle", "v", {"at": "S1", "cargo": (p1, p2)})]))
    unload = h.operator("unload")
    steps = list(unload.ground(state))
    assert sorted(s.params["parcel"] for s in steps) == ["p1", "p2"]
    assert all(s.binding["v"].id == "p1" for s in steps)       # the canonical representative
    after, outcome = unload.apply(next(s for s in steps if s.params["parcel"] == "p1"), state)
    assert "p2" in outcome.removed
    assert after.get("p1").has("holder.id") is False and after["p2"]["holder.index"] == 0
    # load never binds a held parcel
    load = h.operator("load")
    assert all(not s.binding["p"].has("holder.id") for s in load.ground(state))
