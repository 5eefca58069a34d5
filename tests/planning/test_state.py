"""States made by `replaced` (what a search does per node) equal, hash and index like states
built whole; the grounder's remembered membership gives Operator.ground's steps."""
from __future__ import annotations

import random

from domains import courier

from setplan import Instance, State
from setplan.planning.search import Grounder
from setplan.state import nearest_ancestor


def _whole(state: State) -> State:
    return State(list(state))


def test_replaced_states_equal_hash_and_index_like_whole_ones():
    rng = random.Random(3)
    base = [Instance("A" if k % 3 else "B", f"x{k:02d}", {"v": k}) for k in range(12)]
    state = State(base)
    state.of_base("A")                                   # an index to derive from
    for _ in range(200):
        ids = state.ids()
        removed = rng.sample(ids, min(len(ids), rng.randint(0, 2)))
        added = [Instance(rng.choice("AB"), rng.choice(ids + [f"n{rng.randint(0, 20)}"]), {"v": rng.randint(0, 3)})
                 for _ in range(rng.randint(0, 2))]
        added = list({i.id: i for i in added}.values())
        child = state.replaced(removed, added)
        whole = _whole(child)
        assert child == whole and hash(child) == hash(whole)
        assert list(child) == list(whole) and child.ids() == whole.ids()
        for b in "AB":
            assert child.of_base(b) == whole.of_base(b)
        parent, changed = child.delta()
        assert parent is state and set(changed) >= set(removed) | {i.id for i in added}
        state = child if rng.random() < 0.8 else state


def test_an_untouched_base_shares_the_parents_tuple():
    state = State([Instance("A", "a"), Instance("B", "b")])
    a_tuple = state.of_base("A")
    child = state.replaced(["b"], [Instance("B", "b", {"v": 1})])
    assert child.of_base("A") is a_tuple and child.of_base("B") != state.of_base("B")


def test_grounder_yields_what_operator_ground_yields():
    domain = courier(parcels=(("p1", "A", "B"), ("p2", "B", "C")), robots=(("r1", "A"), ("r2", "B")))
    grounder = Grounder()
    state = domain.initial
    for _ in range(6):
        for op in domain.operators_at("L1"):
            mine = [(s.key()) for s in grounder.ground(op, state)]
            assert mine == [s.key() for s in op.ground(state)]
        op = domain.operators_at("L1")[0]
        step = next(iter(op.ground(state)))
        state, _ = op.apply(step, state)


def test_nearest_ancestor_finds_the_last_state_with_a_value_and_what_changed_since():
    root = State([Instance("A", "a"), Instance("A", "b")])
    s1 = root.replaced([], [Instance("A", "a", {"v": 1})])
    s2 = s1.replaced(["b"], [])
    s3 = s2.replaced([], [Instance("A", "c")])
    marked = {id(root): "root", id(s1): "s1"}
    value, changed, between = nearest_ancestor(s3, lambda t: marked.get(id(t)), 10)
    assert (value, changed, between) == ("s1", {"b", "c"}, [s3, s2])
    assert nearest_ancestor(s3, lambda t: marked.get(id(t)), 1) is None          # too much changed
    assert nearest_ancestor(s3, lambda t: marked.get(id(t)), 10, max_depth=1) is None
    assert nearest_ancestor(root, lambda t: "any", 10) is None                     # no ancestor


def test_a_pool_is_derived_from_the_nearest_state_that_has_one():
    domain = courier(parcels=tuple((f"p{k}", "A", "B") for k in range(6)), robots=(("r1", "A"), ("r2", "B")))
    move, pick = (next(op for op in domain.operators_at("L1") if op.name == n) for n in ("move", "pick"))
    grounder = Grounder()
    state = domain.initial
    rng = random.Random(4)
    for k in range(30):
        if k % 3 == 0:                        # pools only now and then: derived across states
            for op in domain.operators_at("L1"):
                assert [s.key() for s in grounder.ground(op, state)] == [s.key() for s in op.ground(state)]
            assert grounder.pool_at(pick.inputs[1].concept, state) is not None
        step = rng.choice(list(move.ground(state)) + list(pick.ground(state)))
        state, _ = step.operator.apply(step, state)
