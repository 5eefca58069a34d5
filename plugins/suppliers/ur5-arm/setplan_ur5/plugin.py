"""Entry point of the UR5 arm supplier plugin: the component and, with geometry, its arm model.

The UR5 is a manipulator like any other at L1: the cells compose it as an arm instance of
model "ur5", and the manipulator skills (pick, place, handover, ...) the arm suppliers share
apply to it. At L2 the engines take its declaration from the service `arm-model/ur5`.
"""
from __future__ import annotations

import setplan
from setplan import Instance

MODEL = "ur5"
MANIPULATOR = "Manipulator"


def arm_instance(name: str) -> Instance:
    return Instance(MANIPULATOR, name, {"model": MODEL, "holds": (), "grasp": None, "tool": ()})


@setplan.hookimpl
def setplan_supplier_register(register) -> None:
    register.base(MANIPULATOR, "robot arms with their grippers")
    register.component(MODEL, arm_instance, description="Universal Robots UR5, 6-DoF arm, parallel gripper")
    try:
        from setplan_geometry.arms import arm_service
    except ImportError:         # no geometry engine installed: the discrete levels only
        return
    register.service(arm_service(MODEL), arm_model)


def arm_model():
    """The UR5's ArmSpec (setplan_ur5.model), loaded when a cell first asks for it."""
    from .model import arm_model as spec
    return spec()
