"""Entry point of the Panda arm supplier plugin."""
from __future__ import annotations

import setplan

from .skills_l1 import MANIPULATOR, OBJECT, TOOL, arm_instance, l1_operators


@setplan.hookimpl
def setplan_supplier_register(register) -> None:
    register.base(MANIPULATOR, "robot arms with their grippers")
    register.base(OBJECT, "physical parts and workpieces")
    register.base(TOOL, "tools an arm can wield")
    register.component("franka-panda", arm_instance, description="7-DoF arm, two-finger gripper")
    for op in l1_operators():
        register.operator(op)
    try:
        from setplan_geometry.twin import register_twins
    except ImportError:         # no geometry engine installed: the discrete levels only
        return
    register_twins(register, l1_operators())
