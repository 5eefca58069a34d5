"""Entry point of the Panda arm supplier plugin."""
from __future__ import annotations

import setplan

from .skills_l1 import MANIPULATOR, MODEL, OBJECT, TOOL, arm_instance, l1_operators


@setplan.hookimpl
def setplan_supplier_register(register) -> None:
    register.base(MANIPULATOR, "robot arms with their grippers")
    register.base(OBJECT, "physical parts and workpieces")
    register.base(TOOL, "tools an arm can wield")
    register.component(MODEL, arm_instance, description="7-DoF arm, two-finger gripper")
    for op in l1_operators():
        register.operator(op)
    try:
        from setplan_geometry.arms import arm_service
        from setplan_geometry.twin import register_twins
    except ImportError:         # no geometry engine installed: the discrete levels only
        return
    register_twins(register, l1_operators())
    # the arm model for the engines, through the kernel (allow-list, -p no:, provenance)
    register.service(arm_service(MODEL), arm_model)


def arm_model():
    """The Panda's ArmSpec (setplan_panda.model), loaded when a cell first asks for it:
    pinocchio and placo load with it, which the discrete levels never need."""
    from .model import arm_model as spec
    return spec()
