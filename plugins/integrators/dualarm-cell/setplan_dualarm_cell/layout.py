"""The cell's physical layout, shared by the geometric level (L2) and the simulation (L3).

One source of truth so that what L2 plans against is what SAPIEN simulates. World frame:
x points from the arms' bases towards the table, z up. Lengths in metres.
"""
from __future__ import annotations

from dataclasses import dataclass, field

ARM_NAMES = ("left", "right")
# Two Franka Panda arms 0.6 m apart, both facing +x (recipes 09/10 verified this layout).
ARM_BASE_XYZ = {"left": (0.0, 0.30, 0.0), "right": (0.0, -0.30, 0.0)}

TABLE_CENTER = (0.55, 0.0, 0.10)
TABLE_SIZE = (0.50, 0.90, 0.20)          # full side lengths; top at z = 0.20
TABLE_TOP = TABLE_CENTER[2] + TABLE_SIZE[2] / 2

BOX_SIZE = (0.10, 0.06, 0.05)            # grasped across its 6 cm (Panda opens 8 cm)
LID_SIZE = (0.10, 0.06, 0.012)
SCREWDRIVER_SIZE = (0.03, 0.03, 0.16)    # a bar: grasped across 3 cm, bit along its long axis
MAGAZINE_SIZE = (0.08, 0.16, 0.03)
SCREW_SIZE = (0.008, 0.008, 0.02)


@dataclass(frozen=True)
class NominalPlacement:
    """Nominal (noise-free) position and yaw of an object resting on the table."""

    xyz: tuple[float, float, float]
    yaw: float = 0.0


def _on_table(x: float, y: float, height: float, yaw: float = 0.0) -> NominalPlacement:
    return NominalPlacement((x, y, TABLE_TOP + height / 2), yaw)


NOMINAL = {
    "box": _on_table(0.45, 0.20, BOX_SIZE[2]),
    "lid": _on_table(0.50, -0.02, LID_SIZE[2]),
    "screwdriver": _on_table(0.40, -0.25, SCREWDRIVER_SIZE[0], 0.0),
    "magazine": _on_table(0.62, -0.22, MAGAZINE_SIZE[2]),
}

# Where the box is handed over and screwed, in the air between the arms.
HANDOVER_XYZ = (0.45, 0.0, 0.45)
SCREWING_XYZ = (0.45, 0.0, 0.42)
# The box sits upright after placement here (the "place" spot of the flow).
PLACE_XYZ = (0.45, 0.18, TABLE_TOP + BOX_SIZE[2] / 2)

DEFAULT_NOISE_M = 0.05


@dataclass(frozen=True)
class HoleLayout:
    """Hole positions on the lid's top face, in the box frame, for N screws (1..60)."""

    n: int
    positions: tuple[tuple[float, float, float], ...] = field(default=())

    @staticmethod
    def grid(n: int) -> "HoleLayout":
        """Up to 60 holes in a 10 x 6 grid over the lid (the paper adds virtual holes)."""
        if not 1 <= n <= 60:
            raise ValueError(f"screw count must be 1..60, got {n}")
        cols, rows = 10, 6
        dx, dy = LID_SIZE[0] / (cols + 1), LID_SIZE[1] / (rows + 1)
        top = BOX_SIZE[2] / 2 + LID_SIZE[2]
        pts = []
        order = sorted(((c, r) for c in range(cols) for r in range(rows)),
                       key=lambda cr: (abs(cr[0] - 4.5) + abs(cr[1] - 2.5), cr))
        for c, r in order[:n]:
            pts.append((-LID_SIZE[0] / 2 + dx * (c + 1), -LID_SIZE[1] / 2 + dy * (r + 1), top))
        return HoleLayout(n, tuple(pts))
