"""What a fault does to the simulated world: move, rotate, remove, detach, tip over, teleport,
shift a held object in the hand.

The world's side of a fault (faults.py decides when): it reads and sets the simulator's truth,
as the world knows where things are. Each action returns what it did, in words for the report
('' where it could not act: a move with no clear spot left on the table).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from setplan_geometry.se3 import rot_x

from .se3 import rot_z

if TYPE_CHECKING:
    from .faults import Fault

CLEARANCE_M = 0.02        # a moved body keeps this gap to the others' footprints
AWAY_M = 5.0              # a removed body is put this far beside the cell (out of every view)
SEAT_DROP_M = (0.12, 0.20)  # a body knocked off its seat lands this far from it


def table_top(cell) -> tuple[np.ndarray, np.ndarray, float]:
    """(centre, half size, top height) of the cell's table."""
    table = cell.specs[cell.world.table]
    c, half = np.asarray(table.pose[:3, 3], float), np.asarray(table.size, float) / 2
    return c, half, float(c[2] + half[2])


def clear_shift(cell, fault: Fault, name: str, lo: float, hi: float | None = None, tries: int = 50,
                origin: np.ndarray | None = None):
    """A shift of `name` (from `origin`, default where it is) that keeps it on the table and
    clear of the other bodies resting there, or None."""
    T = cell.ground_truth_pose(name)
    start = T[:2, 3] if origin is None else np.asarray(origin[:2], float)
    size = np.asarray(cell.specs[name].size, float)
    c, half_t, top = table_top(cell)
    r = np.linalg.norm(size[:2]) / 2
    others = []          # the bodies resting on the table (not the ones in a hand above it)
    for o in cell.objects:
        T_o, size_o = cell.ground_truth_pose(o), np.asarray(cell.specs[o].size, float)
        if o != name and abs(T_o[2, 3] - top - size_o[2] / 2) < 0.03:
            others.append((T_o[:2, 3], np.linalg.norm(size_o[:2]) / 2))
    for _ in range(tries):
        v = fault.shift(lo, hi)
        p = start + v[:2]
        if np.any(np.abs(p - c[:2]) > half_t[:2] - r - 0.01):
            continue
        if all(np.linalg.norm(p - q) > r + ro + CLEARANCE_M for q, ro in others):
            return np.array([p[0] - T[0, 3], p[1] - T[1, 3], 0.0])
    return None


def act(cell, fault: Fault, name: str) -> str:
    """Do `fault`'s action to `name`; what it did ('' where it could not)."""
    s = fault.spec
    return {"move": _move, "rotate": _rotate, "remove": _remove, "detach": _detach, "tip": _tip,
            "teleport": _teleport, "shift-in-hand": _shift_in_hand}[s.action](cell, fault, name)


def _move(cell, fault: Fault, name: str) -> str:
    lo, hi = fault.spec.distance_m
    v = clear_shift(cell, fault, name, lo, hi)
    v = clear_shift(cell, fault, name, lo) if v is None else v
    if v is None:
        return ""
    cell.move_object(name, v)
    said = f"{name} moved {1000 * np.linalg.norm(v):.0f} mm"
    if fault.spec.angle_deg is not None:
        said += ", " + _rotate(cell, fault, name)
    return said


def _rotate(cell, fault: Fault, name: str) -> str:
    a = fault.draw(fault.spec.angle_deg)
    T = cell.ground_truth_pose(name)
    T[:3, :3] = rot_z(np.radians(a)) @ T[:3, :3]
    cell.place_object(name, T)
    return f"{name} turned {a:.0f} deg about the vertical"


def _tip(cell, fault: Fault, name: str) -> str:
    """Tipped onto its side: a quarter turn about its x axis, resting on the table."""
    T = cell.ground_truth_pose(name)
    size = np.asarray(cell.specs[name].size, float)
    T[:3, :3] = T[:3, :3] @ rot_x(np.pi / 2)
    T[2, 3] = table_top(cell)[2] + size[1] / 2 + 0.002
    cell.place_object(name, T, settle=0.5)
    return f"{name} tipped over onto its side"


def _teleport(cell, fault: Fault, name: str) -> str:
    to = fault.spec.to
    T = cell.ground_truth_pose(name)
    size = np.asarray(cell.specs[name].size, float)
    z = to[2] if len(to) == 3 else table_top(cell)[2] + size[2] / 2 + 0.002
    T[:3, 3] = (to[0], to[1], z)
    _release(cell, name)
    cell.place_object(name, T, settle=0.5)
    return f"{name} teleported to ({to[0]:.2f}, {to[1]:.2f}, {z:.2f}) m"


def _remove(cell, fault: Fault, name: str) -> str:
    """Taken out of the cell: put on the ground far beside it, out of every camera's view."""
    _release(cell, name)
    T = np.eye(4)
    c, _, _ = table_top(cell)
    T[:3, 3] = (c[0] + AWAY_M, c[1] + AWAY_M, float(cell.specs[name].size[2]) / 2 + 0.01)
    cell.place_object(name, T)
    return f"{name} removed from the cell"


def _shift_in_hand(cell, fault: Fault, name: str) -> str:
    """The held object slides in the fingers: by `shift_m` in the gripper's frame, turned by
    `angle_deg` about its approach axis; what is seated on it moves along."""
    arm = next(a for a, h in cell.held.items() if h == name)
    S = np.eye(4)
    if fault.spec.angle_deg is not None:
        S[:3, :3] = rot_z(np.radians(fault.draw(fault.spec.angle_deg)))
    S[:3, 3] = fault.spec.shift_m
    cell.shift_in_hand(arm, S)
    said = f"{name} shifted {1000 * np.linalg.norm(S[:3, 3]):.0f} mm in the {arm} gripper"
    return said + (f", turned {np.degrees(np.arctan2(S[1, 0], S[0, 0])):.0f} deg" if fault.spec.angle_deg else "")


def _release(cell, name: str) -> None:
    """A hand holding `name` lets go (the world takes it from it)."""
    for arm, held in list(cell.held.items()):
        if held == name:
            cell.open_gripper(arm)


def _detach(cell, fault: Fault, name: str) -> str:
    frm = fault.spec.detach_from
    if frm == "gripper":
        arm = next(a for a, h in cell.held.items() if h == name)
        cell.open_gripper(arm)                      # the fingers lose it; it falls
        cell.step(round(0.5 / cell.timestep))
        return f"{name} slipped out of the {arm} gripper"
    if frm == "tool":
        where = cell.drop_part(name)
        return f"{name} fell off the tool onto the {where}"
    if name in getattr(cell, "inserted", {}):      # a part out of the target it was inserted in
        into, _ = cell.inserted.pop(name)
        where = cell.drop_part(name)
        return f"{name} came out of the {into} and lies on the {where}"
    key = next(k for k in cell.seats if k[0] == name and cell.seated(*k))
    seat = cell.seats[key]
    cell.objects[name].remove_component(seat.drive)
    seat.drive = None
    parent_T = cell.ground_truth_pose(key[1])
    v = clear_shift(cell, fault, name, *SEAT_DROP_M, origin=parent_T[:3, 3])
    if v is None:
        v = clear_shift(cell, fault, name, 0.08, 0.35, tries=200, origin=parent_T[:3, 3])
    T = cell.ground_truth_pose(name)
    size = np.asarray(cell.specs[name].size, float)
    if v is None:
        return ""
    T[:3, 3] += v
    T[:3, :3] = rot_z(float(np.arctan2(T[1, 0], T[0, 0])))
    T[2, 3] = table_top(cell)[2] + size[2] / 2 + 0.002
    cell.place_object(name, T, settle=0.5)
    return f"{name} knocked off the {key[1]} onto the table"
