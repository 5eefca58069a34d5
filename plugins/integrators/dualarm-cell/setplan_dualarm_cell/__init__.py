"""Integrator plugin: the dual-arm screw-assembly cell.

The names every part of the cell shares, the discrete composition (cell.py) and the geometric
one (layout.py, operators_l2.py) alike, stand here and import nothing: the discrete part must
load where no geometry is installed, and no module of the cell imports another in a circle."""

CELL = "dualarm-cell"
ARM_NAMES = ("left", "right")
DEFAULT_ARMS = "panda,panda"     # the cell parameter arms: the models of the left and right station
