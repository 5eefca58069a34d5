"""Entry point of the dual-arm cell integrator plugin.

The discrete part (L0-L1: the cell, its skill, its rules) needs only the kernel and the
suppliers' discrete models. What needs more registers only where its extra is installed:
the geometric twins of L2 with `setplan-dualarm-cell[geometry]` (setplan-geometry), the PDDL
schemas with `[pddl]` (setplan-pddl); the simulation (L3, the "sim" executor) is the
simulation engine's, which reaches this cell's scene through its L2 world (geo_ops, sim.py).
"""
from __future__ import annotations

import importlib.util

import setplan

from . import CELL
from .cell import FIXTURE, build_cell
from .rules_l1 import l1_operators, register_rules

# The discrete levels are this cell's: its composition (cell.py) and rules (rules_l1.py) are
# what L0 and L1 plan on, and they must exist where no geometry is installed, so the geometry
# engine, which registered the whole ladder before, adds only L2 (and the simulation engine
# L3). A level is a shared word: the kernel keeps one where plugins declare it alike, so the
# fixture cell declares the same two. Names, orders, descriptions and limits are those the
# plans were made with.
LEVELS = (("L0", "product-centric steps (designer)", {}),
          ("L1", "robot-centric skills: who holds what, grasps, localization", {}))


def installed(module: str) -> bool:
    """Whether an optional distribution's package is importable (without importing it)."""
    return importlib.util.find_spec(module) is not None


@setplan.hookimpl
def setplan_integrator_register(register) -> None:
    for order, (name, text, limits) in enumerate(LEVELS):
        register.level(name, order, text, **limits)
    for base in ("Object", "Manipulator", "Tool", "Sensor", FIXTURE):
        register.base(base)
    register.cell(CELL, build_cell, description="two Pandas, screwdriver, screw magazine, cameras", default=True)
    # the cell's own skill (assemble) and rules enter only the domains composed in this cell
    register_rules(register, CELL)
    for op in l1_operators():
        register.operator(op, cell=CELL)
    if installed("setplan_geometry"):           # the [geometry] extra: L2
        from setplan_geometry.twin import register_twins
        register_twins(register, l1_operators(), cell=CELL)
    if installed("setplan_sim"):                # the fault name this cell's users know (--fault lose-screw)
        from setplan_sim.fault_kinds import alias
        alias("lose-screw", "lose-part")        # the screw falls off the bit before insertion
    if installed("setplan_pddl"):               # the [pddl] extra: the exporter reads these schemas
        from setplan_pddl import SERVICE

        from .pddl_schemas import cell_schemas
        register.service(SERVICE.format(cell=CELL), cell_schemas)
