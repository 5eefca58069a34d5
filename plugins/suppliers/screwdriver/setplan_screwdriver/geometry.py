"""The screwdriver's geometric skills, done with the geometry engine (setplan_geometry).

What the supplier knows: the bit tip is the bar's bottom end; the magnetic bit picks a screw
up from ENGAGE_GAP above its head; a screw is started CLEARANCE above its hole and driven in
along the hole's axis by its own length. Where the workpiece is held is the cell's business.
"""
from __future__ import annotations

from collections import Counter

import numpy as np
from setplan_geometry.engine import GeoEngine
from setplan_geometry.se3 import T_from_pose, make_T
from setplan_geometry.state import GeoState, SkillResult

TOOL = "screwdriver"
# The bit stops this far above the screw head (the magnetic bit lifts the screw): with the tip
# exactly on the head the padded 3 cm bar and the padded magazine would touch (the head stands
# 1 cm out, both paddings take 5 mm), and whether fcl calls that contact is rounding luck.
ENGAGE_GAP = 0.002
CLEARANCE = 0.03       # m: screw tip above the hole before inserting


def bit_tip(engine: GeoEngine, tool: str = TOOL) -> np.ndarray:
    """The bit tip (the bar's bottom-end centre) in the screwdriver's frame."""
    return make_T(None, (0.0, 0.0, -engine.world.objects[tool].size[2] / 2))


def pick_screw(engine: GeoEngine, s: GeoState, arm: str, screw: str, tool: str = TOOL) -> SkillResult:
    """approach (above the screw), engage (bit tip down onto the head), lift (screw on the bit)."""
    return engine.engage(s, arm, tool, screw, bit_tip(engine, tool), gap=ENGAGE_GAP)


def drive_screw(engine: GeoEngine, s: GeoState, driver: str, screw: str, piece: str, hole_xyz,
                before=(), why: Counter | None = None, tool: str = TOOL) -> SkillResult | None:
    """Drive the screw on the bit into the hole at `hole_xyz` (piece frame, axis +z) of the
    workpiece as it stands in `s` (after the motions `before`, e.g. a holder presenting it).
    None (reasons counted in `why`) when no transfer, insertion or retreat is found."""
    why = why if why is not None else Counter()
    h = s.held.get(driver)
    if not h or h[0] != tool or s.attached.get(screw, ("",))[0] != tool:
        why[f"{driver} must hold the {tool} with {screw} on the bit"] += 1
        return None
    children = s.children(piece)
    contact = [(screw, piece), (tool, piece), (tool, screw)] + [(screw, c) for c in children] + \
        [(tool, c) for c in children]
    T_rel = make_T(None, hole_xyz)
    T_hole = T_from_pose(s.object_pose[piece]) @ T_rel
    depth = engine.world.objects[screw].size[2]
    return engine.insert(s, driver, screw, piece, T_hole, depth, CLEARANCE, contact, before, why, T_rel)
