"""Holders nested in holders (item in crate on truck), inherited roles, several roles per
holder base, and what is not reformulated (with the reason)."""
from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from setplan_harmonizer import harmonize, translate_plan
from setplan_harmonizer.explain import explain_domain
from setplan_harmonizer.harmonize import translator_of
from setplan_harmonizer.translation import chain

from setplan import (
    ArrayOf,
    Composite,
    ConceptBase,
    Domain,
    Everything,
    FiniteSet,
    InputRole,
    Instance,
    Operator,
    OutputRole,
    State,
)
from setplan.planning import plan, validate_plan, validate_tree
from setplan.state import match_goal

from .domains import depot
from .test_wrapping import _check

SPOTS = st.sampled_from(["A1", "S1", "S2", "D"])


@st.composite
def depot_states(draw):
    """Free items, crates (on the ground or on the truck) holding items, one truck."""
    n = draw(st.integers(0, 4))
    items = [Instance("Item", f"i{k}", {"stage": draw(st.integers(0, 2)), "at": draw(SPOTS)})
             for k in range(n)]
    crates, free_crates, k = [], [], 0
    for c in range(draw(st.integers(0, 2))):
        take = draw(st.integers(0, min(2, n - k)))
        inside = tuple(i.with_roles(at="in-crate") for i in items[k:k + take])
        k += take
        crate = Instance("Crate", f"c{c}", {"at": draw(SPOTS), "items": inside})
        (crates if draw(st.booleans()) else free_crates).append(crate)
    load = tuple(c.with_roles(at="on-truck") for c in crates)
    truck = Instance("Truck", "t1", {"at": draw(SPOTS), "route": "A1", "capacity": 2, "load": load})
    return State(items[k:] + free_crates + [truck])


@settings(max_examples=150, deadline=None)
@given(depot_states())
def test_nested_round_trip_and_inherited_roles(state):
    tr = translator_of(harmonize(depot.domain(2, "shared")))
    fwd = tr.forward_state(state)
    assert tr.back_state(fwd) == state
    assert tr.forward_state(tr.back_state(fwd)) == fwd
    truck = state["t1"]
    for inst in fwd:
        links = chain(inst)
        if len(links) == 2 and not inst.empty:         # an item in a crate on the truck
            assert [b for _, b, _, _ in links] == ["Crate", "Truck"]
            assert inst["at"] == truck["at"]           # inherited through the whole chain
            assert inst["holder.own"] == (("at", "in-crate"),)


@settings(max_examples=120, deadline=None)
@given(depot_states())
def test_nested_wrapped_operators_match_originals(state):
    _check(depot.domain(2, "shared"), state)


def test_nested_plans_are_short_and_valid():
    for items, layout in ((1, "routes"), (2, "routes"), (2, "shared"), (3, "shared")):
        d = depot.domain(items, layout)
        h = harmonize(d)
        assert h.validate() == []
        result = plan(h, algorithm="astar")
        assert result.success, result.reason
        refs = translate_plan(result.plan)
        report = validate_plan(d, refs)
        assert report.valid, report.problem
        tree = validate_tree(result)
        assert tree.valid, (items, layout, tree.problem)
        if layout == "routes":
            assert result.plan_length == 9 * items      # 9: the shortest flat plan per item
    original = plan(depot.domain(1), algorithm="astar")
    assert original.success and original.plan_length == 25 and validate_tree(original).valid


def test_a_goal_on_an_inherited_role_holds_while_nested():
    h = harmonize(depot.domain(1))
    tr = translator_of(h)
    item = Instance("Item", "i1", {"stage": 2, "at": "in-crate"})
    crate = Instance("Crate", "c1", {"at": "on-truck", "items": (item,)})
    world = State([Instance("Truck", "t1", {"at": "D", "route": "A1", "capacity": 1, "load": (crate,)})])
    fwd = tr.forward_state(world)
    at_d = Composite("Item", {"at": FiniteSet("Symbol", ["D"])}, ids={"i1"})
    assert match_goal(fwd, [at_d])                     # an intermediate goal: met while nested
    assert not h.goal_holds(fwd)                        # the overall goal stays firm
    assert not match_goal(fwd, h.goal)                  # and reads so in the harmonized domain
    free = tr.forward_state(State([item.with_roles(at="D"), crate.with_roles(items=(), at="D"),
                                   Instance("Truck", "t1", {"at": "D", "route": "A1", "capacity": 1,
                                                            "load": ()})]))
    assert h.goal_holds(free) and match_goal(free, h.goal)


def test_explain_names_chain_inheritance_and_skips():
    text = explain_domain(harmonize(depot.domain(2, "shared")))
    for needle in ("holder chain: Truck.load -> Crate.items -> Item",
                   "reformulated: Truck.load (array) -> instances of Crate (itself reformulated into Item)",
                   "elements inherit at from the holder", "∅ extension: base Item"):
        assert needle in text, needle


# ---------------------------------------------------------------- several roles, conflicts
P = Composite("P", {"at": Everything("Symbol")})
Q = Composite("Q", {"at": Everything("Symbol")})
CART = Composite("Cart", {"at": Everything("Symbol"), "front": ArrayOf(P, 0, 1, inherits=("at",)),
                          "back": ArrayOf(P, 0, 1, inherits=("at",))})
MIXED = Composite("Cart", {"at": Everything("Symbol"), "front": ArrayOf(P, 0, 1),
                           "back": ArrayOf(P, 0, 1), "side": ArrayOf(Q, 0, 1)})


def _cart_domain(cart: Composite, goal) -> Domain:
    def load(b, ctx):
        slot = ctx.params["slot"]
        return {"c": b["c"].with_roles(**{slot: (b["p"].with_roles(at="aboard"),)})}

    def unload(b, ctx):
        slot = ctx.params["slot"]
        c = b["c"]
        return {"c": c.with_roles(**{slot: ()}), "p": c[slot][0].with_roles(at=c["at"])}

    def drive(b, ctx):
        return {"c": b["c"].with_roles(at=ctx.params["to"])}

    ops = [
        Operator("load", "L1", (InputRole("c", cart), InputRole("p", P)), (OutputRole("c", cart),), load,
                 precondition=lambda b, s: b["p"]["at"] == b["c"]["at"],
                 parameters=lambda b, s: [{"slot": r} for r in ("front", "back") if b["c"][r] == ()]),
        Operator("unload", "L1", (InputRole("c", cart),), (OutputRole("c", cart), OutputRole("p", P)),
                 unload, parameters=lambda b, s: [{"slot": r} for r in ("front", "back") if b["c"][r]]),
        Operator("drive", "L1", (InputRole("c", cart),), (OutputRole("c", cart),), drive,
                 parameters=lambda b, s: [{"to": x} for x in ("A", "B") if x != b["c"]["at"]]),
    ]
    roles = {"at": "A", "front": (), "back": ()}
    if "side" in cart.roles:
        roles["side"] = ()
    initial = State([Instance("P", "p1", {"at": "A"}), Instance("P", "p2", {"at": "A"}),
                     Instance("Cart", "k", roles)])
    return Domain("cart", {b: ConceptBase(b) for b in ("P", "Q", "Cart")}, ["L1"], ops, initial, goal)


def _at_b(pid):
    return Composite("P", {"at": FiniteSet("Symbol", ["B"])}, ids={pid})


def test_two_roles_of_one_holder_base_are_reformulated_together():
    d = _cart_domain(CART, [_at_b("p1"), _at_b("p2")])
    h = harmonize(d)
    refs = h.notes["harmonizer"]["reformulations"]
    assert sorted(r["role"] for r in refs) == ["back", "front"]
    tr = translator_of(h)
    world = State([Instance("Cart", "k", {"at": "B", "front": (Instance("P", "p1", {"at": "aboard"}),),
                                          "back": ()}), Instance("P", "p2", {"at": "A"})])
    fwd = tr.forward_state(world)
    assert fwd["p1"]["at"] == "B" and fwd["∅.k.back"].empty
    assert tr.back_state(fwd) == world
    result = plan(h, algorithm="astar")
    assert result.success
    report = validate_plan(d, translate_plan(result.plan))
    assert report.valid, report.problem


def test_roles_ending_in_another_goal_base_are_skipped_with_the_reason():
    d = _cart_domain(MIXED, [_at_b("p1"), Composite("Q", {"at": FiniteSet("Symbol", ["B"])})])
    rep = harmonize(d).notes["harmonizer"]
    assert sorted(r["role"] for r in rep["reformulations"]) == ["back", "front"]
    skipped = [s for s in rep["skipped"] if s["role"] == "side"]
    assert skipped and "a holder is read in one base" in skipped[0]["reason"]


def test_a_cycle_of_holders_is_skipped_with_the_reason():
    a = Composite("A", {"inner": ArrayOf(Everything("B"), 0, 1), "goods": ArrayOf(Everything("G"), 0, 1)})
    b = Composite("B", {"inner": ArrayOf(Everything("A"), 0, 1), "goods": ArrayOf(Everything("G"), 0, 1)})
    op = Operator("noop", "L1", (InputRole("a", a), InputRole("b", b)), (OutputRole("a", a),),
                  lambda bind, ctx: {"a": bind["a"]})
    d = Domain("cycle", {x: ConceptBase(x) for x in "ABG"}, ["L1"], [op],
               State([Instance("G", "g", {})]), [Composite("G", ids={"g"})])
    rep = harmonize(d).notes["harmonizer"]
    holders = {(r["holder_base"], r["role"]) for r in rep["reformulations"]}
    assert ("A", "goods") in holders and ("B", "goods") in holders
    assert any("cycle" in s["reason"] for s in rep["skipped"])
    assert not (("A", "inner") in holders and ("B", "inner") in holders)


def test_tree_check_rejects_a_network_that_reads_another_element():
    import copy
    h = harmonize(depot.domain(2, "shared"))
    result = plan(h, algorithm="astar")
    assert validate_tree(result).valid
    node = next(n for n in result.tree if any(c.step is not None and c.step.operator.name == "pack"
                                              for c in n.children))
    k, child = next((k, c) for k, c in enumerate(node.children) if c.step.operator.name == "pack")
    mine = child.inputs["i"].id
    other = next(i for i in h.initial.of_base("Item") if i.id != mine and not i.empty)
    tampered_child = copy.copy(child)
    tampered_child.inputs = dict(child.inputs, i=other)
    tampered = copy.copy(node)
    tampered.children = node.children[:k] + [tampered_child] + node.children[k + 1:]
    bad = copy.copy(result)
    bad.tree = [tampered if n is node else n for n in result.tree]
    report = validate_tree(bad)
    assert not report.valid and "condition 1" in report.problem and other.id in report.problem


def test_the_held_depth_heuristic_is_registered_and_plans_as_short():
    h = harmonize(depot.domain(2))
    assert "held-depth" in h.heuristics
    result = plan(h, algorithm="astar", heuristic="held-depth")
    assert result.success and result.plan_length == 18
    assert validate_plan(depot.domain(2), translate_plan(result.plan)).valid and validate_tree(result).valid
