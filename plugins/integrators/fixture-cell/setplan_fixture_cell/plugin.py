"""Entry point of the fixture cell integrator plugin.

What it registers is only what is this cell's: the cell, its three skills with their
geometric twins, and its rules, all scoped to its own domains (cell=). The levels, the
geometric twins of the suppliers' skills and the "sim" executor come from the engines.
"""
from __future__ import annotations

import setplan

from .cell import NAME, build_cell
from .skills import l1_operators, register_rules


@setplan.hookimpl
def setplan_integrator_register(register) -> None:
    for base in ("Object", "Manipulator", "Tool", "Sensor", "Fixture"):
        register.base(base)
    register.cell(NAME, build_cell, description="one Panda, a fixture holding the box from below, screwdriver, "
                                                "screw magazine, wrist camera")
    register_rules(register, NAME)
    for op in l1_operators():
        register.operator(op, cell=NAME)
    from setplan_geometry.twin import register_twins
    register_twins(register, l1_operators(), cell=NAME)
