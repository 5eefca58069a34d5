"""Entry point of the dual-arm cell integrator plugin."""
from __future__ import annotations

import setplan

from .cell import FIXTURE, build_cell
from .rules_l1 import l1_operators, register_rules


def l2_operators():
    """Geometric twins of every L1 skill of the components this cell uses."""
    from setplan_panda.skills_l1 import l1_operators as arm_skills
    from setplan_screwdriver.skills_l1 import l1_operators as driver_skills
    from setplan_vision.skills_l1 import l1_operators as vision_skills

    from .operators_l2 import geometric_twin
    return [geometric_twin(op) for op in arm_skills() + driver_skills() + vision_skills() + l1_operators()]

LEVELS = (("L0", "product-centric steps (designer)"),
          ("L1", "robot-centric skills: who holds what, grasps, localization"),
          ("L2", "geometry: joint configurations, grasps, collision-free motions"),
          ("L3", "execution in the simulated cell"))


@setplan.hookimpl
def setplan_integrator_register(register) -> None:
    for order, (name, text) in enumerate(LEVELS):
        # a geometric refinement of one L1 skill is that skill's twin; a short search bounds
        # how long the planner looks for alternatives before it backtracks on L1
        limits = {"max_expansions": 1, "max_depth": 1, "max_time_s": 60.0} if name == "L2" else {}
        register.level(name, order, text, **limits)
    for base in ("Object", "Manipulator", "Tool", "Sensor", FIXTURE):
        register.base(base)
    register.cell("dualarm-cell", build_cell, description="two Pandas, screwdriver, screw magazine, cameras")
    register_rules(register)
    register.executor("sim", lambda domain, **kw: __import__("setplan_dualarm_cell.executor_sim", fromlist=["SimExecutor"]).SimExecutor(domain, **kw))
    for op in l1_operators():
        register.operator(op)
    register.base("Geometry", "the cell's geometric world state (joint configurations, poses)")
    for op in l2_operators():
        register.operator(op)
    try:
        from .pddl import export_pddl
    except ImportError:
        return
    register.exporter("pddl", export_pddl)
