"""Symmetry reduction over interchangeable instances (planning/symmetry.py): what counts as
interchangeable, and that the reduced search finds a plan iff the unreduced one does, of the
same optimal length (property test over small random domains, each search exhaustive)."""
from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from setplan import (
    BLACK_BOX,
    ArrayOf,
    Composite,
    Everything,
    FiniteSet,
    InputRole,
    Instance,
    Operator,
    OutputRole,
    State,
    match_goal,
)
from setplan.planning import Limits, search
from setplan.planning.search import Grounder
from setplan.planning.symmetry import Symmetry

ANY = Everything("Symbol")
TOKEN = Composite("Token", {"at": ANY, "color": ANY})
BOX = Composite("Box", {"at": ANY, "contents": ArrayOf(Composite("Token"))})


def _to(place: str):
    return FiniteSet("Symbol", [place])


def _others(binding, state):
    here = next(iter(binding.values()))["at"]
    return [{"to": p.id} for p in state.of_base("Place") if p.id != here]


def _move(binding, ctx):
    (role, inst), = binding.items()
    return {role: inst.with_roles(at=ctx.params["to"])}


def _room(capacity: int):
    def can_put(binding, state):
        box, token = binding["box"], binding["token"]
        return box["at"] == token["at"] and len(box["contents"]) < capacity
    return can_put


def _put(binding, ctx):
    box, token = binding["box"], binding["token"]
    return {"box": box.with_roles(contents=box["contents"] + (token,))}


def _inside(binding, state):
    return [{"token": t.id} for t in binding["box"]["contents"]]


def _take(binding, ctx):
    box = binding["box"]
    token = next(t for t in box["contents"] if t.id == ctx.params["token"])
    rest = tuple(t for t in box["contents"] if t.id != token.id)
    return {"box": box.with_roles(contents=rest), "token": token.with_roles(at=box["at"])}


def operators(capacity: int = 1, kind: str = "formula") -> list[Operator]:
    return [
        Operator("walk", "L1", (InputRole("token", TOKEN),), (OutputRole("token", TOKEN),), _move,
                 parameters=_others, kind=kind),
        Operator("carry", "L1", (InputRole("box", BOX),), (OutputRole("box", BOX),), _move, parameters=_others),
        Operator("put", "L1", (InputRole("box", BOX), InputRole("token", TOKEN)), (OutputRole("box", BOX),),
                 _put, precondition=_room(capacity)),
        Operator("take", "L1", (InputRole("box", BOX),), (OutputRole("box", BOX), OutputRole("token", TOKEN)),
                 _take, parameters=_inside),
    ]


def world(tokens: list[tuple[str, str]], boxes: list[str]) -> State:
    out = [Instance("Place", p) for p in ("A", "B", "C")]
    out += [Instance("Token", f"t{k}", {"at": at, "color": color}) for k, (at, color) in enumerate(tokens, 1)]
    out += [Instance("Box", f"b{k}", {"at": at, "contents": ()}) for k, at in enumerate(boxes, 1)]
    return State(out)


def solve(start, ops, goal, symmetry, algorithm="ucs", **kw):
    grounder = Grounder(symmetry)
    return search(start, ops, lambda s: match_goal(s, goal) is not None, lambda s: 0.0, algorithm,
                  Limits(max_expansions=200_000), grounder=grounder, goal=goal, **kw)


def at(ident: str, base: str, place: str) -> Composite:
    return Composite(base, {"at": _to(place)}, ids={ident})


# ---------------------------------------------------------------------- what is interchangeable
def test_interchangeable_boxes_are_bound_once():
    start = world([("A", "red")], ["A", "A", "A", "A"])
    goal = [at("t1", "Token", "C")]
    ops = operators()[1:]                         # the token travels in a box only
    full = solve(start, ops, goal, None)
    reduced = solve(start, ops, goal, Symmetry())
    assert full.found and reduced.found and len(full.steps) == len(reduced.steps) == 3
    assert reduced.expansions < full.expansions and reduced.generated < full.generated
    # the canonical member of the class is the first box by id
    used = {i.id for s in reduced.steps for i in s.step.binding.values() if i.base == "Box"}
    assert used <= {"b1"}


def test_the_first_binding_is_kept_so_the_plan_stays_the_same():
    start = world([("A", "red"), ("A", "red")], ["A", "A", "A"])
    goal = [at("t1", "Token", "B"), at("t2", "Token", "B")]
    full = solve(start, operators()[1:], goal, None, "astar")
    reduced = solve(start, operators()[1:], goal, Symmetry(), "astar")
    assert full.found
    assert [s.step.label() for s in full.steps] == [s.step.label() for s in reduced.steps]


LOOK = Operator("look", "L1", (InputRole("box", BOX),), (), lambda b, c: {})


def _pack_steps(start, goal, ops=()) -> set[str]:
    """The boxes a step on one box may bind in `start` under the reduction."""
    sym = Symmetry().for_search(start, [*operators(), *ops, LOOK], goal)
    return {s.binding["box"].id for s in Grounder().ground(LOOK, start, sym=sym)}


def test_named_instances_are_not_interchangeable():
    start = world([("A", "red")], ["A", "A", "A"])
    assert _pack_steps(start, [at("t1", "Token", "C")]) == {"b1"}
    # named by the goal: b2 keeps its own binding, b1 and b3 stay interchangeable
    assert _pack_steps(start, [at("t1", "Token", "C"), at("b2", "Box", "C")]) == {"b1", "b2"}


def test_an_operator_that_spells_an_id_keeps_it_apart():
    start = world([("A", "red")], ["A", "A", "A"])

    def not_b3(binding, state):
        return binding["box"].id != "b3"
    avoid = Operator("avoid", "L1", (InputRole("box", BOX),), (), lambda b, c: {}, precondition=not_b3)
    assert _pack_steps(start, [at("t1", "Token", "C")], [avoid]) == {"b1", "b3"}


def test_a_mentioned_instance_is_not_interchangeable():
    start = State(list(world([("A", "red")], ["A", "A"])) + [Instance("Label", "l1", {"on": "b1"})])
    assert _pack_steps(start, [at("t1", "Token", "C")]) == {"b1", "b2"}


def test_an_opaque_value_switches_the_reduction_off():
    start = State(list(world([("A", "red")], ["A", "A"])) + [Instance("World", "w", {"model": object()})])
    assert _pack_steps(start, [at("t1", "Token", "C")]) == {"b1", "b2"}


def test_different_roles_are_not_interchangeable():
    goal = [at("t1", "Token", "C")]
    assert _pack_steps(world([("A", "red")], ["A", "B", "A"]), goal) == {"b1", "b2"}
    assert _pack_steps(world([("A", "red")], ["A", "B", "B"]), goal) == {"b1", "b2"}


def test_a_black_box_operator_is_not_reduced():
    start = world([("A", "red")], ["A", "A"])
    ops = operators(kind=BLACK_BOX)
    assert Symmetry().for_search(start, ops, [at("t1", "Token", "C")]) is None


def test_declared_identity_roles_are_swapped_with_the_ids():
    slots = [Instance("Slot", f"s{k}", {"owner": f"o{k}", "at": "A"}) for k in (1, 2, 3)]
    start = State([Instance("Place", "A"), *slots])
    take = Operator("use", "L1", (InputRole("slot", Composite("Slot", {"at": ANY})),), (), lambda b, c: {})
    goal = [Composite("Slot", {"at": _to("B")}, ids={"s9"})]

    def bound(symmetry):
        sym = symmetry.for_search(start, [take], goal)
        return {s.binding["slot"].id for s in Grounder().ground(take, start, sym=sym)}
    assert bound(Symmetry()) == {"s1", "s2", "s3"}              # owner differs: not equal roles
    assert bound(Symmetry(identity_roles=("owner",))) == {"s1"}


def test_two_roles_of_one_class_keep_one_binding_per_orbit():
    start = world([], ["A", "A", "A"])
    pair = Operator("pair", "L1", (InputRole("x", BOX), InputRole("y", BOX)), (), lambda b, c: {})
    sym = Symmetry().for_search(start, [pair], [at("t9", "Token", "C")])
    steps = list(Grounder().ground(pair, start, sym=sym))
    assert [(s.binding["x"].id, s.binding["y"].id) for s in steps] == [("b1", "b2")]


# ---------------------------------------------------------------------- completeness
PLACES = st.sampled_from(["A", "B", "C"])


@st.composite
def problems(draw):
    # few distinct places and colors: twins are common (unnamed tokens, boxes side by side)
    tokens = draw(st.lists(st.tuples(st.sampled_from(["A", "B"]), st.sampled_from(["red", "red", "blue"])),
                           min_size=1, max_size=3))
    boxes = draw(st.lists(st.sampled_from(["A", "A", "B"]), min_size=0, max_size=3))
    capacity = draw(st.integers(1, 2))
    walk = draw(st.booleans())                    # tokens may walk, else only boxes carry them
    goal = []
    for k in draw(st.lists(st.integers(1, len(tokens)), min_size=1, max_size=1 + (len(tokens) > 2), unique=True)):
        goal.append(at(f"t{k}", "Token", draw(PLACES)))
    if boxes and draw(st.booleans()):
        goal.append(at(f"b{draw(st.integers(1, len(boxes)))}", "Box", draw(PLACES)))
    if draw(st.integers(0, 7)) == 0:              # sometimes a goal no state meets
        goal.append(Composite("Token", {"color": _to("green")}, ids={"t1"}))
    ops = operators(capacity)
    if not walk:
        ops = ops[1:]
    return world(tokens, boxes), ops, goal


@settings(max_examples=150, deadline=None)
@given(problems())
def test_the_reduced_search_finds_a_plan_iff_the_full_one_does(problem):
    start, ops, goal = problem
    full = solve(start, ops, goal, None)
    reduced = solve(start, ops, goal, Symmetry())
    assert full.status in ("found", "exhausted")
    assert reduced.status == full.status
    assert reduced.expansions <= full.expansions
    if full.found:
        assert len(reduced.steps) == len(full.steps)          # uniform cost: both shortest
        state = start
        for s in reduced.steps:                                # the plan replays to the goal
            state, _ = s.step.operator.apply(s.step, state)
        assert match_goal(state, goal) is not None
