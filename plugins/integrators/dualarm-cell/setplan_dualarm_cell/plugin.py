"""Entry point of the dual-arm cell integrator plugin."""
from __future__ import annotations

import setplan

from .cell import FIXTURE, build_cell
from .operators_l2 import CELL
from .rules_l1 import l1_operators, register_rules


@setplan.hookimpl
def setplan_integrator_register(register) -> None:
    # the levels L0-L2 come from the geometry engine, L3 and the "sim" executor from the
    # simulation engine: the kernel takes each name from one plugin only
    for base in ("Object", "Manipulator", "Tool", "Sensor", FIXTURE):
        register.base(base)
    register.cell(CELL, build_cell, description="two Pandas, screwdriver, screw magazine, cameras", default=True)
    # the cell's own skill (assemble) and rules enter only the domains composed in this cell
    register_rules(register, CELL)
    for op in l1_operators():
        register.operator(op, cell=CELL)
    from setplan_geometry.twin import register_twins
    register_twins(register, l1_operators(), cell=CELL)
    try:
        from .pddl import export_pddl
    except ImportError:
        return
    register.exporter("pddl", export_pddl)
