"""Entry point of the fixture cell integrator plugin.

What it registers is only what is this cell's: the discrete levels it plans on, the cell,
its three skills with their geometric twins, and its rules, all scoped to its own domains
(cell=). L2, the geometric twins of the suppliers' skills and the "sim" executor come from
the engines.
"""
from __future__ import annotations

import setplan

from .cell import NAME, build_cell
from .skills import l1_operators, register_rules

# L0 and L1 as the dual-arm cell declares them: a level is a shared word, which the kernel
# keeps once where the cells declare it alike, so each cell declares the ladder it plans on
# and none depends on another being installed (the geometry engine adds only L2)
LEVELS = (("L0", "product-centric steps (designer)", {}),
          ("L1", "robot-centric skills: who holds what, grasps, localization", {}))


@setplan.hookimpl
def setplan_integrator_register(register) -> None:
    for order, (name, text, limits) in enumerate(LEVELS):
        register.level(name, order, text, **limits)
    for base in ("Object", "Manipulator", "Tool", "Sensor", "Fixture"):
        register.base(base)
    register.cell(NAME, build_cell, description="one Panda, a fixture holding the box from below, screwdriver, "
                                                "screw magazine, wrist camera")
    register_rules(register, NAME)
    for op in l1_operators():
        register.operator(op, cell=NAME)
    from setplan_geometry.twin import register_twins
    register_twins(register, l1_operators(), cell=NAME)
