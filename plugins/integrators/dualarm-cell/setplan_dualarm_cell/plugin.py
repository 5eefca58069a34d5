"""Entry point of the dual-arm cell integrator plugin."""
from __future__ import annotations

import setplan

from .cell import FIXTURE, build_cell
from .rules_l1 import l1_operators, register_rules


@setplan.hookimpl
def setplan_integrator_register(register) -> None:
    # the levels L0-L2 come from the geometry engine, L3 and the "sim" executor from the
    # simulation engine: the kernel takes each name from one plugin only
    for base in ("Object", "Manipulator", "Tool", "Sensor", FIXTURE):
        register.base(base)
    register.level("L3", 3, "execution in the simulated cell")     # moves to the simulation engine
    register.cell("dualarm-cell", build_cell, description="two Pandas, screwdriver, screw magazine, cameras")
    register_rules(register)
    register.executor("sim", lambda domain, **kw: __import__("setplan_dualarm_cell.executor_sim", fromlist=["SimExecutor"]).SimExecutor(domain, **kw))
    for op in l1_operators():
        register.operator(op)
    from setplan_geometry.twin import register_twins
    register_twins(register, l1_operators())
    try:
        from .pddl import export_pddl
    except ImportError:
        return
    register.exporter("pddl", export_pddl)
