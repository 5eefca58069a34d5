"""A refinement's frame: steps binding another instance of the abstract step's classes are
excluded; other classes, "no object" elements and instances made within are free."""
from __future__ import annotations

import random

from domains import courier

from setplan import Instance, State
from setplan.operators import Step
from setplan.planning.frame import ViewIndex, frame


def test_the_frame_keeps_a_refinement_on_its_own_instances():
    domain = courier(parcels=(("p1", "A", "B"), ("p2", "A", "C")))
    state = domain.initial
    deliver = domain.operator("deliver")
    pick = next(op for op in domain.operators_at("L1") if op.name == "pick")
    move = next(op for op in domain.operators_at("L1") if op.name == "move")
    allows = frame(Step(deliver, {"parcel": state["p1"]}), state)
    assert allows(Step(pick, {"robot": state["r1"], "parcel": state["p1"]}))
    assert not allows(Step(pick, {"robot": state["r1"], "parcel": state["p2"]}))     # another parcel
    assert allows(Step(move, {"robot": state["r1"]}, {"to": "B"}))                      # another class
    made = Instance("Parcel", "p9", {"at": "A"})                                      # made within
    assert allows(Step(pick, {"robot": state["r1"], "parcel": made}))
    nothing = Instance("Parcel", "∅.r1", {"at": "A"}, empty=True)
    assert allows(Step(pick, {"robot": state["r1"], "parcel": nothing}))


def test_a_holder_bound_through_its_element_is_seen_as_the_holder():
    domain = courier(parcels=(("p1", "A", "B"), ("p2", "A", "C")))
    state = domain.initial
    deliver = domain.operator("deliver")
    pick = next(op for op in domain.operators_at("L1") if op.name == "pick")
    # as a harmonized operator does: the robot role reads the robot the element stands for
    from dataclasses import replace
    viewed = replace(pick)
    viewed.binding_view = lambda role, inst: ("Robot", "r1", ()) if role == "robot" else (inst.base, inst.id, ())
    allows = frame(Step(deliver, {"parcel": state["p1"]}), state)
    assert allows(Step(viewed, {"robot": state["p2"], "parcel": state["p1"]}))


def _viewed_pool(rng: random.Random, n: int) -> list:
    """Parcels, some in a robot's hands (bound through them, the robot role reads the robot),
    some "no object" elements; ordered by id, as a grounder's pools are."""
    out = []
    for k in range(n):
        roles = {"at": rng.choice("AB")}
        if rng.random() < 0.4:
            roles["in"] = rng.choice(["r1", "r2", "r3"])
        out.append(Instance("Parcel", f"p{k:02d}", roles, empty=rng.random() < 0.2))
    return out


def _view(role, inst):
    if role == "robot" and inst.has("in"):
        return ("Robot", inst["in"], ())
    return (inst.base, inst.id, ())


def test_the_start_read_from_an_index_is_the_frame_applied_to_each_instance():
    from dataclasses import replace
    domain = courier(parcels=(("p1", "A", "B"), ("p2", "A", "C")))
    pick = replace(next(op for op in domain.operators_at("L1") if op.name == "pick"), binding_view=_view)
    deliver = domain.operator("deliver")
    rng = random.Random(5)
    for _ in range(60):
        pool = _viewed_pool(rng, rng.randint(0, 12))
        start = State(pool)
        for bound in ({"parcel": pool[0]} if pool else {},
                      {"parcel": rng.choice(pool)} if pool else {}):
            allows = frame(Step(deliver, bound), start)
            if allows is None:
                continue
            for role in ("robot", "parcel"):
                index = ViewIndex.build(pick, role, pool)
                assert allows.at_start(index) == [i for i in pool if allows.admits(pick, role, i)]


def test_an_index_derived_from_another_states_equals_one_built_whole():
    from dataclasses import replace
    domain = courier()
    pick = replace(next(op for op in domain.operators_at("L1") if op.name == "pick"), binding_view=_view)
    rng = random.Random(8)
    for _ in range(60):
        pool = _viewed_pool(rng, rng.randint(0, 12))
        index = ViewIndex.build(pick, "robot", pool)
        changed = {i.id for i in rng.sample(pool, min(len(pool), rng.randint(0, 3)))}
        changed |= {f"p{rng.randint(0, 15):02d}" for _ in range(rng.randint(0, 2))}
        fresh = {i.id: i for i in _viewed_pool(rng, 16) if i.id in changed}
        new = sorted([i for i in pool if i.id not in changed] + [fresh[c] for c in changed if c in fresh],
                     key=lambda i: i.id)
        derived = index.derived(pick, "robot", new, changed)
        whole = ViewIndex.build(pick, "robot", new)
        assert (derived.by_base, derived.by_key, derived.free) == (whole.by_base, whole.by_key, whole.free)
        assert (index.by_base, index.by_key, index.free) == (lambda w: (w.by_base, w.by_key, w.free))(
            ViewIndex.build(pick, "robot", pool))           # the index derived from is unchanged
