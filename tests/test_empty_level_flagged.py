"""A level a cell declares but no plugin gives operators is flagged when a domain over it is
composed (a kernel warning every command prints), not left for the search to fail on."""
from test_rules import Designer, Supplier

import setplan
from setplan import Kernel


class ThreeLevels:
    @setplan.hookimpl
    def setplan_integrator_register(register):
        register.level("L0", 0)
        register.level("L1", 1)
        register.level("L9", 2, "a level nobody fills")


def test_a_level_without_operators_is_a_kernel_warning():
    kernel = Kernel.discover(allow=[], extra=[("supplier", Supplier), ("designer", Designer), ("cell", ThreeLevels)])
    kernel.compose("lamp")
    assert any("level 'L9' has no operators" in w for w in kernel.warnings), kernel.warnings
    quiet = Kernel.discover(allow=[], extra=[("supplier", Supplier), ("designer", Designer), ("cell", ThreeLevels)])
    quiet.compose("lamp", levels=["L0", "L1"])
    assert not any("has no operators" in w for w in quiet.warnings)
