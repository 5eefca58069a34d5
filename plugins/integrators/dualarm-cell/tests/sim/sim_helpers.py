"""Helpers the sim tests import by module name (not from `conftest`: several test folders
have a conftest, and `from conftest import ...` gets whichever pytest loaded last)."""
from setplan_dualarm_cell import layout as L


def nominal_priors():
    """What the planner knows before looking: the layout's nominal poses."""
    from setplan_sim.se3 import make_T, rot_z
    return {n: make_T(rot_z(p.yaw), p.xyz) for n, p in L.NOMINAL.items()}


def object_specs():
    from setplan_dualarm_cell.sim import LOOSE, OBJECT_COLOR
    from setplan_vision.localizer import ObjectSpec
    return [ObjectSpec(n, L.DEFAULT_SIZES[n], OBJECT_COLOR[n]) for n in LOOSE]
