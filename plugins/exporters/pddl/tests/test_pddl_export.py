"""The PDDL export: STRIPS, names from the model, and exact on every reachable state.

Exactness is checked against the model itself: in every state the model can reach (small N),
the PDDL actions whose preconditions hold are exactly the model's applicable steps (one ground
action per step), each action's effect gives the facts of the model's successor, and the goal
facts hold exactly where the model's goal holds. So no precondition of the model (nor of the
rules folded into it) is missing, and the harmonized export is the harmonized domain.
"""
import dataclasses
import re

import pytest
from pddl import parse_domain, parse_problem
from setplan_pddl import ExportError, build
from setplan_pddl.strips import apply, ground

from setplan import Kernel
from setplan.operators import Operator


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


def compose(kernel, n, optimize, **params):
    return kernel.compose("box-assembly", levels=["L0", "L1"], screws=n, optimize=optimize, **params)


@pytest.mark.parametrize("optimize", [False, True])
@pytest.mark.parametrize("n", [1, 4])
def test_export_parses_is_strips_and_names_the_model(kernel, tmp_path, n, optimize):
    domain = compose(kernel, n, optimize)
    paths = kernel.exporter("pddl")(domain, "L1", tmp_path)
    text = paths[0].read_text()
    assert "(:requirements :strips :typing)" in text
    assert not any(k in text for k in ("(when", "(forall", "(exists", "(or ", "(= ", "(imply"))
    assert not any("(not" in line for line in text.splitlines() if ":precondition" in line)
    pddl_domain, pddl_problem = parse_domain(paths[0]), parse_problem(paths[1])
    ops = {op.name for op in domain.operators_at("L1")}
    actions = build(domain).names()["actions"]
    assert {a.name for a in pddl_domain.actions} == set(actions)
    assert {a["operator"] for a in actions.values()} == ops
    assert {"handover-from-top", "handover-from-bottom", "place-from-top", "place-from-bottom"} <= set(actions)
    # every object is a model identity or an integer, and the domain names no instance
    names = build(domain).names()["objects"]
    objects = {o.name for o in pddl_problem.objects}
    assert objects == set(names)
    model_ids = {i.id for i in domain.initial}
    assert model_ids <= set(names.values())
    tokens = set(re.findall(r"[^\s()]+", text))
    assert not tokens & {o for o, t in build(domain).objects.items() if t != "integer-base"}
    assert len(pddl_problem.goal.operands) >= n + 2


@pytest.mark.parametrize("optimize", [False, True])
def test_written_domain_is_the_schemas(kernel, tmp_path, optimize):
    """What planners read (the text, parsed by an independent parser) is what the exactness
    test below checks (the schemas)."""
    domain = compose(kernel, 2, optimize)
    export = build(domain)
    path = kernel.exporter("pddl")(domain, "L1", tmp_path)[0]
    back = {v: k for k, v in export.rename.items()}

    def atom(p):
        return (back.get(p.name, p.name),) + tuple(str(t) for t in p.terms)

    parsed = {a.name: a for a in parse_domain(path).actions}
    assert set(parsed) == {s.name for s in export.schemas}
    for s in export.schemas:
        a = parsed[s.name]
        assert [(str(v), sorted(v.type_tags)) for v in a.parameters] == \
            [(v, [export.types[b]]) for v, b in s.params]
        assert {atom(p) for p in a.precondition.operands} == set(s.pre)
        assert {atom(e.argument) for e in a.effect.operands if type(e).__name__ == "Not"} == set(s.delete)
        assert {atom(e) for e in a.effect.operands if type(e).__name__ != "Not"} == set(s.add)


def test_optimized_export_is_the_harmonized_domain(kernel, tmp_path):
    paths = {}
    for optimize in (False, True):
        paths[optimize] = kernel.exporter("pddl")(compose(kernel, 2, optimize), "L1", tmp_path / str(optimize))
    assert paths[False][0].read_text() != paths[True][0].read_text()
    assert paths[False][1].read_text() != paths[True][1].read_text()
    harmonized = build(compose(kernel, 2, True))
    # free arms are ∅ elements, held objects stand for their arms
    assert {"empty-left-holds", "empty-right-holds"} <= set(harmonized.objects)
    pick = next(s for s in harmonized.schemas if s.name == "pick")
    assert [b for _, _, b in pick.roles] == ["Object", "Object"]
    assert build(compose(kernel, 2, False)).representation == "original"


def _reachable(domain, limit=5000):
    ops = domain.operators_at("L1")
    seen, todo = {domain.initial}, [domain.initial]
    while todo:
        state = todo.pop()
        steps = [st for op in ops for st in op.ground(state)]
        yield state, steps
        for st in steps:
            nxt, _ = st.operator.apply(st, state)
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
        assert len(seen) < limit


@pytest.mark.parametrize("optimize", [False, True])
@pytest.mark.parametrize(("n", "shortcuts"), [(1, False), (2, False), (1, True)])
def test_export_is_exact_on_every_reachable_state(kernel, n, shortcuts, optimize):
    domain = compose(kernel, n, optimize, l1_shortcuts=shortcuts)
    export = build(domain)
    ids, goal, count = export.model_ids, set(export.goal), 0
    for state, steps in _reachable(domain):
        count += 1
        facts = export.facts(state)
        pddl = {}
        for s in export.schemas:
            for b in ground(s, facts, {}, export.base_of):
                key = (s.operator, frozenset((r, ids[b[v]]) for r, v, _ in s.roles))
                assert key not in pddl, f"two ground actions for one step {key}"
                pddl[key] = (s, b)
        model = {(st.operator.name, frozenset((r, i.id) for r, i in st.binding.items())): st for st in steps}
        assert set(pddl) == set(model), (state, set(model) ^ set(pddl))
        assert domain.goal_holds(state) == (goal <= facts)
        for key, st in model.items():
            s, b = pddl[key]
            assert apply(s, facts, b) == export.facts(st.operator.apply(st, state)[0]), (s.name, state)
    assert count > 300


def test_exporter_refuses_what_it_cannot_translate(kernel, tmp_path):
    domain = compose(kernel, 1, False)
    with pytest.raises(ExportError, match="L1 of this cell, not 'L0'"):
        build(domain, "L0")
    teleport = Operator("teleport", "L1", (), (), lambda b, ctx: {}, origin="plugin 'x'")
    with pytest.raises(ExportError, match="'teleport' from plugin 'x' has no PDDL translation"):
        build(dataclasses.replace(domain, operators=domain.operators + [teleport]))
    ruled = []
    for op in domain.operators:
        if op.name == "place":
            op = dataclasses.replace(op)
            op.rules = ["never on Sundays"]
        ruled.append(op)
    with pytest.raises(ExportError, match="never on Sundays"):
        build(dataclasses.replace(domain, operators=ruled))
    harmonized = compose(kernel, 1, True)
    report = dict(harmonized.notes["harmonizer"], reformulations=[
        {"holder_base": "Tool", "role": "bit", "element_base": "Object"}])
    other = dataclasses.replace(harmonized, notes=dict(harmonized.notes, harmonizer=report))
    with pytest.raises(ExportError, match="written for .* export with --no-optimize"):
        build(other)
