"""The cell's physical layout, shared by the geometric level (L2) and the simulation (L3).

One source of truth so that what L2 plans against is what SAPIEN simulates. World frame:
x points from the arms' bases towards the table, z up. Lengths in metres.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from setplan_geometry.layouts import centred_grid, face_grid
from setplan_geometry.layouts import part_sizes as sizes_from
from setplan_geometry.se3 import make_T

from . import ARM_NAMES, DEFAULT_ARMS  # noqa: F401  (L.DEFAULT_ARMS for L2/L3)

# Two arm stations 0.6 m apart, both facing +x (recipes 09/10 verified this layout with Pandas).
ARM_BASE_XYZ = {"left": (0.0, 0.30, 0.0), "right": (0.0, -0.30, 0.0)}

TABLE_CENTER = (0.55, 0.0, 0.10)
TABLE_SIZE = (0.50, 0.90, 0.20)          # full side lengths; top at z = 0.20
TABLE_TOP = TABLE_CENTER[2] + TABLE_SIZE[2] / 2

BOX_SIZE = (0.10, 0.06, 0.05)            # grasped across its 6 cm (Panda opens 8 cm)
LID_SIZE = (0.10, 0.06, 0.012)
SCREWDRIVER_SIZE = (0.03, 0.03, 0.16)    # a bar standing upright in its place; grasped from above
                                         # across 3 cm near its top, the bit tip is its bottom end
MAGAZINE_SIZE = (0.08, 0.16, 0.03)
SCREW_SIZE = (0.008, 0.008, 0.02)


@dataclass(frozen=True)
class NominalPlacement:
    """Nominal (noise-free) position and yaw of an object resting on the table."""

    xyz: tuple[float, float, float]
    yaw: float = 0.0


def _on_table(x: float, y: float, height: float, yaw: float = 0.0) -> NominalPlacement:
    return NominalPlacement((x, y, TABLE_TOP + height / 2), yaw)


MAGAZINE_SLOTS = 10     # screws the loose 8 x 16 cm magazine holds; more stand in a tray (below)
DEFAULT_SIZES = {"box": BOX_SIZE, "lid": LID_SIZE, "screw": SCREW_SIZE, "screwdriver": SCREWDRIVER_SIZE,
                 "magazine": MAGAZINE_SIZE}


def part_sizes(product=None) -> dict[str, tuple[float, float, float]]:
    """Full side lengths by part kind: the product model's where it declares them, else
    this cell's defaults (tools and fixtures are the cell's)."""
    return sizes_from(product, DEFAULT_SIZES)


TRAY_LID_Y = -0.10      # [m] the lid's y when the screws stand in a tray (see nominal)


def nominal(sizes: Mapping[str, tuple] = DEFAULT_SIZES, n_screws: int = 1) -> dict[str, NominalPlacement]:
    """Where the loose objects rest at the start (their heights from the sizes). With a tray
    (more than MAGAZINE_SLOTS screws) the lid lies 8 cm further to the right: the box is
    joined with it there and held above it while the driving arm takes the first screws,
    whose tray then reaches 12 cm closer to the middle than the small magazine."""
    lid_y = -0.02 if n_screws <= MAGAZINE_SLOTS else TRAY_LID_Y
    return {
        "box": _on_table(0.45, 0.20, sizes["box"][2]),
        "lid": _on_table(0.50, lid_y, sizes["lid"][2]),
        # screwdriver and magazine on the left arm's side (moved by L2 from (0.40, -0.25) and
        # (0.62, -0.22)): the left arm drives the screws while the right one holds the box from below
        "screwdriver": _on_table(0.40, 0.38, sizes["screwdriver"][2], 0.0),
        "magazine": _on_table(0.62, 0.28, sizes["magazine"][2]),
    }


NOMINAL = nominal()     # up to MAGAZINE_SLOTS screws

# Grasp modes of the box: "top" (tcp z down, from above: the box can be set down upright) and
# "bottom" (tcp z up, from below, lid free for the screwdriver: setting the box down upright
# would put the gripper between box and table, which IK and collision rule out at L2).
# Where the box is handed over and screwed, in the air between the arms. Heights raised by L2
# (from 0.45 / 0.42): a hand grasping the box from below (tool up) needs about 0.3 m of free
# space under the box, or the Panda's wrist (links 5-6) hits the table; the driver then tilts
# with the box (see setplan_dualarm_cell.geometry.skills.SCREW_TILTS_DEG) to keep the reach.
HANDOVER_XYZ = (0.45, 0.0, 0.55)
SCREWING_XYZ = (0.45, 0.0, 0.52)
# The box sits upright after placement here (the "place" spot of the flow).
PLACE_XY = (0.45, 0.18)
PLACE_XYZ = (*PLACE_XY, TABLE_TOP + BOX_SIZE[2] / 2)
SLOT_PITCH = 0.03       # [m] screws in the magazine: the padded 3 cm driver bar clears the next heads

DEFAULT_NOISE_M = 0.05


@dataclass(frozen=True)
class HoleLayout:
    """Hole positions on the lid's top face, in the box frame, for N screws (1..60)."""

    n: int
    positions: tuple[tuple[float, float, float], ...] = field(default=())

    @staticmethod
    def grid(n: int, box_size=BOX_SIZE, lid_size=LID_SIZE) -> HoleLayout:
        """Up to 60 holes in a 10 x 6 grid over the lid (the paper adds virtual holes)."""
        if not 1 <= n <= 60:
            raise ValueError(f"screw count must be 1..60, got {n}")
        return HoleLayout(n, tuple(face_grid(n, lid_size[:2], box_size[2] / 2 + lid_size[2], 10, 6)))


def screw_slots(n: int, sizes: Mapping[str, tuple] = DEFAULT_SIZES) -> list[tuple[float, float, float]]:
    """Screw centres in the magazine frame, each stuck 1 cm deep: THE layout, read by the
    geometric level and the simulation alike. 2 columns along the magazine's long side for up
    to 10 screws; more do not fit the 8 x 16 cm magazine at the 3 cm pitch, so the grid grows
    to ceil(n/10) columns of up to 10 rows around its centre (a larger tray at the same height)."""
    z = sizes["magazine"][2] / 2 + sizes["screw"][2] / 2 - 0.01
    return [(x, y, z) for x, y in centred_grid(n, SLOT_PITCH, _columns(n))]


def _columns(n: int) -> int:
    return 2 if n <= MAGAZINE_SLOTS else -(-n // MAGAZINE_SLOTS)


def magazine_size(n: int, sizes: Mapping[str, tuple] = DEFAULT_SIZES) -> tuple[float, float, float]:
    """The body the screws stand in: the 8 x 16 cm magazine up to MAGAZINE_SLOTS screws, else a
    tray as large as their grid (1.5 cm of rim around the outer screws), so that collision
    checks, the initial placement and the simulation all see the whole of it."""
    base = tuple(sizes["magazine"])
    if n <= MAGAZINE_SLOTS:
        return base
    cols = _columns(n)
    rows = -(-n // cols)
    return (max(base[0], (cols - 1) * SLOT_PITCH + 0.03), max(base[1], (rows - 1) * SLOT_PITCH + 0.03), base[2])


def loose(n: int) -> tuple[str, ...]:
    """The objects the initial noise displaces. The small magazine lies loose on the table; a
    tray for more than MAGAZINE_SLOTS screws is bolted at its nominal pose (a fixture: the
    move-fixture fault still moves it). Reachability decides this: with the box held from
    below for screwing, the driving arm reaches screws only from y = 0.13 m on, and a
    60-screw grid at the 3 cm pitch leaves no room for 5 cm of noise on the table
    (docs/results.md, "Executed runs")."""
    return ("box", "lid", "screwdriver") + (("magazine",) if n <= MAGAZINE_SLOTS else ())


def cell_sizes(n: int, sizes: Mapping[str, tuple] = DEFAULT_SIZES) -> dict[str, tuple[float, float, float]]:
    """`sizes` with the magazine as large as the screw grid it holds for n screws."""
    return {**dict(sizes), "magazine": magazine_size(n, sizes)}


# ------------------------------------------------------------ which arm stands where
# The cell's arms are a parameter (arms=LEFT,RIGHT, any installed arm models): each station
# mounts its model at the station's base, facing +x, raised where a model needs it to reach
# the table and the handover spot. The Panda (the showcase) stands on the floor plane. A UR5
# there cannot hold the box tool-down at the handover spot 0.55 m up and back off it (its
# shoulder is 0.24 m lower than the Panda's: the wrist would be 0.9 m from it, past its reach),
# so its base stands on a stand 0.2 m high, level with the table top (a static body of the
# collision world, the simulated cell and the viewer: stands()).
MOUNT_RAISE = {"ur5": 0.20}     # arm model -> [m] its base stands above the floor plane
STAND_XY = (0.20, 0.20)         # [m] the stand's footprint, centred under the arm's base


def station_arms(arm) -> dict:
    """{station: ArmSpec}: one spec for both stations, or one per station (left, right)."""
    specs = (arm,) * len(ARM_NAMES) if not isinstance(arm, (tuple, list)) else tuple(arm)
    if len(specs) != len(ARM_NAMES):
        raise ValueError(f"dualarm-cell mounts {len(ARM_NAMES)} arms ({', '.join(ARM_NAMES)}), got {len(specs)}")
    return dict(zip(ARM_NAMES, specs))


def arm_base(station: str, spec) -> np.ndarray:
    """The base pose of the arm `spec` at `station` (the layout's station base, raised as
    MOUNT_RAISE says for its model)."""
    x, y, z = ARM_BASE_XYZ[station]
    return make_T(None, (x, y, z + MOUNT_RAISE.get(spec.model, 0.0)))


def mounts(arm) -> list:
    """The cell's ArmMounts for `arm` (see station_arms)."""
    from setplan_geometry.arms import ArmMount
    return [ArmMount(a, spec, arm_base(a, spec)) for a, spec in station_arms(arm).items()]


def stands(arm) -> dict:
    """{name: (size, pose)} of the stands under the raised arms of `arm` (station_arms):
    "stand_<station>", a box from the floor to the arm's base."""
    out = {}
    for station, spec in station_arms(arm).items():
        h = MOUNT_RAISE.get(spec.model, 0.0)
        if h > 0:
            x, y, z = ARM_BASE_XYZ[station]
            out[f"stand_{station}"] = ((*STAND_XY, h), make_T(None, (x, y, z + h / 2)))
    return out
