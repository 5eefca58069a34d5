"""A tiny supplier plugin: one concept base, one concept, one operator on level "L1"."""
import setplan
from setplan import Composite, FiniteSet, InputRole, Operator, OutputRole

LAMP = Composite("Lamp", name="Lamp")
LIT = Composite("Lamp", {"on": FiniteSet("Bool", [True])}, name="lit lamp")


def _switch_on(binding, ctx):
    return {"lamp": binding["lamp"].with_roles(on=True)}


@setplan.hookimpl
def setplan_supplier_register(register):
    register.base("Lamp", "lamps that can be switched")
    register.concept("lit-lamp", LIT)
    register.operator(Operator("switch-on", "L1", (InputRole("lamp", LAMP),),
                               (OutputRole("lamp", LIT),), _switch_on))


@setplan.hookimpl
def setplan_integrator_register(register):
    register.level("L1", 1, "the example's only level")
