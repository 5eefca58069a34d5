"""Where things stand in the fixture cell. World frame: x from the arm's base towards the
table, z up; lengths in metres. One arm at the origin (the cell's `arm` parameter, a Panda
by default); a pedestal fixture on the table holds the box from below (its top is the box's
seat); the lid, the screwdriver and the magazine stand around it. The geometric level and
the simulation read only this module."""
from __future__ import annotations

from setplan_geometry.layouts import centred_grid, face_grid

ARM = "arm"
ARM_MODEL = "panda"          # the default arm (the cell parameter arm)
TABLE_CENTER, TABLE_SIZE = (0.55, 0.0, 0.10), (0.50, 0.90, 0.20)
TABLE_TOP = TABLE_CENTER[2] + TABLE_SIZE[2] / 2
FIXTURE_XY, FIXTURE_SIZE = (0.38, 0.30), (0.07, 0.05, 0.06)     # narrower than the box: fingers fit
FIXTURE_TOP = TABLE_TOP + FIXTURE_SIZE[2]
TOOLS = {"screwdriver": (0.03, 0.03, 0.16), "magazine": (0.08, 0.16, 0.03)}
# (x, y, yaw) of the loose things on the table; the box goes back to its start when released
START = {"box": (0.45, -0.10, 0.0), "lid": (0.50, -0.32, 0.0), "screwdriver": (0.40, 0.08, 0.0),
         "magazine": (0.62, -0.02, 0.0)}
SCREW_PITCH = 0.03
NOISE_M = 0.05


def screw_slots(n: int, sizes) -> list[tuple[float, float, float]]:
    """Screw centres in the magazine frame (2 columns, more columns past 10 screws), each
    standing 1 cm deep - for the geometric level and the simulation alike."""
    z = sizes["magazine"][2] / 2 + sizes["screw"][2] / 2 - 0.01
    return [(*xy, z) for xy in centred_grid(n, SCREW_PITCH, 2 if n <= 10 else -(-n // 10))]


def holes(n: int, sizes) -> list[tuple[float, float, float]]:
    """Hole centres on the lid's top face in the box frame (the nearest the centre first)."""
    return face_grid(n, sizes["lid"][:2], sizes["box"][2] / 2 + sizes["lid"][2], 10, 6)
