"""Entry point of the screwdriver supplier plugin."""
from __future__ import annotations

import setplan

from .skills_l1 import (
    FIXTURE,
    MANIPULATOR,
    OBJECT,
    TOOL,
    l1_operators,
    screwdriver_instance,
)


@setplan.hookimpl
def setplan_supplier_register(register) -> None:
    for base in (MANIPULATOR, OBJECT, TOOL, FIXTURE):
        register.base(base)
    register.component("screwdriver", screwdriver_instance, description="remote-controlled screwdriver")
    for op in l1_operators():
        register.operator(op)
    try:
        from setplan_geometry.twin import register_twins
    except ImportError:         # no geometry engine installed: the discrete levels only
        return
    register_twins(register, l1_operators())
