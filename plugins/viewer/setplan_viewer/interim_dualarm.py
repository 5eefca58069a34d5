"""Interim scene of the dual-arm cell, read from its public layout functions.

Used only while a plan JSON carries no `extras.scene` (the cell is to write it; see
docs/viewer.md). Poses are the nominal initial layout, so a plan planned in a noise-sampled
world is drawn with its objects where the layout puts them.
"""
from __future__ import annotations

import re

import numpy as np


def _screw_count(plan: dict) -> int:
    """Distinct screw instances the plan's steps bind (the cell's magazine layout depends on it)."""
    names = set()

    def walk(nodes):
        for n in nodes:
            for v in (n.get("bindings") or {}).values():
                if re.fullmatch(r"screw_\d+", str(v)):
                    names.add(v)
            walk(n.get("children", []))
    walk(plan.get("tree", []))
    for s in plan.get("plan", []):
        for v in (s.get("bindings") or {}).values():
            if re.fullmatch(r"screw_\d+", str(v)):
                names.add(v)
    return len(names)


def _screw_slots(n: int):
    """The magazine's screw positions, from the cell's geometry (its module moves between
    versions), else an evenly spaced grid (approximate)."""
    import importlib
    for mod in ("setplan_dualarm_cell.geometry.skills", "setplan_dualarm_cell.skills", "setplan_dualarm_cell.geometry"):
        try:
            return importlib.import_module(mod).screw_slots(n)
        except (ImportError, AttributeError):
            continue
    cols = 2 if n <= 10 else -(-n // 10)
    rows = max(1, -(-n // cols))
    return [((c - (cols - 1) / 2) * 0.03, (r - (rows - 1) / 2) * 0.03)
            for r, c in (divmod(i, cols) for i in range(n))]


def _pose(xyz, yaw: float = 0.0) -> list:
    c, s = np.cos(yaw), np.sin(yaw)
    return [[c, -s, 0, xyz[0]], [s, c, 0, xyz[1]], [0, 0, 1, xyz[2]], [0, 0, 0, 1]]


def dualarm_scene(plan: dict) -> dict | None:
    if "dualarm-cell" not in str(plan.get("domain", "")):
        return None
    try:
        from setplan_dualarm_cell import layout as L
        from setplan_panda.kinematics import (
            ARM_JOINTS,
            FINGER_JOINTS,
            FINGER_OPEN,
            Q_READY,
            TCP_FRAME,
            find_panda,
        )
    except ImportError:
        return None
    n = max(1, _screw_count(plan))
    asset = find_panda()
    arms = [{"name": name, "urdf": asset.urdf, "package_dirs": [asset.share],
             "base": _pose(L.ARM_BASE_XYZ[name]), "joints": list(ARM_JOINTS), "tcp": TCP_FRAME,
             "fixed": {j: FINGER_OPEN for j in FINGER_JOINTS}} for name in L.ARM_NAMES]
    sizes = {"box": L.BOX_SIZE, "lid": L.LID_SIZE, "screwdriver": L.SCREWDRIVER_SIZE, "magazine": L.magazine_size(n)}
    nominal = L.nominal(n_screws=n)
    colors = {"box": "#1a73d9", "lid": "#e6731a", "screwdriver": "#cc1a1a", "magazine": "#33a640"}
    objects = [{"name": "table", "shape": "box", "size": list(L.TABLE_SIZE), "pose": _pose(L.TABLE_CENTER),
                "fixed": True, "color": "#8c7359"}]
    for name, p in nominal.items():
        objects.append({"name": name, "shape": "box", "size": list(sizes[name]), "pose": _pose(p.xyz, p.yaw),
                        "fixed": name == "magazine", "color": colors.get(name, "#999999")})
    mag = nominal["magazine"]
    z = mag.xyz[2] + L.MAGAZINE_SIZE[2] / 2 + L.SCREW_SIZE[2] / 2 - 0.01          # 1 cm inside the magazine
    for i, (dx, dy) in enumerate(_screw_slots(n)):
        objects.append({"name": f"screw_{i}", "shape": "box", "size": list(L.SCREW_SIZE),
                        "pose": _pose((mag.xyz[0] + dx, mag.xyz[1] + dy, z)), "fixed": False, "color": "#c0c0c7"})
    return {"arms": arms, "objects": objects, "initial_q": {a: [float(v) for v in Q_READY] for a in L.ARM_NAMES},
            "names": {f"screw_{i + 1:02d}": f"screw_{i}" for i in range(n)}}
