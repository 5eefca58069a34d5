"""Integrators' rules on other parties' operators: folded in per level, and they stack."""
import setplan
from setplan import Composite, ConceptBase, FiniteSet, InputRole, Instance, Kernel, Operator, OutputRole, ProductModel


def _flip(b, ctx):
    return {"lamp": b["lamp"].with_roles(on=not b["lamp"]["on"])}


LAMP = Composite("Lamp", {})
SWITCH = [Operator("switch", level, [InputRole("lamp", LAMP)], [OutputRole("lamp", LAMP)], _flip)
          for level in ("L0", "L1")]


class Supplier:
    @setplan.hookimpl
    def setplan_supplier_register(register):
        register.base(ConceptBase("Lamp"))
        for op in SWITCH:
            register.operator(op)


class Designer:
    @setplan.hookimpl
    def setplan_designer_register(register):
        register.product("lamp", lambda **_: ProductModel(
            "lamp", (Instance("Lamp", "l1", {"on": False, "powered": False}),),
            (Composite("Lamp", {"on": FiniteSet("Bool", [True])}),)))


def _integrator(description, level=None, allow=True, levels=True):
    class Integrator:
        @setplan.hookimpl
        def setplan_integrator_register(register):
            if levels:
                register.level("L0", 0)
                register.level("L1", 1)
            register.rule("switch", precondition=lambda b, s: allow, description=description, level=level)
    return Integrator


def test_rules_of_two_integrators_with_the_same_text_both_apply():
    kernel = Kernel.discover(allow=[], extra=[("supplier", Supplier), ("designer", Designer),
                                              ("cell-a", _integrator("power first")),
                                              ("cell-b", _integrator("power first", allow=False, levels=False))])
    assert not kernel.errors
    domain = kernel.compose("lamp")
    switch = domain.operators_at("L1")[0]
    assert len(switch.rules) == 2
    assert list(switch.ground(domain.initial)) == []          # cell-b forbids it


def test_a_rule_on_one_level_leaves_the_other_level_alone():
    kernel = Kernel.discover(allow=[], extra=[("supplier", Supplier), ("designer", Designer),
                                              ("cell", _integrator("never on L1", level="L1", allow=False))])
    domain = kernel.compose("lamp")
    assert list(domain.operators_at("L1")[0].ground(domain.initial)) == []
    assert len(list(domain.operators_at("L0")[0].ground(domain.initial))) == 1
